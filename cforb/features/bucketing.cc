#include "cforb/features/bucketing.h"

#include <algorithm>
#include <numeric>
#include <stdexcept>
#include <string>

namespace cforb {

void BucketingOptions::Check() const {
  if (cell_size < 1) throw std::invalid_argument("BucketingOptions.cell_size must be >= 1, got " + std::to_string(cell_size));
  if (max_per_cell < 0) {
    throw std::invalid_argument("BucketingOptions.max_per_cell must be >= 0 (0 = off), got " +
                                std::to_string(max_per_cell));
  }
}

std::vector<int> BucketKeypoints(const std::vector<cv::KeyPoint>& keypoints, const cv::Size& image_size,
                                 const BucketingOptions& options) {
  options.Check();
  std::vector<int> inside;
  inside.reserve(keypoints.size());
  for (int i = 0; i < static_cast<int>(keypoints.size()); ++i) {
    const cv::Point2f& p = keypoints[i].pt;
    if (p.x >= 0.f && p.y >= 0.f && p.x < image_size.width && p.y < image_size.height) inside.push_back(i);
  }
  if (options.max_per_cell == 0) return inside;

  // Strongest first, then keep a keypoint while its cell has room.
  std::stable_sort(inside.begin(), inside.end(),
                   [&](int a, int b) { return keypoints[a].response > keypoints[b].response; });
  const int cols = (image_size.width + options.cell_size - 1) / options.cell_size;
  const int rows = (image_size.height + options.cell_size - 1) / options.cell_size;
  std::vector<int> count(static_cast<size_t>(cols) * rows, 0);
  std::vector<int> kept;
  for (int i : inside) {
    const int cx = static_cast<int>(keypoints[i].pt.x) / options.cell_size;
    const int cy = static_cast<int>(keypoints[i].pt.y) / options.cell_size;
    int& n = count[static_cast<size_t>(cy) * cols + cx];
    if (n < options.max_per_cell) {
      ++n;
      kept.push_back(i);
    }
  }
  std::sort(kept.begin(), kept.end());
  return kept;
}

}  // namespace cforb
