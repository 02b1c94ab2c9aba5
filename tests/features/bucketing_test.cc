#include "cforb/features/bucketing.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <stdexcept>

#include <gtest/gtest.h>

namespace cforb {
namespace {

std::vector<cv::KeyPoint> RandomKeypoints(int n, const cv::Size& size, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> x(0.f, size.width - 1e-3f), y(0.f, size.height - 1e-3f), r(0.f, 1.f);
  std::vector<cv::KeyPoint> keypoints;
  for (int i = 0; i < n; ++i) keypoints.emplace_back(cv::Point2f(x(rng), y(rng)), 7.f, -1.f, r(rng));
  return keypoints;
}

int CellOf(const cv::KeyPoint& k, int cell, int cols) {
  return static_cast<int>(k.pt.y) / cell * cols + static_cast<int>(k.pt.x) / cell;
}

TEST(BucketingTest, KeepsAtMostNPerCellAndTheStrongest) {
  const cv::Size size(1226, 370);
  const auto keypoints = RandomKeypoints(5000, size, 1);
  BucketingOptions options;
  options.cell_size = 50;
  options.max_per_cell = 3;
  const std::vector<int> kept = BucketKeypoints(keypoints, size, options);
  const int cols = (size.width + 49) / 50;

  std::map<int, int> count;
  std::map<int, float> weakest_kept;
  for (int i : kept) {
    const int c = CellOf(keypoints[i], 50, cols);
    ++count[c];
    weakest_kept[c] = count[c] == 1 ? keypoints[i].response : std::min(weakest_kept[c], keypoints[i].response);
  }
  for (const auto& [cell, n] : count) EXPECT_LE(n, 3) << "cell " << cell;
  // 5000 uniform points over 200 cells: every cell has more than 3, so each keeps exactly 3.
  EXPECT_EQ(kept.size(), 25u * 8u * 3u);
  // Nothing dropped is stronger than the weakest kept one of its cell.
  std::vector<bool> is_kept(keypoints.size(), false);
  for (int i : kept) is_kept[i] = true;
  for (size_t i = 0; i < keypoints.size(); ++i) {
    if (!is_kept[i]) EXPECT_LE(keypoints[i].response, weakest_kept[CellOf(keypoints[i], 50, cols)]);
  }
  EXPECT_TRUE(std::is_sorted(kept.begin(), kept.end()));
}

TEST(BucketingTest, SpreadsAClusteredSetOverTheImage) {
  const cv::Size size(400, 200);
  // A dense strong cluster in one corner and a few weak keypoints everywhere else.
  auto keypoints = RandomKeypoints(2000, cv::Size(50, 50), 2);
  for (auto& k : keypoints) k.response += 10.f;
  const auto sparse = RandomKeypoints(400, size, 3);
  keypoints.insert(keypoints.end(), sparse.begin(), sparse.end());

  BucketingOptions options;
  options.cell_size = 50;
  options.max_per_cell = 2;
  const std::vector<int> kept = BucketKeypoints(keypoints, size, options);
  std::map<int, int> count;
  for (int i : kept) ++count[CellOf(keypoints[i], 50, 8)];
  EXPECT_EQ(count.size(), 32u);  // every one of the 8 x 4 cells is represented
  EXPECT_EQ(count[0], 2);        // and the cluster keeps only 2 of its 2000
  EXPECT_EQ(kept.size(), 64u);
}

TEST(BucketingTest, ZeroMaxKeepsEverythingInside) {
  const cv::Size size(100, 100);
  auto keypoints = RandomKeypoints(50, size, 4);
  keypoints.emplace_back(cv::Point2f(-1.f, 5.f), 7.f);
  keypoints.emplace_back(cv::Point2f(5.f, 100.f), 7.f);
  BucketingOptions options;
  options.max_per_cell = 0;
  EXPECT_EQ(BucketKeypoints(keypoints, size, options).size(), 50u);
}

// The definition BucketKeypoints implements with per-cell selections: a stable sort of the inside keypoints by
// response, then each cell keeps its first max_per_cell, returned in index order.
std::vector<int> BucketBySortingEverything(const std::vector<cv::KeyPoint>& keypoints, const cv::Size& size,
                                           int cell, int max_per_cell) {
  std::vector<int> inside;
  for (int i = 0; i < static_cast<int>(keypoints.size()); ++i) {
    const cv::Point2f& p = keypoints[i].pt;
    if (p.x >= 0.f && p.y >= 0.f && p.x < size.width && p.y < size.height) inside.push_back(i);
  }
  std::stable_sort(inside.begin(), inside.end(),
                   [&](int a, int b) { return keypoints[a].response > keypoints[b].response; });
  const int cols = (size.width + cell - 1) / cell;
  std::map<int, int> count;
  std::vector<int> kept;
  for (int i : inside) {
    if (count[CellOf(keypoints[i], cell, cols)]++ < max_per_cell) kept.push_back(i);
  }
  std::sort(kept.begin(), kept.end());
  return kept;
}

TEST(BucketingTest, SameAsAStableSortOfEverythingWithTiesAndOutsiders) {
  const cv::Size size(1241, 376);
  auto keypoints = RandomKeypoints(6000, size, 5);
  // Responses on 20 levels: many ties inside a cell, which must go to the lower index.
  // Negative responses (Harris' can be) and both zeros, which compare equal.
  for (auto& k : keypoints) k.response = std::floor(k.response * 20.f) - 8.f;
  for (size_t i = 0; i < keypoints.size(); i += 7) keypoints[i].response = i % 2 == 0 ? -0.f : 0.f;
  keypoints.emplace_back(cv::Point2f(-0.5f, 5.f), 7.f, -1.f, 100.f);
  keypoints.emplace_back(cv::Point2f(5.f, 376.f), 7.f, -1.f, 100.f);
  keypoints.emplace_back(cv::Point2f(1241.f, 3.f), 7.f, -1.f, 100.f);
  for (int cell : {1, 7, 50, 400}) {
    for (int max_per_cell : {1, 2, 16, 32, 1000}) {
      BucketingOptions options;
      options.cell_size = cell;
      options.max_per_cell = max_per_cell;
      EXPECT_EQ(BucketKeypoints(keypoints, size, options), BucketBySortingEverything(keypoints, size, cell, max_per_cell))
          << "cell " << cell << ", max " << max_per_cell;
    }
  }
}

TEST(BucketingTest, CheckRejectsBadValues) {
  BucketingOptions options;
  EXPECT_NO_THROW(options.Check());
  options.cell_size = 0;
  EXPECT_THROW(options.Check(), std::invalid_argument);
  options = BucketingOptions();
  options.max_per_cell = -1;
  EXPECT_THROW(options.Check(), std::invalid_argument);
}

}  // namespace
}  // namespace cforb
