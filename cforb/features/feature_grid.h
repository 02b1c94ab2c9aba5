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
    const Cells cells = CellsOf(center, half);
    for (int cy = cells.y0; cy <= cells.y1; ++cy) {
      for (int cx = cells.x0; cx <= cells.x1; ++cx) {
        const int cell = cy * cols_ + cx;
        for (int k = start_[cell]; k < start_[cell + 1]; ++k) {
          if (InWindow(k, center, half)) visit(ids_[k], points_[k]);
        }
      }
    }
  }

  // The same walk by hand, for loops that must not go through a callback (the matchers' popcount-dispatched
  // loops, whose distance cannot be inlined into a lambda): cells [x0, x1] x [y0, y1], entries [Begin, End) of
  // each, and the exact window test of an entry.
  struct Cells {
    int x0, x1, y0, y1;
  };
  Cells CellsOf(const cv::Point2f& center, double half) const {
    return {CellX(center.x - half), CellX(center.x + half), CellY(center.y - half), CellY(center.y + half)};
  }
  int Begin(int cx, int cy) const { return start_[cy * cols_ + cx]; }
  int End(int cx, int cy) const { return start_[cy * cols_ + cx + 1]; }
  bool InWindow(int k, const cv::Point2f& center, double half) const {
    const cv::Point2f& p = points_[k];
    return std::abs(p.x - center.x) <= half && std::abs(p.y - center.y) <= half;
  }
  int Id(int k) const { return ids_[k]; }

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
