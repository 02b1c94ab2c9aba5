#include "cforb/synth/texture.h"

#include <unistd.h>

#include <algorithm>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <mutex>
#include <random>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <tuple>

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
  if (level0.rows != level0.cols || !IsPowerOfTwo(level0.cols) || level0.cols > (1 << 14)) {
    throw std::invalid_argument("MipTexture: level 0 must be square with a power-of-two side of at most 2^14");
  }
  levels_.push_back(level0.clone());
  // 2x2 box averages keep the texture exactly tileable at every level (the side stays a power of two).
  while (levels_.back().cols > 4) {
    cv::Mat1f next;
    cv::resize(levels_.back(), next, cv::Size(levels_.back().cols / 2, levels_.back().rows / 2), 0, 0,
               cv::INTER_AREA);
    levels_.push_back(next);
  }
  num_levels_ = static_cast<int>(levels_.size());
  max_lod_ = static_cast<float>(levels_.size() - 1);
}

namespace {

// The stacked shapes: the costly part, and 8-bit, so it is what the disk cache stores (with `rng`'s state
// after it, from which the grain continues).
cv::Mat1b DrawDeadLeaves(const DeadLeavesParams& params, std::mt19937_64* rng_out) {
  std::mt19937_64& rng = *rng_out;
  const int size = 1 << params.size_log2;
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
  return canvas;
}

MipTexture AddGrain(const cv::Mat1b& canvas, const DeadLeavesParams& params, std::mt19937_64* rng) {
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  const int size = canvas.cols;
  cv::Mat1f level0;
  canvas.convertTo(level0, CV_32F, 1.0 / 255.0);
  if (params.grain > 0.0) {
    for (int y = 0; y < size; ++y) {
      float* row = level0[y];
      for (int x = 0; x < size; ++x) row[x] += static_cast<float>(params.grain * (2.0 * uniform(*rng) - 1.0));
    }
  }
  return MipTexture(level0);
}

void CheckParams(const DeadLeavesParams& params) {
  if (params.size_log2 < 3 || params.size_log2 > 12) throw std::invalid_argument("DeadLeavesParams: size_log2");
}

// The disk cache (docs/synthetic.md): one file per (parameters, seed) holding a magic line, the exact key, the
// generator state after the shapes, and the shapes' raw 8-bit texels (a PNG is 3x smaller, but decoding it cost
// as many instructions as the grain).
// A file that does not parse or whose key differs is ignored and rewritten.
constexpr char kCacheMagic[] = "cforb-dead-leaves-v2";

std::string CacheKey(const DeadLeavesParams& p, uint64_t seed) {
  char key[320];
  std::snprintf(key, sizeof(key),
                "size_log2=%d min_radius=%.17g max_radius=%.17g coverage=%.17g rect_fraction=%.17g "
                "aspect_max=%.17g seed=%" PRIu64,
                p.size_log2, p.min_radius, p.max_radius, p.coverage, p.rect_fraction, p.aspect_max, seed);
  return key;
}

std::filesystem::path CachePath(const std::string& dir, const std::string& key) {
  uint64_t hash = 14695981039346656037ULL;  // FNV-1a: a stable name (std::hash may differ between builds)
  for (const char c : key) hash = (hash ^ static_cast<unsigned char>(c)) * 1099511628211ULL;
  char name[48];
  std::snprintf(name, sizeof(name), "dead_leaves_%016" PRIx64 ".bin", hash);
  return std::filesystem::path(dir) / name;
}

bool NextLine(const std::string& data, size_t* pos, std::string* line) {
  const size_t end = data.find('\n', *pos);
  if (end == std::string::npos) return false;
  *line = data.substr(*pos, end - *pos);
  *pos = end + 1;
  return true;
}

bool LoadCanvas(const std::filesystem::path& path, const std::string& key, int size, cv::Mat1b* canvas,
                std::mt19937_64* rng) {
  std::error_code ec;
  const uintmax_t bytes = std::filesystem::file_size(path, ec);
  if (ec || bytes > (uintmax_t{1} << 26)) return false;
  std::ifstream in(path, std::ios::binary);
  std::string data(static_cast<size_t>(bytes), '\0');
  if (!in.read(data.data(), static_cast<std::streamsize>(data.size()))) return false;
  size_t pos = 0;
  std::string magic, file_key, state;
  if (!NextLine(data, &pos, &magic) || magic != kCacheMagic) return false;
  if (!NextLine(data, &pos, &file_key) || file_key != key) return false;
  if (!NextLine(data, &pos, &state)) return false;
  std::istringstream state_in(state);
  state_in >> *rng;
  if (state_in.fail()) return false;
  if (data.size() - pos != static_cast<size_t>(size) * size) return false;
  canvas->create(size, size);
  std::memcpy(canvas->data, data.data() + pos, data.size() - pos);
  return true;
}

// Best effort: a cache that cannot be written only costs time. Written under a unique temporary name and
// renamed, so a process racing on the same texture reads either nothing or a complete file.
void StoreCanvas(const std::filesystem::path& path, const std::string& key, const cv::Mat1b& canvas,
                 const std::mt19937_64& rng) {
  std::error_code ec;
  std::filesystem::create_directories(path.parent_path(), ec);
  std::ostringstream header;
  header << kCacheMagic << '\n' << key << '\n' << rng << '\n';
  const std::string unique = std::to_string(::getpid()) + "_" +
                             std::to_string(std::hash<std::thread::id>()(std::this_thread::get_id()));
  const std::filesystem::path tmp = path.string() + ".tmp" + unique;
  {
    std::ofstream out(tmp, std::ios::binary);
    const std::string head = header.str();
    out.write(head.data(), static_cast<std::streamsize>(head.size()));
    out.write(reinterpret_cast<const char*>(canvas.data), static_cast<std::streamsize>(canvas.total()));
    out.close();
    if (!out) {
      std::filesystem::remove(tmp, ec);
      return;
    }
  }
  std::filesystem::rename(tmp, path, ec);
  if (ec) std::filesystem::remove(tmp, ec);
}

}  // namespace

MipTexture DiskCachedDeadLeavesTexture(const DeadLeavesParams& params, uint64_t seed, const std::string& dir) {
  CheckParams(params);
  const std::string key = CacheKey(params, seed);
  const std::filesystem::path path = CachePath(dir, key);
  cv::Mat1b canvas;
  std::mt19937_64 rng;
  if (!LoadCanvas(path, key, 1 << params.size_log2, &canvas, &rng)) {
    rng.seed(seed);
    canvas = DrawDeadLeaves(params, &rng);
    StoreCanvas(path, key, canvas, rng);
  }
  return AddGrain(canvas, params, &rng);
}

MipTexture MakeDeadLeavesTexture(const DeadLeavesParams& params, uint64_t seed) {
  CheckParams(params);
  std::mt19937_64 rng(seed);
  const cv::Mat1b canvas = DrawDeadLeaves(params, &rng);
  return AddGrain(canvas, params, &rng);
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
  const char* dir = std::getenv("CFORB_TEXTURE_CACHE_DIR");
  auto texture = std::make_shared<const MipTexture>(dir != nullptr && *dir != '\0'
                                                         ? DiskCachedDeadLeavesTexture(p, seed, dir)
                                                         : MakeDeadLeavesTexture(p, seed));
  std::lock_guard<std::mutex> lock(mutex);
  return cache.emplace(key, texture).first->second;
}

}  // namespace cforb::synth
