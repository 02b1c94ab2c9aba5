#include "cforb/features/feature_extractor.h"

#include "cforb/features/orb_corners.h"

#include <chrono>
#include <stdexcept>
#include <string>

namespace cforb {
namespace {

double MsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

void Require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("ExtractorOptions." + what);
}

// cv::ORB needs a positive nfeatures; this many is more corners than any image has, i.e. no cap.
constexpr int kUncappedOrbFeatures = 1 << 24;

cv::Ptr<cv::ORB> CreateOrb(const ExtractorOptions& options) {
  const int nfeatures = options.orb_features > 0 ? options.orb_features : kUncappedOrbFeatures;
  return cv::ORB::create(nfeatures, static_cast<float>(options.orb_scale_factor), options.orb_levels,
                         options.orb_edge_threshold, 0, 2, cv::ORB::HARRIS_SCORE, 31, options.orb_fast_threshold);
}

}  // namespace

void ExtractorOptions::Check() const {
  Require(orb_features >= 0, "orb_features must be >= 0 (0: no cap)");
  Require(orb_levels >= 1 && orb_levels <= 16, "orb_levels must be in [1, 16]");
  Require(orb_scale_factor > 1.0 && orb_scale_factor <= 2.0, "orb_scale_factor must be in (1, 2]");
  Require(orb_fast_threshold >= 1 && orb_fast_threshold <= 255, "orb_fast_threshold must be in [1, 255]");
  Require(orb_edge_threshold >= 0, "orb_edge_threshold must be >= 0");
  Require(brisk_threshold >= 1 && brisk_threshold <= 255, "brisk_threshold must be in [1, 255]");
  Require(brisk_octaves >= 0 && brisk_octaves <= 8, "brisk_octaves must be in [0, 8]");
  bucketing.Check();
  freak.Check();
}

cv::Ptr<cv::Feature2D> CreateDetector(const ExtractorOptions& options) {
  options.Check();
  if (options.detector == DetectorType::kBrisk) {
    return cv::BRISK::create(options.brisk_threshold, options.brisk_octaves);
  }
  // FREAK measures its own orientation, so ORB's angle step would be wasted: the same corners without it.
  if (options.descriptor == DescriptorType::kFreak && options.orb_levels == 1 &&
      options.orb_edge_threshold >= OrbCornerOptions::kMinEdgeThreshold) {
    OrbCornerOptions corners;
    corners.max_features = options.orb_features;
    corners.fast_threshold = options.orb_fast_threshold;
    corners.edge_threshold = options.orb_edge_threshold;
    return OrbCornerDetector::create(corners);
  }
  return CreateOrb(options);
}

cv::Ptr<cv::Feature2D> CreateDescriptor(const ExtractorOptions& options) {
  options.Check();
  if (options.descriptor == DescriptorType::kFreak) return Freak::create(options.freak);
  // Same pyramid as the detector so ORB descriptors are computed at the octave the keypoint was found in.
  return CreateOrb(options);
}

std::vector<cv::KeyPoint> DetectFeatures(const cv::Mat& image, const ExtractorOptions& options,
                                         cv::Feature2D& detector) {
  std::vector<cv::KeyPoint> all;
  detector.detect(image, all);
  const std::vector<int> kept = BucketKeypoints(all, image.size(), options.bucketing);
  std::vector<cv::KeyPoint> keypoints;
  keypoints.reserve(kept.size());
  for (int i : kept) keypoints.push_back(all[i]);
  return keypoints;
}

FeatureSet DescribeFeatures(const cv::Mat& image, std::vector<cv::KeyPoint> keypoints, cv::Feature2D& descriptor) {
  FeatureSet features;
  features.keypoints = std::move(keypoints);
  descriptor.compute(image, features.keypoints, features.descriptors);
  return features;
}

FeatureSet ExtractFeatures(const cv::Mat& image, const ExtractorOptions& options, cv::Feature2D& detector,
                           cv::Feature2D& descriptor, double* ms_detect, double* ms_describe) {
  auto start = std::chrono::steady_clock::now();
  std::vector<cv::KeyPoint> keypoints = DetectFeatures(image, options, detector);
  if (ms_detect != nullptr) *ms_detect = MsSince(start);
  start = std::chrono::steady_clock::now();
  FeatureSet features = DescribeFeatures(image, std::move(keypoints), descriptor);
  if (ms_describe != nullptr) *ms_describe = MsSince(start);
  return features;
}

bool DescribesKeypointsIndependently(const ExtractorOptions& options) {
  // Freak::compute describes each keypoint on its own and drops the ones it cannot describe in place, keeping the
  // order; OpenCV's ORB regroups keypoints by pyramid level.
  return options.descriptor == DescriptorType::kFreak;
}

void Append(const FeatureSet& tail, FeatureSet* head) {
  head->keypoints.insert(head->keypoints.end(), tail.keypoints.begin(), tail.keypoints.end());
  if (head->descriptors.empty()) {
    head->descriptors = tail.descriptors;
  } else if (!tail.descriptors.empty()) {
    cv::vconcat(head->descriptors, tail.descriptors, head->descriptors);
  }
}

}  // namespace cforb
