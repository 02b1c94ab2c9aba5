#pragma once
// One image's features: detection (ORB or BRISK), bucketing, description (FREAK or ORB).
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>

#include "cforb/features/bucketing.h"
#include "cforb/features/freak.h"

namespace cforb {

enum class DetectorType { kOrb, kBrisk };
enum class DescriptorType { kFreak, kOrb };

struct ExtractorOptions {
  DetectorType detector = DetectorType::kOrb;
  // ORB detector (Rublee et al. 2011): FAST corners ranked by Harris score over an image pyramid. 0 keeps every
  // corner for the bucketing to choose from; a global cap (cv::ORB's nfeatures) is applied before bucketing and
  // so ranks the whole image at once: on KITTI 06 a cap of 3000 dropped the weak corners of the grass and trees
  // on one side while the textured facade on the other kept all of its own, which rolled the estimate by
  // 9 mdeg per frame (docs/bias.md, "the roll bias").
  int orb_features = 0;
  int orb_levels = 1;
  double orb_scale_factor = 1.2;
  int orb_fast_threshold = 20;
  int orb_edge_threshold = 31;  // px border without keypoints; ORB's own descriptor needs 31 (patch size)
  // BRISK detector (Leutenegger et al. 2011), for the paper's ORB-vs-BRISK comparison.
  int brisk_threshold = 30;
  int brisk_octaves = 3;
  BucketingOptions bucketing;
  DescriptorType descriptor = DescriptorType::kFreak;
  FreakOptions freak;  // used with DescriptorType::kFreak

  void Check() const;
};

struct FeatureSet {
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;  // one CV_8U row per keypoint
};

// Builds the OpenCV objects once (a one-level ORB detector feeding FREAK is OrbCornerDetector: ORB's keypoints
// without ORB's unused angle, see orb_corners.h); they are reused for every image (thread-safe for detect/compute calls on
// different images, as OpenCV's ORB/BRISK keep no per-call state in the object).
cv::Ptr<cv::Feature2D> CreateDetector(const ExtractorOptions& options);
cv::Ptr<cv::Feature2D> CreateDescriptor(const ExtractorOptions& options);

// Detects, buckets and describes. Keypoints the descriptor cannot describe (too near the border) are dropped, so
// keypoints and descriptor rows always correspond. Optional times in ms.
FeatureSet ExtractFeatures(const cv::Mat& image, const ExtractorOptions& options, cv::Feature2D& detector,
                           cv::Feature2D& descriptor, double* ms_detect = nullptr, double* ms_describe = nullptr);

// ExtractFeatures' two steps, for callers that spread the description of one image over two threads: the
// detector's keypoints after bucketing, and their description (keypoints it cannot describe are dropped).
std::vector<cv::KeyPoint> DetectFeatures(const cv::Mat& image, const ExtractorOptions& options,
                                         cv::Feature2D& detector);
FeatureSet DescribeFeatures(const cv::Mat& image, std::vector<cv::KeyPoint> keypoints, cv::Feature2D& descriptor);
// Whether describing a split list in two calls and appending the results (Append) equals one call.
bool DescribesKeypointsIndependently(const ExtractorOptions& options);
void Append(const FeatureSet& tail, FeatureSet* head);

}  // namespace cforb
