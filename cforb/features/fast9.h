#pragma once
// FAST-9 corners with non-maximum suppression, exactly as cv::FAST(image, keypoints, threshold, true) followed by
// cv::KeyPointsFilter::runByImageBorder(keypoints, size, border) gives them -- the same corners, in the same
// raster order, with the same KeyPoint fields (size 7, angle -1, response = FAST score, octave 0) -- but computed
// only on the part of the image the border leaves, branch-free, 64 (AVX-512), 32 (AVX2) or 16 (SSE2) pixels at a time.
//
// cv::FAST (OpenCV 4.6, fast.cpp / fast_score.cpp) takes a pixel p of value v as a corner when 9 contiguous of
// the 16 pixels on its radius-3 circle are all > v + t or all < v - t, scores a corner as
//   S - 1,  S = max over the 16 arcs of 9 of min over the arc of (v - x), or of (x - v),
// (so a corner is exactly a pixel with S > t), gives non-corners score 0, and keeps a corner whose score is
// strictly greater than its 8 neighbours' scores. Here S is computed for every pixel with saturating byte
// differences (an arc holding a difference <= 0 has min <= 0 <= t either way), which decides the corner test and
// gives the score in one pass, without OpenCV's per-candidate scalar scoring.
#include <vector>

#include <opencv2/core.hpp>

namespace cforb {

enum class Fast9Path {
  kAuto,    // the widest the CPU has: AVX-512, AVX2, else SSE2 on x86-64, else scalar
  kScalar,  // the plain per-pixel reference
  kSse2,
  kAvx2,    // throws std::invalid_argument on a CPU (or build) without AVX2
  kAvx512,  // AVX-512 F and BW; throws std::invalid_argument without them
};

// Whether `path` can run here (kAuto and kScalar always can).
bool Fast9PathAvailable(Fast9Path path);

// FAST-9 corners of the 8-bit grey `image` with non-maximum suppression, at least `border` px from every side
// (border >= 4, so that every score the suppression reads is one cv::FAST computes); `keypoints` is cleared first.
void DetectFast9(const cv::Mat& image, int threshold, int border, std::vector<cv::KeyPoint>* keypoints,
                 Fast9Path path = Fast9Path::kAuto);

}  // namespace cforb
