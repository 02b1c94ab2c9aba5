#include "cforb/features/bucketing.h"

#include <algorithm>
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
  const int n = static_cast<int>(keypoints.size());
  auto inside = [&](const cv::Point2f& p) {
    return p.x >= 0.f && p.y >= 0.f && p.x < image_size.width && p.y < image_size.height;
  };
  std::vector<int> kept;
  if (options.max_per_cell == 0) {
    kept.reserve(keypoints.size());
    for (int i = 0; i < n; ++i) {
      if (inside(keypoints[i].pt)) kept.push_back(i);
    }
    return kept;
  }

  // Each cell keeps its max_per_cell strongest under the total order (response descending, index ascending): the
  // keypoints a stable sort by response would put first. The indices are grouped by cell with a counting sort, and
  // only a cell holding more than max_per_cell needs a selection (nth_element) -- no sort of the whole image.
  const int cols = (image_size.width + options.cell_size - 1) / options.cell_size;
  const int rows = (image_size.height + options.cell_size - 1) / options.cell_size;
  std::vector<int> cell(keypoints.size(), -1);
  std::vector<int> start(static_cast<size_t>(cols) * rows + 1, 0);
  for (int i = 0; i < n; ++i) {
    const cv::Point2f& p = keypoints[i].pt;
    if (!inside(p)) continue;
    cell[i] = static_cast<int>(p.y) / options.cell_size * cols + static_cast<int>(p.x) / options.cell_size;
    ++start[cell[i] + 1];
  }
  for (size_t c = 1; c < start.size(); ++c) start[c] += start[c - 1];
  std::vector<int> by_cell(static_cast<size_t>(start.back()));
  {
    std::vector<int> next(start.begin(), start.end() - 1);
    for (int i = 0; i < n; ++i) {
      if (cell[i] >= 0) by_cell[next[cell[i]]++] = i;
    }
  }
  const auto stronger = [&](int a, int b) {
    const float ra = keypoints[a].response, rb = keypoints[b].response;
    return ra > rb || (ra == rb && a < b);
  };
  std::vector<char> keep(keypoints.size(), 0);
  for (size_t c = 0; c + 1 < start.size(); ++c) {
    const auto first = by_cell.begin() + start[c], last = by_cell.begin() + start[c + 1];
    if (last - first > options.max_per_cell) {
      std::nth_element(first, first + (options.max_per_cell - 1), last, stronger);
      for (auto it = first; it != first + options.max_per_cell; ++it) keep[*it] = 1;
    } else {
      for (auto it = first; it != last; ++it) keep[*it] = 1;
    }
  }
  kept.reserve(by_cell.size());
  for (int i = 0; i < n; ++i) {
    if (keep[i]) kept.push_back(i);
  }
  return kept;
}

}  // namespace cforb
