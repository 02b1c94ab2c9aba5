#pragma once
// Hamming distances of binary descriptors (CV_8U rows), with the FREAK paper's coarse-to-fine cascade.
#include <cstdint>
#include <cstring>
#include <limits>

namespace cforb {

inline int HammingDistance(const uint8_t* a, const uint8_t* b, int bytes) {
  int d = 0;
  int i = 0;
  for (; i + 8 <= bytes; i += 8) {
    uint64_t x, y;
    std::memcpy(&x, a + i, 8);
    std::memcpy(&y, b + i, 8);
    d += __builtin_popcountll(x ^ y);
  }
  for (; i < bytes; ++i) d += __builtin_popcount(static_cast<unsigned>(a[i] ^ b[i]));
  return d;
}

constexpr int kNoMatch = std::numeric_limits<int>::max();

// FREAK cascade (Alahi et al. 2012, section 4.3): the first 16 bytes hold the coarse, peripheral tests; only
// when they differ by at most `coarse_threshold` bits is the remainder compared. Returns kNoMatch otherwise.
inline int CascadeHammingDistance(const uint8_t* a, const uint8_t* b, int bytes, int coarse_threshold) {
  constexpr int kCoarseBytes = 16;
  if (bytes <= kCoarseBytes) return HammingDistance(a, b, bytes);
  const int coarse = HammingDistance(a, b, kCoarseBytes);
  if (coarse > coarse_threshold) return kNoMatch;
  return coarse + HammingDistance(a + kCoarseBytes, b + kCoarseBytes, bytes - kCoarseBytes);
}

}  // namespace cforb
