#include "cforb/features/stereo_matcher.h"

#include <cstdio>
#include <random>
#include <stdexcept>
#include <tuple>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "cforb/features/worker.h"

namespace cforb {
namespace {

// Left features at random positions; the right image holds noisy copies of most of them shifted by a random
// disparity and row jitter, plus random distractors. Integer-valued coordinates so some pairs sit exactly on the
// band's edges.
void MakeRandomPair(uint32_t seed, FeatureSet* left, FeatureSet* right) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> u(0, 1225), v(0, 369), byte(0, 255), disparity(-10, 160), jitter(-3, 3);
  std::uniform_int_distribution<int> flips(0, 80), bit(0, 511);
  const int n = 600;
  left->keypoints.clear();
  right->keypoints.clear();
  left->descriptors.create(n, 64, CV_8U);
  std::vector<cv::Mat> right_rows;
  for (int i = 0; i < n; ++i) {
    const cv::Point2f p(u(rng), v(rng));
    left->keypoints.emplace_back(p, 7.f);
    for (int b = 0; b < 64; ++b) left->descriptors.at<uint8_t>(i, b) = static_cast<uint8_t>(byte(rng));
    if (i % 5 != 0) {
      right->keypoints.emplace_back(cv::Point2f(p.x - disparity(rng), p.y + jitter(rng)), 7.f);
      cv::Mat row = left->descriptors.row(i).clone();
      for (int k = flips(rng); k > 0; --k) {
        const int b = bit(rng);
        row.at<uint8_t>(0, b / 8) ^= static_cast<uint8_t>(1 << (b % 8));
      }
      right_rows.push_back(row);
    }
  }
  for (int i = 0; i < n / 2; ++i) {  // distractors
    right->keypoints.emplace_back(cv::Point2f(u(rng), v(rng)), 7.f);
    cv::Mat row(1, 64, CV_8U);
    for (int b = 0; b < 64; ++b) row.at<uint8_t>(0, b) = static_cast<uint8_t>(byte(rng));
    right_rows.push_back(row);
  }
  cv::vconcat(right_rows, right->descriptors);
}

// The reference: every left-right pair, kept when in the band, same acceptance rules.
std::vector<StereoMatch> BruteForce(const FeatureSet& left, const FeatureSet& right, const DescriptorDistance& distance,
                                    const StereoMatchOptions& options) {
  const int nl = static_cast<int>(left.keypoints.size()), nr = static_cast<int>(right.keypoints.size());
  std::vector<std::vector<int>> d(nl, std::vector<int>(nr, kNoMatch));
  for (int l = 0; l < nl; ++l) {
    for (int r = 0; r < nr; ++r) {
      if (InStereoBand(left.keypoints[l].pt, right.keypoints[r].pt, options)) {
        d[l][r] = distance(left.descriptors.ptr<uint8_t>(l), right.descriptors.ptr<uint8_t>(r));
      }
    }
  }
  auto best_right = [&](int l, int* second) {
    int best = -1;
    *second = kNoMatch;
    for (int r = 0; r < nr; ++r) {
      if (d[l][r] == kNoMatch) continue;
      if (best < 0 || d[l][r] < d[l][best]) {
        if (best >= 0) *second = d[l][best];
        best = r;
      } else if (d[l][r] < *second) {
        *second = d[l][r];
      }
    }
    return best;
  };
  auto best_left = [&](int r) {
    int best = -1;
    for (int l = 0; l < nl; ++l) {
      if (d[l][r] != kNoMatch && (best < 0 || d[l][r] < d[best][r])) best = l;
    }
    return best;
  };
  const int max_distance = static_cast<int>(options.max_distance_fraction * distance.Bits());
  std::vector<StereoMatch> matches;
  for (int l = 0; l < nl; ++l) {
    int second = kNoMatch;
    const int r = best_right(l, &second);
    if (r < 0 || d[l][r] > max_distance) continue;
    if (options.ratio < 1.0 && second != kNoMatch && d[l][r] >= options.ratio * second) continue;
    if (options.mutual && best_left(r) != l) continue;
    matches.push_back({l, r, d[l][r]});
  }
  return matches;
}

class StereoMatcherVsBruteForce : public ::testing::TestWithParam<std::tuple<double, bool, int>> {};

TEST_P(StereoMatcherVsBruteForce, SameMatches) {
  const auto [ratio, mutual, coarse] = GetParam();
  FeatureSet left, right;
  MakeRandomPair(7, &left, &right);
  StereoMatchOptions options;
  options.ratio = ratio;
  options.mutual = mutual;
  DescriptorDistance distance;
  distance.coarse_threshold = coarse;
  const auto fast = MatchStereo(left, right, distance, options);
  BackgroundWorker worker;  // the two halves of the left features on two threads
  const auto split = MatchStereo(left, right, distance, options, &worker);
  const auto reference = BruteForce(left, right, distance, options);
  ASSERT_EQ(fast.size(), reference.size());
  ASSERT_EQ(split.size(), reference.size());
  for (size_t i = 0; i < fast.size(); ++i) {
    EXPECT_EQ(fast[i].left, reference[i].left);
    EXPECT_EQ(fast[i].right, reference[i].right);
    EXPECT_EQ(fast[i].distance, reference[i].distance);
    EXPECT_EQ(split[i].left, reference[i].left);
    EXPECT_EQ(split[i].right, reference[i].right);
  }
  // The data holds 480 true pairs of which about 85 % are in the band; the tests must find most of them.
  EXPECT_GT(fast.size(), 300u);
  for (const StereoMatch& m : fast) EXPECT_TRUE(InStereoBand(left.keypoints[m.left].pt, right.keypoints[m.right].pt, options));
}

INSTANTIATE_TEST_SUITE_P(Variants, StereoMatcherVsBruteForce,
                         ::testing::Combine(::testing::Values(1.0, 0.8), ::testing::Bool(), ::testing::Values(-1, 40)));

TEST(StereoMatcherTest, BandEdgesAreInclusive) {
  StereoMatchOptions options;
  options.max_vertical_px = 2.0;
  options.min_disparity = 0.0;
  options.max_disparity = 100.0;
  EXPECT_TRUE(InStereoBand({500, 100}, {500, 102}, options));
  EXPECT_FALSE(InStereoBand({500, 100}, {500, 102.5f}, options));
  EXPECT_TRUE(InStereoBand({500, 100}, {400, 100}, options));
  EXPECT_FALSE(InStereoBand({500, 100}, {399, 100}, options));
  EXPECT_FALSE(InStereoBand({500, 100}, {501, 100}, options));  // negative disparity
}

TEST(StereoMatcherTest, RefinesDisparityToSubPixel) {
  // A smooth random texture and its copy shifted left by a known fractional disparity.
  cv::Mat noise(200, 300, CV_8U);
  cv::RNG rng(5);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 256);
  cv::Mat left;
  cv::GaussianBlur(noise, left, cv::Size(0, 0), 2.0);
  for (double truth : {10.0, 10.3, 10.5, 11.8}) {
    cv::Mat right;
    const cv::Mat shift = (cv::Mat_<double>(2, 3) << 1, 0, -truth, 0, 1, 0);  // right(x) = left(x + truth)
    cv::warpAffine(left, right, shift, left.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
    FeatureSet features;
    std::vector<StereoMatch> matches;
    for (int i = 0; i < 20; ++i) {
      features.keypoints.emplace_back(cv::Point2f(60.f + 10 * i, 40.f + 6 * i), 7.f);
      matches.push_back({i, i, 0, static_cast<float>(std::round(truth))});
    }
    RefineDisparities(left, right, features, StereoMatchOptions(), &matches);
    double worst = 0.0;
    for (const StereoMatch& m : matches) worst = std::max(worst, std::abs(m.disparity - truth));
    // A parabola through SAD costs is biased towards integer disparities (SAD is V-shaped, not parabolic):
    // measured worst errors 0.05 / 0.19 / 0.16 / 0.23 px for the four shifts (unrefined: 0 / 0.3 / 0.5 / 0.2).
    std::printf("true disparity %.1f: worst refined error %.3f px\n", truth, worst);
    EXPECT_LT(worst, 0.3) << "true disparity " << truth;
  }
}

// The matchers use the POPCNT instruction when the CPU has it (the brute force above counts with the portable SWAR
// form, so SameMatches compares the two); here the two counts word by word, including the extremes.
TEST(StereoMatcherTest, HardwareAndPortablePopCountAgree) {
  std::mt19937_64 rng(11);
  std::vector<uint64_t> words = {0, ~0ULL, 1, 1ULL << 63, 0x5555555555555555ULL};
  for (int i = 0; i < 10000; ++i) words.push_back(rng() & rng());
  for (uint64_t w : words) {
    EXPECT_EQ(SwarPopCount::Count(w), __builtin_popcountll(w)) << w;
    if (HasPopcntInstruction()) EXPECT_EQ(HardwarePopCount::Count(w), __builtin_popcountll(w)) << w;
  }
}

// PatchSad's 8-byte SSE2 rows (h <= 3) against the plain double loop, all over two random images including the
// right and bottom edges, where it must fall back to the loop or stay inside the rows.
TEST(StereoMatcherTest, PatchSadEqualsThePlainSum) {
  cv::Mat a(40, 53, CV_8U), b(40, 53, CV_8U);
  cv::RNG rng(3);
  rng.fill(a, cv::RNG::UNIFORM, 0, 256);
  rng.fill(b, cv::RNG::UNIFORM, 0, 256);
  for (int h = 0; h <= 5; ++h) {
    for (int v = h; v + h < a.rows; v += 3) {
      for (int u = h; u + h < a.cols; ++u) {
        const int ub = a.cols - 1 - u;  // the mirrored column: near the right edge when u is near the left
        int plain = 0;
        for (int dy = -h; dy <= h; ++dy) {
          for (int dx = -h; dx <= h; ++dx) {
            plain += std::abs(a.at<uint8_t>(v + dy, u + dx) - b.at<uint8_t>(v + dy, ub + dx));
          }
        }
        ASSERT_EQ(PatchSad(a, b, u, v, ub, v, h), plain) << "h " << h << " u " << u << " v " << v;
      }
    }
  }
}

TEST(StereoMatcherTest, CheckRejectsBadValues) {
  auto rejects = [](auto mutate) {
    StereoMatchOptions options;
    mutate(options);
    EXPECT_THROW(options.Check(), std::invalid_argument);
  };
  EXPECT_NO_THROW(StereoMatchOptions().Check());
  rejects([](StereoMatchOptions& o) { o.max_vertical_px = -1; });
  rejects([](StereoMatchOptions& o) { o.min_disparity = -1; });
  rejects([](StereoMatchOptions& o) { o.max_disparity = o.min_disparity - 1; });
  rejects([](StereoMatchOptions& o) { o.max_distance_fraction = 0; });
  rejects([](StereoMatchOptions& o) { o.ratio = 1.5; });
  rejects([](StereoMatchOptions& o) { o.max_vertical_px = std::nan(""); });
}

}  // namespace
}  // namespace cforb
