#pragma once
// The CFORB feature pipeline (paper sections II-IV): ORB keypoints spread by bucketing, FREAK descriptors,
// stereo matching under the vertical and horizontal constraints, circular matching against the previous pair,
// and triangulation of the previous frame's circular matches. Output is what the solvers consume.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "solvers/correspondence.h"
#include "solvers/stereo_rig.h"

namespace cforb {

// Per-frame statistics (issue 3 section 6); times in milliseconds of wall clock.
struct FrontendStats {
  int keypoints_left = 0;
  int keypoints_right = 0;
  int stereo_matches = 0;
  int circular_matches = 0;
  double ms_detect = 0.0;     // detection + bucketing, both images
  double ms_describe = 0.0;   // descriptors, both images
  double ms_stereo = 0.0;     // left-right matching
  double ms_circular = 0.0;   // circular matching + triangulation
};

struct FrontendOutput {
  // Circular matches between the previous pair and this one, triangulated in the previous left camera.
  // Empty on the first frame.
  Correspondences correspondences;
  FrontendStats stats;
};

// FrontendOptions (with Check()) and class StereoFrontend follow below.

}  // namespace cforb
