#pragma once
// The KITTI odometry benchmark metric (devkit evaluate_odometry.cpp, Geiger et al. 2012), in double precision,
// plus ATE RMSE and end-point drift. Definitions and devkit correspondences: docs/evaluation.md.
#include <string>
#include <vector>

#include <Eigen/Core>

#include "cforb/io/trajectory_io.h"

namespace cforb {

struct KittiMetricOptions {
  // Segment lengths in metres (devkit: 100..800). Short clips use e.g. {5, 10, 20, 30, 40}.
  std::vector<double> lengths = {100, 200, 300, 400, 500, 600, 700, 800};
  int step = 10;                 // a segment starts every `step` frames (devkit step_size)
  double frame_period_s = 0.1;   // devkit's speed = length / (0.1 s * frames): KITTI is 10 Hz
  void Check() const;            // throws std::invalid_argument
};

// One segment [first_frame, last_frame] of ground-truth path length > `length`.
struct SegmentError {
  int first_frame = 0;
  int last_frame = 0;
  double length_m = 0.0;
  double r_err_rad_per_m = 0.0;  // rotation angle of E / length
  double t_err_per_m = 0.0;      // |translation of E| / length (x100 = %)
  double speed_m_per_s = 0.0;    // length / (frame_period * (last - first + 1)), as the devkit
};

struct SequenceEvaluation {
  std::string name;
  std::vector<SegmentError> segments;
  int num_poses = 0;
  double path_length_m = 0.0;  // ground-truth path length
  double ate_rmse_m = 0.0;     // RMSE of position differences, no alignment
  double end_drift_m = 0.0;    // |p_est[last] - p_gt[last]|
  double end_drift_percent = 0.0;  // 100 * end_drift_m / path_length_m (NaN for a zero-length path)
  std::vector<Eigen::Vector3d> gt_positions;   // kept for the trajectory plot
  std::vector<Eigen::Vector3d> est_positions;
};

// Per-length or per-speed pooled averages.
struct ErrorBin {
  double key = 0.0;  // segment length in m, or speed-bin centre in m/s
  int segments = 0;
  double t_err_percent = 0.0;
  double r_err_deg_per_m = 0.0;
};

// Pooled over all segments of all sequences (devkit total_err). With no segment, t/r errors are NaN.
struct KittiEvaluation {
  std::vector<SequenceEvaluation> sequences;
  int segments = 0;
  double t_err_percent = 0.0;
  double r_err_deg_per_m = 0.0;
  double ate_rmse_m = 0.0;         // RMSE over all poses of all sequences
  double end_drift_m = 0.0;        // mean of the sequences' end drifts
  double end_drift_percent = 0.0;  // 100 * sum of end drifts / sum of path lengths
  std::vector<ErrorBin> per_length;
  std::vector<ErrorBin> per_speed;
};

// Cumulative ground-truth path length per frame (devkit trajectoryDistances).
std::vector<double> TrajectoryDistances(const Trajectory& poses);
// First frame i >= first whose distance exceeds distances[first] + length, or -1 (lastFrameFromSegmentLength).
int LastFrameFromSegmentLength(const std::vector<double>& distances, int first_frame, double length);

// Throws std::invalid_argument when the pose counts differ or a trajectory is empty.
SequenceEvaluation EvaluateSequence(const std::string& name, const Trajectory& gt, const Trajectory& est,
                                    const KittiMetricOptions& options);
// Reads both KITTI files (InputError "file:line: problem"); a pose-count mismatch is an InputError naming est_path.
SequenceEvaluation EvaluateKittiFiles(const std::string& name, const std::string& gt_path, const std::string& est_path,
                                      const KittiMetricOptions& options);

KittiEvaluation PoolEvaluations(std::vector<SequenceEvaluation> sequences);

// "5,10,20" -> {5, 10, 20}; throws std::invalid_argument for an empty list, a non-number or a value <= 0.
std::vector<double> ParseLengthList(const std::string& text);

}  // namespace cforb
