#pragma once
// The CFORB feature pipeline (paper sections II-IV): ORB keypoints spread by bucketing, FREAK descriptors,
// stereo matching under the vertical and horizontal constraints, circular matching against the previous pair,
// and triangulation of the previous frame's circular matches. Output is what the solvers consume.
//
// Everything here is deterministic without a seed: detection, bucketing and matching have no random step, ties
// are broken by index, and the parallel left/right extraction writes into separate outputs.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "cforb/features/circular_matcher.h"
#include "cforb/features/feature_extractor.h"
#include "cforb/features/stereo_matcher.h"
#include "solvers/correspondence.h"
#include "solvers/stereo_rig.h"

namespace cforb {

// Per-frame statistics (issue 3 section 6); times in milliseconds of wall clock.
struct FrontendStats {
  int keypoints_left = 0;
  int keypoints_right = 0;
  int stereo_matches = 0;
  int circular_matches = 0;  // = correspondences.size(): closed loops whose previous disparity >= the minimum
  double ms_detect = 0.0;     // detection + bucketing, both images (summed, so CPU-ish when run in parallel)
  double ms_describe = 0.0;   // descriptors, both images (summed)
  double ms_stereo = 0.0;     // left-right matching
  double ms_circular = 0.0;   // circular matching + triangulation
  double ms_extract_wall = 0.0;  // wall time of detection + description of both images (parallel or not)
  double ms_total = 0.0;         // wall time of the whole Process() call
};

struct FrontendOutput {
  // Circular matches between the previous pair and this one, triangulated in the previous left camera.
  // Empty on the first frame.
  Correspondences correspondences;
  FrontendStats stats;
};

struct FrontendOptions {
  ExtractorOptions extractor;  // detector, ORB/BRISK parameters, bucketing, descriptor
  StereoMatchOptions stereo;   // vertical/horizontal constraints and acceptance tests of left-right matching
  CircularMatchOptions circular;  // windows and acceptance tests of the previous-current matching
  // FREAK cascade (Alahi et al. 2012, section 4.3): pairs whose first 16 bytes (128 coarse bits) differ by more
  // than this are refused without reading the rest. Used only with the 64-byte FREAK descriptor; -1 disables.
  int cascade_coarse_threshold = 48;
  // Points nearer than this disparity are too far away to triangulate reliably: at KITTI's f*b = 380 px*m,
  // 1 px is 380 m, where a 0.5 px error already moves Z by a third.
  double min_triangulation_disparity = 1.0;
  // Bucketing cap of the right image (same cells as the left; 0 = keep every detection). The right image only
  // supplies stereo partners, and thinning it as hard as the left, independently, drops the partners of kept left
  // features (measured in docs/frontend.md), so it keeps more.
  int right_max_per_cell = 32;
  // Left and right detection + description on two threads (the images are independent), and the stereo and
  // circular matching split in halves over the same two threads; the results are identical to one thread's.
  bool parallel_left_right = true;

  void Check() const;  // throws std::invalid_argument naming the bad field
};

class StereoFrontend {
 public:
  StereoFrontend(const FrontendOptions& options, const StereoRig& rig);
  ~StereoFrontend();

  // Processes one rectified stereo pair (CV_8UC1, same size). Keeps its features and stereo matches for the next
  // call. `predicted_cur_from_prev`, when given, centres the circular-matching windows on predicted positions.
  FrontendOutput Process(const cv::Mat& left, const cv::Mat& right,
                         const std::optional<Eigen::Isometry3d>& predicted_cur_from_prev = std::nullopt);
  // Forgets the previous frame (the next Process() returns no correspondences) and restarts track ids at 0.
  void Reset();

 private:
  struct Frame;
  // Detection and description of both images into `features`, timed into `stats`: serially, on two threads, or
  // on two threads with the right image's description shared (ExtractShared).
  void Extract(const cv::Mat& left, const cv::Mat& right, StereoFeatures* features, FrontendStats* stats);
  void ExtractShared(const cv::Mat& left, const cv::Mat& right, StereoFeatures* features, FrontendStats* stats);

  FrontendOptions options_;
  StereoRig rig_;
  cv::Ptr<cv::Feature2D> detector_;
  cv::Ptr<cv::Feature2D> descriptor_;
  std::unique_ptr<Frame> prev_;
  int64_t next_track_id_ = 0;
  int last_left_keypoints_ = 0;  // the previous pair's left count, for ExtractShared's split
  // The second thread of parallel_left_right, kept for the frontend's lifetime (null when serial).
  std::unique_ptr<BackgroundWorker> worker_;
};

}  // namespace cforb
