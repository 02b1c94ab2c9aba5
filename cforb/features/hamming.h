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

#if defined(__GNUC__) || defined(__clang__)
#define CFORB_ALWAYS_INLINE inline __attribute__((always_inline))
#else
#define CFORB_ALWAYS_INLINE inline
#endif

// Popcount policies for the distance templates below. The matchers compile their inner loops once per policy and
// choose at run time (HasPopcntInstruction()), so the default x86-64 build, which has no POPCNT, still uses the
// instruction where the CPU has it. Both count the same bits: the distances are identical.
struct SwarPopCount {
  static CFORB_ALWAYS_INLINE int Count(uint64_t x) { return PopCount64(x); }
};

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__)) && !defined(__POPCNT__)
// The instruction written as inline assembly, which the assembler takes whatever the target flags: a
// target("popcnt") function could only be inlined into callers with the same target, and GCC compiles every
// template in the distance chain on its own first. Run only when HasPopcntInstruction().
struct HardwarePopCount {
  static CFORB_ALWAYS_INLINE int Count(uint64_t x) {
    uint64_t bits;
    __asm__("popcntq %1, %0" : "=r"(bits) : "rm"(x) : "cc");
    return static_cast<int>(bits);
  }
};
inline bool HasPopcntInstruction() {
  static const bool has = __builtin_cpu_supports("popcnt");
  return has;
}
#else
// Either the target has POPCNT, so PopCount64 already is the instruction, or it is not x86-64.
using HardwarePopCount = SwarPopCount;
inline bool HasPopcntInstruction() { return false; }
#endif

template <typename Pop>
CFORB_ALWAYS_INLINE int HammingDistanceWith(const uint8_t* a, const uint8_t* b, int bytes) {
  int d = 0;
  int i = 0;
  for (; i + 8 <= bytes; i += 8) {
    uint64_t x, y;
    std::memcpy(&x, a + i, 8);
    std::memcpy(&y, b + i, 8);
    d += Pop::Count(x ^ y);
  }
  for (; i < bytes; ++i) d += Pop::Count(static_cast<uint64_t>(a[i] ^ b[i]));
  return d;
}

inline int HammingDistance(const uint8_t* a, const uint8_t* b, int bytes) {
  return HammingDistanceWith<SwarPopCount>(a, b, bytes);
}

constexpr int kNoMatch = std::numeric_limits<int>::max();

// FREAK cascade (Alahi et al. 2012, section 4.3): the first 16 bytes hold the coarse, peripheral tests; only
// when they differ by at most `coarse_threshold` bits is the remainder compared. Returns kNoMatch otherwise.
template <typename Pop>
CFORB_ALWAYS_INLINE int CascadeHammingDistanceWith(const uint8_t* a, const uint8_t* b, int bytes,
                                                   int coarse_threshold) {
  constexpr int kCoarseBytes = 16;
  if (bytes <= kCoarseBytes) return HammingDistanceWith<Pop>(a, b, bytes);
  const int coarse = HammingDistanceWith<Pop>(a, b, kCoarseBytes);
  if (coarse > coarse_threshold) return kNoMatch;
  return coarse + HammingDistanceWith<Pop>(a + kCoarseBytes, b + kCoarseBytes, bytes - kCoarseBytes);
}

// The cascade's distance when it is at most `bound`, kNoMatch otherwise (also when the coarse test rejects): the
// sum is checked after every 16 bytes, so a pair is abandoned as soon as it cannot be within the bound. The
// matchers pass the largest distance that could still change their decision; a pair beyond it costs the coarse
// bytes only. coarse_threshold < 0 disables the cascade.
template <typename Pop>
CFORB_ALWAYS_INLINE int BoundedHammingDistanceWith(const uint8_t* a, const uint8_t* b, int bytes, int coarse_threshold,
                                                   int bound) {
  constexpr int kChunkBytes = 16;
  if (bytes % kChunkBytes != 0) {
    const int d = coarse_threshold >= 0 ? CascadeHammingDistanceWith<Pop>(a, b, bytes, coarse_threshold)
                                        : HammingDistanceWith<Pop>(a, b, bytes);
    return d <= bound ? d : kNoMatch;
  }
  int d = HammingDistanceWith<Pop>(a, b, kChunkBytes);
  if (d > bound || (coarse_threshold >= 0 && bytes > kChunkBytes && d > coarse_threshold)) return kNoMatch;
  for (int i = kChunkBytes; i < bytes; i += kChunkBytes) {
    d += HammingDistanceWith<Pop>(a + i, b + i, kChunkBytes);
    if (d > bound) return kNoMatch;
  }
  return d;
}

inline int CascadeHammingDistance(const uint8_t* a, const uint8_t* b, int bytes, int coarse_threshold) {
  return CascadeHammingDistanceWith<SwarPopCount>(a, b, bytes, coarse_threshold);
}

}  // namespace cforb
