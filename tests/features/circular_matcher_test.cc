// MatchCircular against a brute-force reading of its definition (circular_matcher.h): every previous match and
// every current right feature is tested against the square windows, with the same acceptance rules. The
// matcher's grid, early exits and two-thread split must give exactly the same loops.
#include "cforb/features/circular_matcher.h"

#include <random>
#include <tuple>

#include <gtest/gtest.h>

#include "cforb/features/worker.h"

namespace cforb {
namespace {

constexpr int kBytes = 64;
const cv::Size kImage(1226, 370);

cv::Mat Flipped(const cv::Mat& row, int flips, std::mt19937* rng) {
  std::uniform_int_distribution<int> bit(0, 8 * kBytes - 1);
  cv::Mat out = row.clone();
  for (int k = 0; k < flips; ++k) {
    const int b = bit(*rng);
    out.at<uint8_t>(0, b / 8) ^= static_cast<uint8_t>(1 << (b % 8));
  }
  return out;
}

void Add(FeatureSet* set, const cv::Point2f& p, const cv::Mat& descriptor) {
  set->keypoints.emplace_back(p, 7.f);
  set->descriptors.push_back(descriptor);
}

// A previous stereo frame of n features and the current one: each feature moved by up to 40 px with noisy
// descriptors, some lost; look-alikes beside some features (ratio-test failures and exact ties) and random
// distractors in both right images.
void MakeFrames(uint32_t seed, StereoFeatures* prev, StereoFeatures* cur) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.f, 1225.f), v(0.f, 369.f), shift(-40.f, 40.f), disparity(1.f, 120.f);
  std::uniform_int_distribution<int> byte(0, 255), flips(0, 60), kind(0, 11);
  const int n = 500;
  for (int i = 0; i < n; ++i) {
    cv::Mat d(1, kBytes, CV_8U);
    for (int b = 0; b < kBytes; ++b) d.at<uint8_t>(0, b) = static_cast<uint8_t>(byte(rng));
    const cv::Point2f pl(u(rng), v(rng));
    const float disp = disparity(rng);
    const int prev_index = static_cast<int>(prev->left.keypoints.size());  // left and right grow together
    Add(&prev->left, pl, d);
    Add(&prev->right, cv::Point2f(pl.x - disp, pl.y), Flipped(d, flips(rng), &rng));
    prev->matches.push_back({prev_index, prev_index, 0, disp});
    const int k = kind(rng);
    if (k == 0) continue;  // lost in the current frame
    const cv::Point2f cl(pl.x + shift(rng), pl.y + shift(rng) / 4);
    const int left_index = static_cast<int>(cur->left.keypoints.size());
    Add(&cur->left, cl, Flipped(d, flips(rng), &rng));
    const cv::Mat right_descriptor = Flipped(d, flips(rng), &rng);
    const cv::Point2f beside(cl.x - disp + 3.f, cl.y + 2.f);
    if (k == 1) Add(&cur->right, beside, right_descriptor);  // a tie that the copy, the lower index, wins
    Add(&cur->right, cv::Point2f(cl.x - disp, cl.y), right_descriptor);
    cur->matches.push_back({left_index, static_cast<int>(cur->right.keypoints.size()) - 1, 0, disp});
    if (k == 2) {  // a tie that the current right feature, the lower index, wins
      Add(&cur->right, beside, right_descriptor);
    } else if (k == 3) {  // a current right feature nearer to the previous right one than the match's
      Add(&cur->right, beside, prev->right.descriptors.row(prev_index));
    } else if (k == 4) {  // a look-alike previous stereo match nearby
      const int j = static_cast<int>(prev->left.keypoints.size());
      Add(&prev->left, cv::Point2f(pl.x + 5.f, pl.y - 3.f), Flipped(d, 10, &rng));
      Add(&prev->right, cv::Point2f(pl.x + 5.f - disp, pl.y - 3.f), Flipped(d, 10, &rng));
      prev->matches.push_back({j, j, 0, disp});
    }
  }
  for (int i = 0; i < n; ++i) {  // distractors
    cv::Mat d(1, kBytes, CV_8U);
    for (int b = 0; b < kBytes; ++b) d.at<uint8_t>(0, b) = static_cast<uint8_t>(byte(rng));
    Add(i % 2 ? &cur->right : &prev->right, cv::Point2f(u(rng), v(rng)), d);
  }
}

// Best candidate by (distance, index) with the acceptance rules, or -1.
struct Candidates {
  int best = -1, best_distance = kNoMatch, second = kNoMatch;
  void Offer(int id, int d) {
    if (d == kNoMatch) return;
    if (d < best_distance || (d == best_distance && id < best)) {
      second = best_distance;
      best_distance = d;
      best = id;
    } else if (d < second) {
      second = d;
    }
  }
  int Accepted(int max_distance, double ratio) const {
    if (best < 0 || best_distance > max_distance) return -1;
    if (ratio < 1.0 && second != kNoMatch && best_distance >= ratio * second) return -1;
    return best;
  }
};

bool InSquare(const cv::Point2f& p, const cv::Point2f& center, double half) {
  return std::abs(p.x - center.x) <= half && std::abs(p.y - center.y) <= half;
}

std::vector<CircularMatch> BruteForce(const StereoFeatures& prev, const StereoFeatures& cur,
                                      const DescriptorDistance& distance, const CircularMatchOptions& options) {
  const int max_distance = static_cast<int>(options.max_distance_fraction * distance.Bits());
  std::vector<int> owner(prev.matches.size(), -1), owner_distance(prev.matches.size(), kNoMatch);
  for (int c = 0; c < static_cast<int>(cur.matches.size()); ++c) {
    const StereoMatch& cm = cur.matches[c];
    const cv::Point2f& lc = cur.left.keypoints[cm.left].pt;
    Candidates in_prev;
    for (int p = 0; p < static_cast<int>(prev.matches.size()); ++p) {
      const int l = prev.matches[p].left;
      if (!InSquare(prev.left.keypoints[l].pt, lc, options.prev_left_window_half)) continue;
      in_prev.Offer(p, distance(cur.left.descriptors.ptr<uint8_t>(cm.left), prev.left.descriptors.ptr<uint8_t>(l)));
    }
    const int p = in_prev.Accepted(max_distance, options.ratio);
    if (p < 0) continue;
    const StereoMatch& pm = prev.matches[p];
    const cv::Point2f rp = pm.RightPoint(prev.left);
    Candidates in_right;
    for (int r = 0; r < static_cast<int>(cur.right.keypoints.size()); ++r) {
      if (!InSquare(cur.right.keypoints[r].pt, rp, options.cur_right_window_half)) continue;
      in_right.Offer(r, distance(prev.right.descriptors.ptr<uint8_t>(pm.right), cur.right.descriptors.ptr<uint8_t>(r)));
    }
    if (in_right.Accepted(max_distance, options.ratio) != cm.right) continue;
    if (in_prev.best_distance < owner_distance[p]) {
      owner[p] = c;
      owner_distance[p] = in_prev.best_distance;
    }
  }
  std::vector<CircularMatch> loops;
  for (int p = 0; p < static_cast<int>(owner.size()); ++p) {
    if (owner[p] >= 0) loops.push_back({owner[p], p});
  }
  std::sort(loops.begin(), loops.end(), [](const CircularMatch& a, const CircularMatch& b) { return a.cur < b.cur; });
  return loops;
}

class CircularMatcherVsBruteForce : public ::testing::TestWithParam<std::tuple<double, int, bool>> {};

TEST_P(CircularMatcherVsBruteForce, SameLoops) {
  const auto [ratio, coarse, two_threads] = GetParam();
  StereoFeatures prev, cur;
  MakeFrames(5, &prev, &cur);
  CircularMatchOptions options;
  options.ratio = ratio;
  options.prev_left_window_half = 45.0;
  options.cur_right_window_half = 45.0;
  DescriptorDistance distance;
  distance.coarse_threshold = coarse;
  BackgroundWorker worker;
  const StereoRig rig{718.856, 607.1928, 185.2157, 0.5371657};
  const std::vector<CircularMatch> loops =
      MatchCircular(prev, cur, rig, kImage, distance, options, std::nullopt, two_threads ? &worker : nullptr);
  const std::vector<CircularMatch> reference = BruteForce(prev, cur, distance, options);
  ASSERT_EQ(loops.size(), reference.size());
  for (size_t i = 0; i < loops.size(); ++i) {
    EXPECT_EQ(loops[i].cur, reference[i].cur) << i;
    EXPECT_EQ(loops[i].prev, reference[i].prev) << i;
  }
  // 463 current matches; measured 315 loops with the ratio test, 371 without: the ties, look-alikes and nearer
  // copies refuse the rest, so every rejection rule is exercised.
  EXPECT_GT(loops.size(), 300u);
  EXPECT_LT(loops.size() + 80, cur.matches.size());
}

INSTANTIATE_TEST_SUITE_P(Variants, CircularMatcherVsBruteForce,
                         ::testing::Combine(::testing::Values(0.8, 1.0), ::testing::Values(-1, 48), ::testing::Bool()));

}  // namespace
}  // namespace cforb
