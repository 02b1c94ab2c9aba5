#pragma once
// Where a rendered marker disc is: the synthetic world renders each marker twice, at 255 and at 0, so
// (bright - dark) / 255 is exactly the disc's anti-aliased coverage whatever texture lies behind it, and its
// centroid is the disc's projected centre (tests/synth/geometry_test.cc, tests/io/rectification_test.cc).
#include <cstdint>

#include <opencv2/core.hpp>

namespace cforb::testing {

struct MarkerCentroid {
  double u = 0.0, v = 0.0;
  double area = 0.0;  // pixels covered (sum of coverage)
};

// The coverage-weighted centroid in the (2 half + 1)^2 window around (u0, v0); area 0 when nothing is covered.
inline MarkerCentroid FindMarker(const cv::Mat& bright, const cv::Mat& dark, double u0, double v0, int half) {
  MarkerCentroid found;
  double su = 0.0, sv = 0.0;
  for (int v = static_cast<int>(v0) - half; v <= static_cast<int>(v0) + half; ++v) {
    for (int u = static_cast<int>(u0) - half; u <= static_cast<int>(u0) + half; ++u) {
      if (u < 0 || v < 0 || u >= bright.cols || v >= bright.rows) continue;
      const double a = (bright.at<uint8_t>(v, u) - dark.at<uint8_t>(v, u)) / 255.0;
      found.area += a;
      su += a * u;
      sv += a * v;
    }
  }
  if (found.area > 0.0) found.u = su / found.area, found.v = sv / found.area;
  return found;
}

}  // namespace cforb::testing
