#include "cforb/synth/texture.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <mutex>
#include <tuple>
#include <random>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

namespace cforb::synth {
namespace {

bool IsPowerOfTwo(int n) { return n > 0 && (n & (n - 1)) == 0; }

// Radius with density proportional to r^-3 on [rmin, rmax]: the scale-invariant size law of dead leaves
// (equal total area per octave). Inverse-CDF sampling.
double SampleRadius(double rmin, double rmax, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  const double a = 1.0 / (rmin * rmin);
  const double b = 1.0 / (rmax * rmax);
  return 1.0 / std::sqrt(a - uniform(rng) * (a - b));
}

}  // namespace

MipTexture::MipTexture(const cv::Mat1f& level0) {
  if (level0.rows != level0.cols || !IsPowerOfTwo(level0.cols)) {
    throw std::invalid_argument("MipTexture: level 0 must be square with a power-of-two side");
  }
  levels_.push_back(level0.clone());
  // 2x2 box averages keep the texture exactly tileable at every level (the side stays a power of two).
  while (levels_.back().cols > 4) {
    cv::Mat1f next;
    cv::resize(levels_.back(), next, cv::Size(levels_.back().cols / 2, levels_.back().rows / 2), 0, 0,
               cv::INTER_AREA);
    levels_.push_back(next);
  }
}

MipTexture MakeDeadLeavesTexture(const DeadLeavesParams& params, uint64_t seed) {
  if (params.size_log2 < 3 || params.size_log2 > 12) throw std::invalid_argument("DeadLeavesParams: size_log2");
  const int size = 1 << params.size_log2;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  cv::Mat1b canvas(size, size, static_cast<uint8_t>(128));

  // E[r^2] of the r^-3 law is 2 ln(rmax/rmin) / (rmin^-2 - rmax^-2); shapes have area ~ 3 r^2 on average.
  const double rmin = params.min_radius;
  const double rmax = params.max_radius;
  const double mean_r2 = 2.0 * std::log(rmax / rmin) / (1.0 / (rmin * rmin) - 1.0 / (rmax * rmax));
  const int count = static_cast<int>(params.coverage * size * size / (3.0 * mean_r2));

  for (int i = 0; i < count; ++i) {
    const double r = SampleRadius(rmin, rmax, rng);
    const double aspect = std::exp((2.0 * uniform(rng) - 1.0) * std::log(params.aspect_max));
    const double rx = r * std::sqrt(aspect);
    const double ry = r / std::sqrt(aspect);
    const double cx = uniform(rng) * size;
    const double cy = uniform(rng) * size;
    const cv::Scalar value(255.0 * uniform(rng));
    const bool rect = uniform(rng) < params.rect_fraction;
    const double angle = uniform(rng) * 180.0;
    // Draw each shape at every wrapped copy that touches the canvas, so the texture tiles seamlessly.
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        const double x = cx + dx * size;
        const double y = cy + dy * size;
        const double extent = std::max(rx, ry) + 1.0;
        if (x + extent < 0 || x - extent > size || y + extent < 0 || y - extent > size) continue;
        if (rect) {
          cv::rectangle(canvas, cv::Point(cvRound(x - rx), cvRound(y - ry)),
                        cv::Point(cvRound(x + rx), cvRound(y + ry)), value, cv::FILLED);
        } else {
          cv::ellipse(canvas, cv::Point(cvRound(x), cvRound(y)), cv::Size(cvRound(rx), cvRound(ry)), angle, 0, 360,
                      value, cv::FILLED);
        }
      }
    }
  }
  cv::Mat1f level0;
  canvas.convertTo(level0, CV_32F, 1.0 / 255.0);
  if (params.grain > 0.0) {
    for (int y = 0; y < size; ++y) {
      float* row = level0[y];
      for (int x = 0; x < size; ++x) row[x] += static_cast<float>(params.grain * (2.0 * uniform(rng) - 1.0));
    }
  }
  return MipTexture(level0);
}

std::shared_ptr<const MipTexture> CachedDeadLeavesTexture(const DeadLeavesParams& p, uint64_t seed) {
  using Key = std::tuple<int, double, double, double, double, double, double, uint64_t>;
  static std::mutex mutex;
  static std::map<Key, std::shared_ptr<const MipTexture>> cache;
  const Key key{p.size_log2, p.min_radius, p.max_radius, p.coverage, p.rect_fraction, p.aspect_max, p.grain, seed};
  {
    std::lock_guard<std::mutex> lock(mutex);
    const auto it = cache.find(key);
    if (it != cache.end()) return it->second;
  }
  auto texture = std::make_shared<const MipTexture>(MakeDeadLeavesTexture(p, seed));
  std::lock_guard<std::mutex> lock(mutex);
  return cache.emplace(key, texture).first->second;
}

}  // namespace cforb::synth
