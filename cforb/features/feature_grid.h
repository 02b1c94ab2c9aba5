#pragma once
// A uniform grid over a subset of keypoints, for the square-window searches of circular matching.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "cforb/features/hamming.h"

namespace cforb {

// floor(coordinate / cell_size) clamped to [0, count - 1], in floating point first: a far-off (or NaN)
// coordinate must not overflow the int cast.
inline int ClampedCell(double coordinate, int cell_size, int count) {
  const double c = std::floor(coordinate / cell_size);
  if (!(c > 0.0)) return 0;
  return c >= count - 1 ? count - 1 : static_cast<int>(c);
}

class FeatureGrid {
 public:
  // Entry of points[i] reports ids[i] and descriptors[i] (a row of `bytes`). Points outside the image are clamped
  // into the border cells. The descriptor rows are copied in the grid's own order, so a window's candidates are
  // read from contiguous memory rather than from rows scattered over the feature set.
  FeatureGrid(const std::vector<cv::Point2f>& points, const std::vector<int>& ids,
              const std::vector<const uint8_t*>& descriptors, int bytes, const cv::Size& image_size,
              int cell_size = 32);

  // The window test: |x - cx| <= half and |y - cy| <= half. Both comparisons are evaluated (`&`, not `&&`), so
  // it compiles without a branch.
  static bool InWindow(const cv::Point2f& p, const cv::Point2f& center, double half) {
    return static_cast<int>(std::abs(p.x - center.x) <= half) & static_cast<int>(std::abs(p.y - center.y) <= half);
  }

  // Calls visit(k) for every entry k with |x - cx| <= half and |y - cy| <= half while visit returns true; false
  // when a visit stopped the walk. The entries of one row of cells are contiguous (row-major cells), and the
  // window test is branch-free with the hits gathered first: about half of the walked entries lie outside the
  // window, and a branch on each was mispredicted often enough to dominate the circular search's time.
  template <typename Visit>
  CFORB_ALWAYS_INLINE bool ForEachInWindow(const cv::Point2f& center, double half, Visit&& visit) const {
    constexpr int kChunk = 32;
    const int x0 = CellX(center.x - half), x1 = CellX(center.x + half);
    for (int cy = CellY(center.y - half), y1 = CellY(center.y + half); cy <= y1; ++cy) {
      const int end = start_[cy * cols_ + x1 + 1];
      for (int k = start_[cy * cols_ + x0]; k < end;) {
        int hits[kChunk];
        int n = 0;
        for (const int chunk_end = std::min(end, k + kChunk); k < chunk_end; ++k) {
          hits[n] = k;
          n += static_cast<int>(InWindow(points_[k], center, half));
        }
        for (int i = 0; i < n; ++i) {
          if (!visit(hits[i])) return false;
        }
      }
    }
    return true;
  }

  int Id(int k) const { return ids_[k]; }
  const uint8_t* Descriptor(int k) const { return descriptors_.data() + static_cast<size_t>(k) * bytes_; }

 private:
  int CellX(double x) const;
  int CellY(double y) const;

  int cell_size_;
  int cols_;
  int rows_;
  int bytes_;
  std::vector<int> start_;  // CSR layout: entries of cell c are [start_[c], start_[c+1])
  std::vector<cv::Point2f> points_;
  std::vector<int> ids_;
  std::vector<uint8_t> descriptors_;  // bytes_ per entry, in entry order
};

}  // namespace cforb
