#include "cforb/features/bucketing.h"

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
