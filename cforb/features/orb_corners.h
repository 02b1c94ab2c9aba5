#pragma once
// The keypoints of a one-level cv::ORB detector without its orientation step. ORB spends about a third of its
// detection on the intensity-centroid angle of every kept corner; with FREAK as the descriptor that angle is
// thrown away (FREAK measures its own), so this detector stops before it. Everything else is ORB's own
// sequence -- FAST with non-maximum suppression, the edge border, the 2n FAST-best, the Harris score on a 7x7
// block, the n Harris-best -- giving the same keypoints in the same order with the same pt, size, response and
// octave; only angle stays -1 (FAST's "not computed"). With max_features = 0 both cuts are skipped.
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>

namespace cforb {

struct OrbCornerOptions {
  int max_features = 3000;  // cv::ORB nfeatures; 0: every corner, each with its Harris score, no cut
  int fast_threshold = 20;
  int edge_threshold = 31;  // px; >= kMinEdgeThreshold so that the Harris block never reads outside the image
  int patch_size = 31;      // written to KeyPoint::size, as cv::ORB does
  // FAST and the Harris sums use AVX2 when the CPU has it; false forces the SSE2 / portable paths (the same
  // keypoints: the tests compare both against cv::ORB).
  bool allow_avx2 = true;

  static constexpr int kMinEdgeThreshold = 4;  // Harris half-block 3 + the 3x3 gradient's 1
  void Check() const;
};

class OrbCornerDetector : public cv::Feature2D {
 public:
  static cv::Ptr<OrbCornerDetector> create(const OrbCornerOptions& options = {});
  explicit OrbCornerDetector(const OrbCornerOptions& options);

  // Detector only (useProvidedKeypoints false, no descriptors); the image must be 8-bit grey. The mask is
  // ignored, as CFORB never passes one.
  void detectAndCompute(cv::InputArray image, cv::InputArray mask, std::vector<cv::KeyPoint>& keypoints,
                        cv::OutputArray descriptors, bool useProvidedKeypoints = false) override;
  cv::String getDefaultName() const override { return "CFORB.OrbCorners"; }
  bool empty() const override { return false; }

 private:
  OrbCornerOptions options_;
};

}  // namespace cforb
