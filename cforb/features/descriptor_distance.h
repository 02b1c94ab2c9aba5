#pragma once
// The distance every matcher uses: plain Hamming, or the FREAK cascade when the descriptor is FREAK's 64 bytes.
#include <cmath>
#include <cstdint>

#include "cforb/features/hamming.h"

namespace cforb {

struct DescriptorDistance {
  int bytes = 64;
  int coarse_threshold = -1;  // bits of the first 16 bytes; < 0 disables the cascade

  int Bits() const { return 8 * bytes; }
  // kNoMatch when the cascade rejects the pair on its coarse bytes.
  int operator()(const uint8_t* a, const uint8_t* b) const { return With<SwarPopCount>(a, b); }
  // The same with a popcount policy (hamming.h), for the matchers' dispatched inner loops.
  template <typename Pop>
  CFORB_ALWAYS_INLINE int With(const uint8_t* a, const uint8_t* b) const {
    if (coarse_threshold >= 0) return CascadeHammingDistanceWith<Pop>(a, b, bytes, coarse_threshold);
    return HammingDistanceWith<Pop>(a, b, bytes);
  }
  // With(a, b) when it is at most `bound`, kNoMatch otherwise; cheaper for pairs beyond the bound.
  template <typename Pop>
  CFORB_ALWAYS_INLINE int WithBound(const uint8_t* a, const uint8_t* b, int bound) const {
    return BoundedHammingDistanceWith<Pop>(a, b, bytes, coarse_threshold, bound);
  }
};

// The largest distance d with ratio * d <= limit, in the double arithmetic of the matchers' ratio tests
// (best >= ratio * second fails): a candidate farther than that cannot fail the ratio test of a best at `limit` or
// below. ratio >= 1 (no ratio test) gives `limit`.
inline int RatioBound(int limit, double ratio) {
  if (ratio >= 1.0) return limit;
  int bound = static_cast<int>(std::floor(limit / ratio));
  while (ratio * (bound + 1) <= limit) ++bound;
  while (bound > 0 && ratio * bound > limit) --bound;
  return bound;
}

}  // namespace cforb
