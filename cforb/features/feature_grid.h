#pragma once
// A uniform grid over a subset of keypoints, for the square-window searches of circular matching.
#include <cmath>
#include <vector>

#include <opencv2/core.hpp>

namespace cforb {

class FeatureGrid {
 public:
  // `ids[i]` is reported for `points[i]`. Points outside the image are clamped into the border cells.
  FeatureGrid(const std::vector<cv::Point2f>& points, const std::vector<int>& ids, const cv::Size& image_size,
              int cell_size = 32);

  // Calls visit(id, point) for every point with |x - cx| <= half and |y - cy| <= half.
  template <typename Visit>
  void ForEachInWindow(const cv::Point2f& center, double half, Visit&& visit) const {
    const int x0 = CellX(center.x - half), x1 = CellX(center.x + half);
    const int y0 = CellY(center.y - half), y1 = CellY(center.y + half);
    for (int cy = y0; cy <= y1; ++cy) {
      for (int cx = x0; cx <= x1; ++cx) {
        const int cell = cy * cols_ + cx;
        for (int k = start_[cell]; k < start_[cell + 1]; ++k) {
          const cv::Point2f& p = points_[k];
          if (std::abs(p.x - center.x) <= half && std::abs(p.y - center.y) <= half) visit(ids_[k], p);
        }
      }
    }
  }

 private:
  int CellX(double x) const;
  int CellY(double y) const;

  int cell_size_;
  int cols_;
  int rows_;
  std::vector<int> start_;  // CSR layout: entries of cell c are [start_[c], start_[c+1])
  std::vector<cv::Point2f> points_;
  std::vector<int> ids_;
};

}  // namespace cforb
