#include "cforb/eval/kitti_metric.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <Eigen/LU>
#include <limits>
#include <stdexcept>

#include "cforb/io/error.h"

namespace cforb {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

// Devkit rotationError: the angle of R_E from its trace, clamped against rounding.
double RotationAngle(const Eigen::Matrix4d& error) {
  const double d = 0.5 * (error.topLeftCorner<3, 3>().trace() - 1.0);
  return std::acos(std::clamp(d, -1.0, 1.0));
}

std::string Text(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%g", value);
  return buffer;
}

// Devkit saveErrorPlots speed bins: centres 2, 4, ..., 24 m/s, each holding segments within 2 m/s (overlapping).
constexpr double kFirstSpeed = 2.0;
constexpr double kLastSpeed = 25.0;
constexpr double kSpeedStep = 2.0;
constexpr double kSpeedHalfWidth = 2.0;

template <typename Predicate>
ErrorBin Average(const std::vector<SequenceEvaluation>& sequences, double key, Predicate&& in_bin) {
  ErrorBin bin;
  bin.key = key;
  double t_sum = 0.0;
  double r_sum = 0.0;
  for (const auto& sequence : sequences) {
    for (const auto& segment : sequence.segments) {
      if (!in_bin(segment)) continue;
      t_sum += segment.t_err_per_m;
      r_sum += segment.r_err_rad_per_m;
      ++bin.segments;
    }
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  bin.t_err_percent = bin.segments > 0 ? 100.0 * t_sum / bin.segments : nan;
  bin.r_err_deg_per_m = bin.segments > 0 ? kRadToDeg * r_sum / bin.segments : nan;
  return bin;
}

}  // namespace

void KittiMetricOptions::Check() const {
  if (lengths.empty()) throw std::invalid_argument("KittiMetricOptions: lengths must not be empty");
  for (double length : lengths) {
    if (!(length > 0.0) || !std::isfinite(length)) {
      throw std::invalid_argument("KittiMetricOptions: segment lengths must be positive, got " + Text(length));
    }
  }
  if (step < 1) throw std::invalid_argument("KittiMetricOptions: step must be >= 1, got " + std::to_string(step));
  if (!(frame_period_s > 0.0) || !std::isfinite(frame_period_s)) {
    throw std::invalid_argument("KittiMetricOptions: frame_period_s must be positive, got " + Text(frame_period_s));
  }
}

std::vector<double> TrajectoryDistances(const Trajectory& poses) {
  std::vector<double> distances;
  distances.reserve(poses.size());
  for (size_t i = 0; i < poses.size(); ++i) {
    distances.push_back(i == 0 ? 0.0 : distances.back() + (poses[i].translation() - poses[i - 1].translation()).norm());
  }
  return distances;
}

int LastFrameFromSegmentLength(const std::vector<double>& distances, int first_frame, double length) {
  for (int i = first_frame; i < static_cast<int>(distances.size()); ++i) {
    if (distances[i] > distances[first_frame] + length) return i;
  }
  return -1;
}

SequenceEvaluation EvaluateSequence(const std::string& name, const Trajectory& gt, const Trajectory& est,
                                    const KittiMetricOptions& options) {
  options.Check();
  if (gt.size() != est.size()) {
    throw std::invalid_argument("sequence " + name + ": the estimate has " + std::to_string(est.size()) +
                                " poses but the ground truth has " + std::to_string(gt.size()));
  }
  if (gt.empty()) throw std::invalid_argument("sequence " + name + ": no poses");
  SequenceEvaluation result;
  result.name = name;
  result.num_poses = static_cast<int>(gt.size());
  const std::vector<double> distances = TrajectoryDistances(gt);
  result.path_length_m = distances.back();

  // Devkit calcSequenceErrors: E = inv(inv(P_est[f]) P_est[l]) * (inv(P_gt[f]) P_gt[l]). The inverses are general
  // 4x4 inverses as in the devkit, not the transposes of Isometry3d::inverse(): KITTI's ground-truth rotations are
  // printed with 7 digits, and transposing a rotation that is off by 1e-6 leaves an error angle of ~4e-4 rad.
  for (int first = 0; first < result.num_poses; first += options.step) {
    for (double length : options.lengths) {
      const int last = LastFrameFromSegmentLength(distances, first, length);
      if (last == -1) continue;
      const Eigen::Matrix4d gt_delta = gt[first].matrix().inverse() * gt[last].matrix();
      const Eigen::Matrix4d est_delta = est[first].matrix().inverse() * est[last].matrix();
      const Eigen::Matrix4d error = est_delta.inverse() * gt_delta;
      SegmentError segment;
      segment.first_frame = first;
      segment.last_frame = last;
      segment.length_m = length;
      segment.r_err_rad_per_m = RotationAngle(error) / length;
      segment.t_err_per_m = error.topRightCorner<3, 1>().norm() / length;
      segment.speed_m_per_s = length / (options.frame_period_s * (last - first + 1));
      result.segments.push_back(segment);
    }
  }

  double squared_sum = 0.0;
  for (size_t i = 0; i < gt.size(); ++i) {
    result.gt_positions.push_back(gt[i].translation());
    result.est_positions.push_back(est[i].translation());
    squared_sum += (est[i].translation() - gt[i].translation()).squaredNorm();
  }
  result.ate_rmse_m = std::sqrt(squared_sum / gt.size());
  result.end_drift_m = (est.back().translation() - gt.back().translation()).norm();
  result.end_drift_percent = result.path_length_m > 0.0 ? 100.0 * result.end_drift_m / result.path_length_m
                                                        : std::numeric_limits<double>::quiet_NaN();
  return result;
}

SequenceEvaluation EvaluateKittiFiles(const std::string& name, const std::string& gt_path, const std::string& est_path,
                                      const KittiMetricOptions& options) {
  const Trajectory gt = ReadKittiTrajectory(gt_path);
  const Trajectory est = ReadKittiTrajectory(est_path);
  if (gt.size() != est.size()) {
    ThrowInputError(est_path, 0,
                    "has " + std::to_string(est.size()) + " poses but the ground truth " + gt_path + " has " +
                        std::to_string(gt.size()));
  }
  return EvaluateSequence(name, gt, est, options);
}

KittiEvaluation PoolEvaluations(std::vector<SequenceEvaluation> sequences) {
  KittiEvaluation pooled;
  pooled.sequences = std::move(sequences);
  const auto& all = pooled.sequences;
  const ErrorBin total = Average(all, 0.0, [](const SegmentError&) { return true; });
  pooled.segments = total.segments;
  pooled.t_err_percent = total.t_err_percent;
  pooled.r_err_deg_per_m = total.r_err_deg_per_m;

  std::vector<double> lengths;
  for (const auto& sequence : all) {
    for (const auto& segment : sequence.segments) lengths.push_back(segment.length_m);
  }
  std::sort(lengths.begin(), lengths.end());
  lengths.erase(std::unique(lengths.begin(), lengths.end()), lengths.end());
  for (double length : lengths) {
    pooled.per_length.push_back(Average(all, length, [length](const SegmentError& s) { return s.length_m == length; }));
  }
  for (double speed = kFirstSpeed; speed < kLastSpeed; speed += kSpeedStep) {
    const ErrorBin bin = Average(all, speed, [speed](const SegmentError& s) {
      return std::abs(s.speed_m_per_s - speed) < kSpeedHalfWidth;
    });
    if (bin.segments > 0) pooled.per_speed.push_back(bin);
  }

  double squared_sum = 0.0;
  int poses = 0;
  double drift_sum = 0.0;
  double path_sum = 0.0;
  for (const auto& sequence : all) {
    squared_sum += sequence.ate_rmse_m * sequence.ate_rmse_m * sequence.num_poses;
    poses += sequence.num_poses;
    drift_sum += sequence.end_drift_m;
    path_sum += sequence.path_length_m;
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  pooled.ate_rmse_m = poses > 0 ? std::sqrt(squared_sum / poses) : nan;
  pooled.end_drift_m = all.empty() ? nan : drift_sum / all.size();
  pooled.end_drift_percent = path_sum > 0.0 ? 100.0 * drift_sum / path_sum : nan;
  return pooled;
}

std::vector<double> ParseLengthList(const std::string& text) {
  std::vector<double> lengths;
  size_t begin = 0;
  while (begin <= text.size()) {
    const size_t end = std::min(text.find(',', begin), text.size());
    const std::string token = text.substr(begin, end - begin);
    char* parse_end = nullptr;
    const double value = std::strtod(token.c_str(), &parse_end);
    if (token.empty() || *parse_end != '\0' || !std::isfinite(value) || value <= 0.0) {
      throw std::invalid_argument("segment lengths must be a comma-separated list of positive numbers, got '" + text +
                                  "'");
    }
    lengths.push_back(value);
    begin = end + 1;
  }
  return lengths;
}

}  // namespace cforb
