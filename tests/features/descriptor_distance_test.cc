// The bounded cascade distance (DescriptorDistance::WithBound) against the plain cascade, and RatioBound against
// the ratio test it stands for: the matchers' early exits are exact only if both are.
#include "cforb/features/descriptor_distance.h"

#include <random>
#include <vector>

#include <gtest/gtest.h>

namespace cforb {
namespace {

// Pairs from identical to unrelated: b is a copy of a with a random number of flipped bits, so distances (and
// coarse distances) cover the whole range, ties included.
std::vector<std::vector<uint8_t>> RandomPairs(int bytes, int count, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> byte(0, 255), bit(0, 8 * bytes - 1), flips(0, 4 * bytes);
  std::vector<std::vector<uint8_t>> out;
  for (int i = 0; i < count; ++i) {
    std::vector<uint8_t> a(bytes), b;
    for (uint8_t& x : a) x = static_cast<uint8_t>(byte(rng));
    b = a;
    for (int k = flips(rng); k > 0; --k) {
      const int j = bit(rng);
      b[j / 8] ^= static_cast<uint8_t>(1 << (j % 8));
    }
    out.push_back(a);
    out.push_back(b);
  }
  return out;
}

TEST(DescriptorDistanceTest, WithBoundIsTheDistanceWithinTheBoundAndNoMatchBeyond) {
  for (int bytes : {8, 16, 20, 32, 64}) {
    const auto pairs = RandomPairs(bytes, 400, 11 + bytes);
    for (int coarse : {-1, 0, 48, 128}) {
      DescriptorDistance distance;
      distance.bytes = bytes;
      distance.coarse_threshold = coarse;
      int within = 0, beyond = 0;
      for (size_t i = 0; i < pairs.size(); i += 2) {
        const uint8_t* a = pairs[i].data();
        const uint8_t* b = pairs[i + 1].data();
        const int d = distance(a, b);
        const int near = d == kNoMatch ? 64 : d;  // bounds around the distance, or mid-range when rejected
        for (int bound : {0, 1, near - 1, near, near + 1, 40, 100, 160, 512}) {
          const int bounded = distance.WithBound<SwarPopCount>(a, b, bound);
          const int expected = d != kNoMatch && d <= bound ? d : kNoMatch;
          ASSERT_EQ(bounded, expected) << "bytes " << bytes << " coarse " << coarse << " bound " << bound;
          if (HasPopcntInstruction()) ASSERT_EQ(distance.WithBound<HardwarePopCount>(a, b, bound), expected);
          (expected == kNoMatch ? beyond : within) += 1;
        }
      }
      EXPECT_GT(within, 50) << "bytes " << bytes << " coarse " << coarse;  // coarse 0 passes few pairs
      EXPECT_GT(beyond, 400) << "bytes " << bytes << " coarse " << coarse;
    }
  }
}

TEST(DescriptorDistanceTest, RatioBoundIsTheLastDistanceTheRatioTestRefuses) {
  for (double ratio : {0.8, 0.7, 0.75, 0.9, 1.0 / 3.0, 0.999, 1.0}) {
    for (int limit = 0; limit <= 512; ++limit) {
      const int bound = RatioBound(limit, ratio);
      if (ratio >= 1.0) {
        EXPECT_EQ(bound, limit);
        continue;
      }
      // A best at `limit` fails the test `best >= ratio * second` for every second up to the bound, not beyond.
      EXPECT_TRUE(limit >= ratio * bound) << ratio << " " << limit;
      EXPECT_FALSE(limit >= ratio * (bound + 1)) << ratio << " " << limit;
    }
  }
  EXPECT_EQ(RatioBound(128, 0.8), 160);
  EXPECT_EQ(RatioBound(0, 0.8), 0);
}

}  // namespace
}  // namespace cforb
