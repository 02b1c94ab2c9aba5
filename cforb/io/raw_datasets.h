#pragma once
// Datasets of raw (unrectified) stereo images plus a calibration: EuRoC MAV (ASL layout) and a plain folder for
// one's own rig. Both rectify inside LoadFrame (so the time counts as loading, not tracking) and present the
// RECTIFIED left camera to the estimator: the rig, the ground truth and hence every output pose are of the
// rectified left camera (docs/datasets.md, "Raw stereo and rectification").
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "cforb/io/rectification.h"
#include "cforb/io/stereo_sequence.h"

namespace cforb {

struct EurocOptions {
  // A left and a right image pair when their timestamps differ by at most this (EuRoC's are identical).
  int64_t pair_tolerance_ns = 1000000;  // 1 ms
  RectificationOptions rectification;
  void Check() const;  // std::invalid_argument naming the field
};

// ROOT/mav0/cam{0,1}/data.csv ("#timestamp [ns],filename"), cam{0,1}/data/*.png, cam{0,1}/sensor.yaml and,
// when present, ROOT/mav0/state_groundtruth_estimate0/data.csv (ROOT may also be the mav0 folder itself).
// Left and right are paired by timestamp; a frame without a partner is skipped with one warning line on stderr.
// Ground truth (body poses, ~200 Hz) is interpolated at the frame times (linear position, slerp rotation), moved
// to the camera with cam0's T_BS, turned into the rectified left camera and rebased to the first frame. Frames
// outside the ground-truth time range are skipped with one warning line saying how many. Timestamps are the
// dataset's, in seconds. Throws InputError naming the file for anything malformed.
std::unique_ptr<StereoSequence> OpenEurocSequence(const std::string& root, const EurocOptions& options = {});

struct StereoFolderOptions {
  // The calibration file; empty: the first of ROOT/calibration.yaml, .yml, .xml, ROOT/camchain.yaml.
  std::string calibration;
  // Timestamps i / fps when ROOT/times.txt (one number per frame, seconds) is absent.
  double fps = 10.0;
  RectificationOptions rectification;
  void Check() const;
};

// ROOT/left/ and ROOT/right/ image folders (png, jpg, pgm, bmp, tif), paired by sorted file name (the i-th
// left with the i-th right; the counts must agree), rectified with the calibration file (see
// ReadStereoCalibrationFile). No ground truth.
std::unique_ptr<StereoSequence> OpenStereoFolder(const std::string& root, const StereoFolderOptions& options = {});

// EuRoC's state_groundtruth_estimate0/data.csv: timestamp [ns], p_RS_R xyz, q_RS wxyz, then columns we ignore.
struct TimedPose {
  int64_t timestamp_ns = 0;
  Eigen::Isometry3d world_from_body = Eigen::Isometry3d::Identity();
};
std::vector<TimedPose> ReadEurocGroundTruth(const std::string& path);
// Pose at `timestamp_ns` by linear interpolation of the position and slerp of the rotation between the two
// samples around it. `samples` are sorted; the time must lie inside [front, back] (checked by the caller).
Eigen::Isometry3d InterpolatePose(const std::vector<TimedPose>& samples, int64_t timestamp_ns);

}  // namespace cforb
