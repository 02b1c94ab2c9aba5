#include "cforb/features/orb_corners.h"

#include <stdexcept>
#include <string>

namespace cforb {
namespace {

// cv::ORB's Harris response (orb.cpp, HarrisResponses) with its constants and its float evaluation order, so the
// ranking -- and therefore the kept keypoints -- match ORB's bit for bit. This file is compiled with
// -ffp-contract=off so that a -march=native build cannot fuse the products differently from OpenCV's build.
void HarrisResponses(const cv::Mat& image, std::vector<cv::KeyPoint>* keypoints) {
  constexpr int kBlock = 7;
  constexpr int kHalf = kBlock / 2;
  constexpr float kHarrisK = 0.04f;
  const float scale = 1.f / ((1 << 2) * kBlock * 255.f);
  const float scale_sq_sq = scale * scale * scale * scale;
  const int step = static_cast<int>(image.step);
  for (cv::KeyPoint& kp : *keypoints) {
    const uchar* origin = image.ptr<uchar>(cvRound(kp.pt.y) - kHalf) + (cvRound(kp.pt.x) - kHalf);
    int a = 0, b = 0, c = 0;
    for (int row = 0; row < kBlock; ++row) {
      for (int col = 0; col < kBlock; ++col) {
        const uchar* p = origin + row * step + col;
        const int ix = (p[1] - p[-1]) * 2 + (p[-step + 1] - p[-step - 1]) + (p[step + 1] - p[step - 1]);
        const int iy = (p[step] - p[-step]) * 2 + (p[step - 1] - p[-step - 1]) + (p[step + 1] - p[-step + 1]);
        a += ix * ix;
        b += iy * iy;
        c += ix * iy;
      }
    }
    kp.response = ((float)a * b - (float)c * c - kHarrisK * ((float)a + b) * ((float)a + b)) * scale_sq_sq;
  }
}

}  // namespace

void OrbCornerOptions::Check() const {
  auto require = [](bool ok, const std::string& what) {
    if (!ok) throw std::invalid_argument("OrbCornerOptions." + what);
  };
  require(max_features >= 0, "max_features must be >= 0 (0: no cap)");
  require(fast_threshold >= 1 && fast_threshold <= 255, "fast_threshold must be in [1, 255]");
  require(edge_threshold >= kMinEdgeThreshold, "edge_threshold must be >= " + std::to_string(kMinEdgeThreshold));
  require(patch_size >= 2, "patch_size must be >= 2");
}

cv::Ptr<OrbCornerDetector> OrbCornerDetector::create(const OrbCornerOptions& options) {
  return cv::makePtr<OrbCornerDetector>(options);
}

OrbCornerDetector::OrbCornerDetector(const OrbCornerOptions& options) : options_(options) { options_.Check(); }

void OrbCornerDetector::detectAndCompute(cv::InputArray image_in, cv::InputArray /*mask*/,
                                         std::vector<cv::KeyPoint>& keypoints, cv::OutputArray descriptors,
                                         bool useProvidedKeypoints) {
  if (useProvidedKeypoints || descriptors.needed()) {
    throw std::invalid_argument("OrbCornerDetector is a detector only: describe its keypoints with another Feature2D");
  }
  const cv::Mat image = image_in.getMat();
  if (image.empty() || image.type() != CV_8UC1) {
    throw std::invalid_argument("OrbCornerDetector::detect: image must be non-empty 8-bit grey");
  }
  cv::FAST(image, keypoints, options_.fast_threshold, true);
  cv::KeyPointsFilter::runByImageBorder(keypoints, image.size(), options_.edge_threshold);
  const bool capped = options_.max_features > 0;
  if (capped) cv::KeyPointsFilter::retainBest(keypoints, 2 * options_.max_features);  // FAST ranks, Harris decides
  for (cv::KeyPoint& kp : keypoints) {
    kp.octave = 0;
    kp.size = static_cast<float>(options_.patch_size);
  }
  HarrisResponses(image, &keypoints);
  if (capped) cv::KeyPointsFilter::retainBest(keypoints, options_.max_features);
}

}  // namespace cforb
