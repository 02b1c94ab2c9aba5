#pragma once
// Hamming distances of binary descriptors (CV_8U rows), with the FREAK paper's coarse-to-fine cascade.
#include <cstdint>
#include <cstring>
#include <limits>

namespace cforb {

// Bits set in a 64-bit word. Without -mpopcnt (the default x86-64 target) __builtin_popcountll is a call into
// libgcc, which the profile showed as 3% of a frame; the SWAR form inlines to a dozen instructions.
inline int PopCount64(uint64_t x) {
#if defined(__POPCNT__)
  return __builtin_popcountll(x);
#else
  x = x - ((x >> 1) & 0x5555555555555555ULL);
  x = (x & 0x3333333333333333ULL) + ((x >> 2) & 0x3333333333333333ULL);
  x = (x + (x >> 4)) & 0x0F0F0F0F0F0F0F0FULL;
  return static_cast<int>((x * 0x0101010101010101ULL) >> 56);
#endif
}

inline int HammingDistance(const uint8_t* a, const uint8_t* b, int bytes) {
  int d = 0;
  int i = 0;
  for (; i + 8 <= bytes; i += 8) {
    uint64_t x, y;
    std::memcpy(&x, a + i, 8);
    std::memcpy(&y, b + i, 8);
    d += PopCount64(x ^ y);
  }
  for (; i < bytes; ++i) d += PopCount64(static_cast<uint64_t>(a[i] ^ b[i]));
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
