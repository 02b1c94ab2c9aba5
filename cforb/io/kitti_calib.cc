#include "cforb/io/kitti_calib.h"

#include <cmath>
#include <cstdio>

#include "cforb/io/error.h"
#include "cforb/io/text_file.h"

namespace cforb {
namespace {

const ProjectionMatrix& Require(const std::map<std::string, ProjectionMatrix>& calib, const std::string& label,
                                const std::string& path) {
  const auto it = calib.find(label);
  if (it == calib.end()) ThrowInputError(path, 0, "missing projection matrix " + label);
  return it->second;
}

std::string Number(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.9g", value + 0.0);  // + 0.0 prints -0 as 0
  return buffer;
}

}  // namespace

std::map<std::string, ProjectionMatrix> ReadKittiCalib(const std::string& path) {
  std::map<std::string, ProjectionMatrix> calib;
  for (const auto& line : io_internal::ReadNonBlankLines(path)) {
    const size_t colon = line.text.find(':');
    if (colon == std::string::npos) ThrowInputError(path, line.number, "expected 'LABEL: 12 numbers'");
    const auto label_tokens = io_internal::SplitTokens(line.text.substr(0, colon));
    if (label_tokens.size() != 1) ThrowInputError(path, line.number, "expected one label before ':'");
    const std::string& label = label_tokens[0];
    if (calib.count(label) != 0) ThrowInputError(path, line.number, "duplicate matrix " + label);
    const std::vector<double> v =
        io_internal::ParseNumbers(io_internal::SplitTokens(line.text.substr(colon + 1)), 12, path, line.number);
    calib[label] = Eigen::Map<const ProjectionMatrix>(v.data());
  }
  if (calib.empty()) ThrowInputError(path, 0, "no projection matrices (empty file)");
  return calib;
}

StereoRig RigFromKittiCalib(const std::map<std::string, ProjectionMatrix>& calib, KittiCamera camera,
                            const std::string& path) {
  const bool gray = camera == KittiCamera::kGray;
  const std::string left_label = gray ? "P0" : "P2";
  const std::string right_label = gray ? "P1" : "P3";
  const ProjectionMatrix& left = Require(calib, left_label, path);
  const ProjectionMatrix& right = Require(calib, right_label, path);

  StereoRig rig;
  rig.f = left(0, 0);
  rig.cu = left(0, 2);
  rig.cv = left(1, 2);
  if (!(rig.f > 0.0)) ThrowInputError(path, 0, left_label + " focal length must be positive, got " + Number(rig.f));
  if (!(right(0, 0) > 0.0)) {
    ThrowInputError(path, 0, right_label + " focal length must be positive, got " + Number(right(0, 0)));
  }
  // A rectified pair shares its intrinsics; a different right focal length means a wrong or unrectified file.
  if (std::abs(right(0, 0) - rig.f) > 1e-6 * rig.f) {
    ThrowInputError(path, 0, left_label + " and " + right_label + " focal lengths differ (" + Number(rig.f) + " vs " +
                                 Number(right(0, 0)) + "): not a rectified pair");
  }
  // P_i(0,3) = -f * (x offset of camera i from cam0). For the colour pair cam2 itself sits ~6 cm from cam0, so the
  // baseline is the difference of the two offsets; -P3(0,3)/f alone would be 12 % too long.
  rig.baseline = gray ? -right(0, 3) / right(0, 0) : (left(0, 3) - right(0, 3)) / left(0, 0);
  if (!(rig.baseline > 0.0)) {
    ThrowInputError(path, 0, "stereo baseline from " + left_label + "/" + right_label + " must be positive, got " +
                                 Number(rig.baseline) + " m");
  }
  return rig;
}

void WriteKittiCalib(const std::string& path, const StereoRig& rig) {
  if (!rig.IsValid()) ThrowInputError(path, 0, "refusing to write an invalid rig (f and baseline must be > 0)");
  ProjectionMatrix left = ProjectionMatrix::Zero();
  left(0, 0) = rig.f;
  left(1, 1) = rig.f;
  left(0, 2) = rig.cu;
  left(1, 2) = rig.cv;
  left(2, 2) = 1.0;
  ProjectionMatrix right = left;
  right(0, 3) = -rig.f * rig.baseline;
  std::string contents;
  char buffer[32];
  for (const auto& [label, matrix] : {std::pair{"P0", left}, {"P1", right}, {"P2", left}, {"P3", right}}) {
    contents += label;
    contents += ':';
    for (int i = 0; i < 12; ++i) {
      // %.12e is KITTI's own format; 13 significant digits keep f * baseline exact to ~1e-12 relative.
      std::snprintf(buffer, sizeof(buffer), " %.12e", matrix(i / 4, i % 4));
      contents += buffer;
    }
    contents += '\n';
  }
  io_internal::WriteTextFile(path, contents);
}

}  // namespace cforb
