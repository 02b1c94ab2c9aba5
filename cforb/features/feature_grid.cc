#include "cforb/features/feature_grid.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace cforb {

FeatureGrid::FeatureGrid(const std::vector<cv::Point2f>& points, const std::vector<int>& ids,
                         const std::vector<const uint8_t*>& descriptors, int bytes, const cv::Size& image_size,
                         int cell_size)
    : cell_size_(cell_size), bytes_(bytes) {
  if (cell_size < 1 || points.size() != ids.size() || image_size.width < 1 || image_size.height < 1) {
    throw std::invalid_argument("FeatureGrid: needs cell_size >= 1, a non-empty image and one id per point");
  }
  if (descriptors.size() != points.size() || bytes < 1) {
    throw std::invalid_argument("FeatureGrid: needs one descriptor row per point and bytes >= 1");
  }
  cols_ = (image_size.width + cell_size - 1) / cell_size;
  rows_ = (image_size.height + cell_size - 1) / cell_size;
  std::vector<int> cell_of(points.size());
  start_.assign(static_cast<size_t>(cols_) * rows_ + 1, 0);
  for (size_t i = 0; i < points.size(); ++i) {
    cell_of[i] = CellY(points[i].y) * cols_ + CellX(points[i].x);
    ++start_[cell_of[i] + 1];
  }
  for (size_t c = 1; c < start_.size(); ++c) start_[c] += start_[c - 1];
  std::vector<int> fill(start_.begin(), start_.end() - 1);
  points_.resize(points.size());
  ids_.resize(points.size());
  descriptors_.resize(points.size() * bytes_);
  for (size_t i = 0; i < points.size(); ++i) {
    const int k = fill[cell_of[i]]++;
    points_[k] = points[i];
    ids_[k] = ids[i];
    std::memcpy(descriptors_.data() + static_cast<size_t>(k) * bytes_, descriptors[i], bytes_);
  }
}

int FeatureGrid::CellX(double x) const { return ClampedCell(x, cell_size_, cols_); }
int FeatureGrid::CellY(double y) const { return ClampedCell(y, cell_size_, rows_); }

}  // namespace cforb
