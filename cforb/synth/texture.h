#pragma once
// Mip-mapped, tileable grey textures for the synthetic world, and the "dead leaves" generator that fills them.
//
// Dead leaves (Matheron; Lee, Mumford & Huang 2001, "Occlusion models for natural images") stacks opaque shapes
// whose sizes follow a power law: the result has the scale-invariant statistics of natural images, so corners
// and edges appear at every octave and no patch repeats, which is what FAST/ORB detection and binary
// descriptors need. A checkerboard or smooth noise would give either ambiguous or no corners.
#include <algorithm>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace cforb::synth {

struct DeadLeavesParams {
  int size_log2 = 10;          // texture is 2^size_log2 texels square (power of two: wrap by masking)
  double min_radius = 1.5;     // texels
  double max_radius = 120.0;   // texels
  double coverage = 3.0;       // sum of shape areas / texture area: > 1 so few background texels survive
  double rect_fraction = 0.6;  // axis-aligned rectangles (architectural corners); the rest are ellipses
  double aspect_max = 3.0;     // rectangles/ellipses have aspect in [1/aspect_max, aspect_max]
  double grain = 0.03;         // per-texel uniform grain amplitude (fraction of range), so no region is flat
};

// A square power-of-two texture with values in [0, 1] and a box-filtered mip pyramid; lookups wrap around.
class MipTexture {
 public:
  MipTexture() = default;
  explicit MipTexture(const cv::Mat1f& level0);  // level0 must be square with a power-of-two side

  int Size() const { return levels_.empty() ? 0 : levels_[0].cols; }
  int NumLevels() const { return num_levels_; }
  const cv::Mat1f& Level(int i) const { return levels_[i]; }

  // Trilinear lookup at level-0 texel coordinates (s, t) (texel centres at i + 0.5) and level of detail `lod`
  // (log2 of the pixel footprint in level-0 texels; clamped to the pyramid).
  float Sample(float s, float t, float lod) const;

 private:
  float Bilinear(int level, float s, float t) const;
  std::vector<cv::Mat1f> levels_;
  // levels_.size() and its float, kept because Sample() runs once or twice per rendered pixel.
  int num_levels_ = 0;
  float max_lod_ = 0.0f;
};

MipTexture MakeDeadLeavesTexture(const DeadLeavesParams& params, uint64_t seed);
// The same texture, with the drawn shapes (the costly part) kept in a file under `cache_dir` keyed by the
// parameters and seed: read when present and valid, otherwise drawn and written (to a temporary name, then
// renamed, so concurrent processes never read half a file). A cache that cannot be written only costs time.
MipTexture DiskCachedDeadLeavesTexture(const DeadLeavesParams& params, uint64_t seed, const std::string& cache_dir);
// The same texture, generated once per process and shared (textures dominate world construction time, and
// tests build several worlds with the same seed). Thread-safe. When the environment variable
// CFORB_TEXTURE_CACHE_DIR names a folder (the test suite sets it), the drawn shapes are also kept there across
// processes (DiskCachedDeadLeavesTexture); the texture is bit-identical either way.
std::shared_ptr<const MipTexture> CachedDeadLeavesTexture(const DeadLeavesParams& params, uint64_t seed);

// Inline: texture lookups are the renderer's innermost loop.

// floor() without SSE4.1 is a libm call. Exact for |x| < 2^31.
inline int FastFloor(float x) {
  const int i = static_cast<int>(x);
  return i - (x < static_cast<float>(i));
}

inline float MipTexture::Bilinear(int level, float s, float t) const {
  const cv::Mat1f& img = levels_[level];
  const int mask = img.cols - 1;
  const float x = s - 0.5f;
  const float y = t - 0.5f;
  const int xi = FastFloor(x);
  const int yi = FastFloor(y);
  const float ax = x - static_cast<float>(xi);
  const float ay = y - static_cast<float>(yi);
  const int x0 = xi & mask;
  const int y0 = yi & mask;
  const int x1 = (x0 + 1) & mask;
  const int y1 = (y0 + 1) & mask;
  const float* r0 = img[y0];
  const float* r1 = img[y1];
  const float top = r0[x0] + ax * (r0[x1] - r0[x0]);
  const float bottom = r1[x0] + ax * (r1[x1] - r1[x0]);
  return top + ay * (bottom - top);
}

// 1 / 2^level, exact: a table instead of a division per lookup.
constexpr float kInverseTexelScale[13] = {1.0f,          0.5f,           0.25f,          0.125f,      0.0625f,
                                          0.03125f,      0.015625f,      0.0078125f,     0.00390625f, 0.001953125f,
                                          0.0009765625f, 0.00048828125f, 0.000244140625f};

inline float MipTexture::Sample(float s, float t, float lod) const {
  lod = std::min(std::max(lod, 0.0f), max_lod_);
  const int level = std::min(static_cast<int>(lod), num_levels_ - 1);
  const float frac = lod - static_cast<float>(level);
  const float scale = kInverseTexelScale[level];
  const float v0 = Bilinear(level, s * scale, t * scale);
  if (frac <= 0.0f || level + 1 >= NumLevels()) return v0;
  const float v1 = Bilinear(level + 1, s * scale * 0.5f, t * scale * 0.5f);
  return v0 + frac * (v1 - v0);
}


}  // namespace cforb::synth
