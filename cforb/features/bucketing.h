#pragma once
// Feature bucketing: a regular image grid that keeps only the strongest keypoints of every cell, so features
// cover the whole image instead of clustering on the most textured object (paper section IV-B names a uniform
// spread as the reason for its best results; libviso2 keeps 2 per 50x50 px cell).
#include <vector>

#include <opencv2/core.hpp>

namespace cforb {

struct BucketingOptions {
  int cell_size = 50;    // px, square cells
  int max_per_cell = 16;  // strongest kept per cell; 0 disables bucketing

  void Check() const;
};

// Indices into `keypoints` of the kept ones, in increasing index order. Strength is KeyPoint::response; ties go to
// the lower index, so the result is deterministic. Keypoints outside `image_size` are dropped.
std::vector<int> BucketKeypoints(const std::vector<cv::KeyPoint>& keypoints, const cv::Size& image_size,
                                 const BucketingOptions& options);

}  // namespace cforb
