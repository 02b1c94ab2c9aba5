#include "cforb/io/trajectory_io.h"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "cforb/io/error.h"
#include "cforb/io/text_file.h"

namespace cforb {
namespace {

using io_internal::ParseNumbers;
using io_internal::ReadNonBlankLines;
using io_internal::SplitTokens;
using io_internal::WriteTextFile;

// KITTI ground truth is printed with 7 significant digits, so its rotations are orthonormal to ~1e-6; 1e-3 still
// rejects anything that is not a rotation (a scaled, sheared or mirrored block).
constexpr double kRotationTolerance = 1e-3;

void CheckRotation(const Eigen::Matrix3d& rotation, const std::string& path, int line) {
  const double orthogonality = (rotation.transpose() * rotation - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (orthogonality > kRotationTolerance || rotation.determinant() < 0.0) {
    char what[128];
    std::snprintf(what, sizeof(what), "not a rotation matrix (|R^T R - I| = %.3g, det = %.6g)", orthogonality,
                  rotation.determinant());
    ThrowInputError(path, line, what);
  }
}

std::string FormatDouble(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.17g", value);
  return buffer;
}

}  // namespace

Trajectory ReadKittiTrajectory(const std::string& path) {
  Trajectory poses;
  for (const auto& line : ReadNonBlankLines(path)) {
    const std::vector<double> v = ParseNumbers(SplitTokens(line.text), 12, path, line.number);
    Eigen::Isometry3d world_from_cam = Eigen::Isometry3d::Identity();
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 4; ++c) world_from_cam.matrix()(r, c) = v[4 * r + c];
    }
    CheckRotation(world_from_cam.linear(), path, line.number);
    poses.push_back(world_from_cam);
  }
  if (poses.empty()) ThrowInputError(path, 0, "no poses (empty file)");
  return poses;
}

std::string FormatKittiRow(const Eigen::Isometry3d& world_from_cam) {
  std::string row;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) {
      if (!row.empty()) row += ' ';
      row += FormatDouble(world_from_cam.matrix()(r, c));
    }
  }
  return row;
}

void WriteKittiTrajectory(const std::string& path, const Trajectory& world_from_cam) {
  std::string contents;
  for (const auto& pose : world_from_cam) contents += FormatKittiRow(pose) + '\n';
  WriteTextFile(path, contents);
}

Trajectory ReadTumTrajectory(const std::string& path, std::vector<double>* timestamps) {
  Trajectory poses;
  std::vector<double> times;
  for (const auto& line : ReadNonBlankLines(path)) {
    if (line.text.find_first_not_of(" \t") == line.text.find('#')) continue;  // TUM comment line
    const std::vector<double> v = ParseNumbers(SplitTokens(line.text), 8, path, line.number);
    const Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);  // file order qx qy qz qw
    // Printed quaternions lose digits; a norm far from 1 means the columns are something else.
    if (std::abs(q.norm() - 1.0) > 1e-2) {
      ThrowInputError(path, line.number, "quaternion is not unit length (norm " + FormatDouble(q.norm()) + ")");
    }
    if (!times.empty() && v[0] < times.back()) ThrowInputError(path, line.number, "timestamp decreases");
    Eigen::Isometry3d world_from_cam = Eigen::Isometry3d::Identity();
    world_from_cam.linear() = q.normalized().toRotationMatrix();
    world_from_cam.translation() = Eigen::Vector3d(v[1], v[2], v[3]);
    poses.push_back(world_from_cam);
    times.push_back(v[0]);
  }
  if (poses.empty()) ThrowInputError(path, 0, "no poses (empty file)");
  if (timestamps != nullptr) *timestamps = std::move(times);
  return poses;
}

std::string FormatTumRow(double timestamp, const Eigen::Isometry3d& world_from_cam) {
  const Eigen::Quaterniond q(world_from_cam.linear());
  const Eigen::Vector3d t = world_from_cam.translation();
  std::string row = FormatDouble(timestamp);
  for (double value : {t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w()}) row += ' ' + FormatDouble(value);
  return row;
}

void WriteTumTrajectory(const std::string& path, const Trajectory& world_from_cam,
                        const std::vector<double>& timestamps) {
  if (timestamps.size() != world_from_cam.size()) {
    ThrowInputError(path, 0,
                    "cannot write TUM trajectory: " + std::to_string(world_from_cam.size()) + " poses but " +
                        std::to_string(timestamps.size()) + " timestamps");
  }
  std::string contents;
  for (size_t i = 0; i < world_from_cam.size(); ++i) contents += FormatTumRow(timestamps[i], world_from_cam[i]) + '\n';
  WriteTextFile(path, contents);
}

std::vector<double> ReadTimestamps(const std::string& path) {
  std::vector<double> times;
  for (const auto& line : ReadNonBlankLines(path)) {
    const double t = ParseNumbers(SplitTokens(line.text), 1, path, line.number)[0];
    if (!times.empty() && t < times.back()) ThrowInputError(path, line.number, "timestamp decreases");
    times.push_back(t);
  }
  if (times.empty()) ThrowInputError(path, 0, "no timestamps (empty file)");
  return times;
}

void WriteTimestamps(const std::string& path, const std::vector<double>& timestamps) {
  std::string contents;
  char buffer[32];
  for (double t : timestamps) {
    std::snprintf(buffer, sizeof(buffer), "%.6e\n", t);  // KITTI's own times.txt format
    contents += buffer;
  }
  WriteTextFile(path, contents);
}

}  // namespace cforb
