#include "cforb/synth/synthetic_world.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numeric>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>

#include "cforb/io/error.h"
#include "cforb/io/kitti_calib.h"
#include "cforb/io/tsukuba.h"
#include "cforb/synth/builder.h"
#include "cforb/synth/output_files.h"
#include "cforb/synth/scene.h"

namespace cforb {
namespace {

using synth_internal::MakeDir;
using synth_internal::WritePng;

constexpr double kPi = 3.14159265358979323846;
constexpr double kFrameDt = 0.1;  // 10 Hz, as KITTI

StereoCalibration PresetCalibration(SynthPreset preset) {
  StereoCalibration calib;
  if (preset == SynthPreset::kStreet) {
    // KITTI odometry sequence 00, P0/P1 of its calib.txt.
    calib.rig.f = 718.856;
    calib.rig.cu = 607.1928;
    calib.rig.cv = 185.2157;
    calib.rig.baseline = 0.537;
    calib.width = 1241;
    calib.height = 376;
  } else {
    calib.rig = TsukubaRig();  // the same numbers the Tsukuba reader reports
    calib.width = kTsukubaWidth;
    calib.height = kTsukubaHeight;
  }
  return calib;
}

void CheckRanges(const std::vector<FrameRange>& ranges, const char* name) {
  for (const FrameRange& r : ranges) {
    if (r.begin < 0 || r.end < r.begin) {
      throw std::invalid_argument(std::string("SynthOptions: ") + name + " needs 0 <= begin <= end, got [" +
                                  std::to_string(r.begin) + ", " + std::to_string(r.end) + ")");
    }
  }
}

bool InAny(const std::vector<FrameRange>& ranges, int frame) {
  return std::any_of(ranges.begin(), ranges.end(), [frame](const FrameRange& r) { return r.Contains(frame); });
}

// SplitMix64 finaliser: independent noise streams per (seed, frame, camera), so any frame renders the same
// whatever was rendered before it.
uint64_t MixSeed(uint64_t a, uint64_t b) {
  uint64_t z = a * 0x9E3779B97F4A7C15ULL + b + 0x632BE59BD9B4E019ULL;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}


}  // namespace

SynthPreset ParseSynthPreset(const std::string& name) {
  if (name == "street") return SynthPreset::kStreet;
  if (name == "indoor") return SynthPreset::kIndoor;
  throw std::invalid_argument("unknown synthetic preset '" + name + "' (expected street or indoor)");
}

std::string SynthPresetName(SynthPreset preset) { return preset == SynthPreset::kStreet ? "street" : "indoor"; }

void SynthOptions::Check() const {
  auto fail = [](const std::string& what) { throw std::invalid_argument("SynthOptions: " + what); };
  if (preset != SynthPreset::kStreet && preset != SynthPreset::kIndoor) fail("unknown preset");
  if (frames < 1 || frames > 100000) fail("frames must be in [1, 100000], got " + std::to_string(frames));
  if (frame_step < 1 || frame_step > 100) fail("frame_step must be in [1, 100], got " + std::to_string(frame_step));
  if (!std::isfinite(noise_sigma) || noise_sigma < 0.0 || noise_sigma > 100.0) {
    fail("noise_sigma must be in [0, 100] grey levels");
  }
  if (!std::isfinite(right_cu_offset_px) || std::abs(right_cu_offset_px) > 5.0) {
    fail("right_cu_offset_px must be in [-5, 5] px");
  }
  if (!std::isfinite(exposure_change) || exposure_change < 0.0 || exposure_change > 0.9) {
    fail("exposure_change must be in [0, 0.9] (relative gain drift)");
  }
  CheckRanges(black_frames, "black_frames");
  CheckRanges(saturated_frames, "saturated_frames");
  CheckRanges(textureless_frames, "textureless_frames");
  CheckRanges({heavy_noise_frames}, "heavy_noise_frames");
  if (!std::isfinite(heavy_noise_sigma) || heavy_noise_sigma < 0.0 || heavy_noise_sigma > 200.0) {
    fail("heavy_noise_sigma must be in [0, 200] grey levels");
  }
  if (exposure_jump_frame < -1) fail("exposure_jump_frame must be -1 (none) or a frame index");
  if (!std::isfinite(exposure_jump_gain) || exposure_jump_gain <= 0.0 || exposure_jump_gain > 20.0) {
    fail("exposure_jump_gain must be in (0, 20]");
  }
  for (const SynthMarker& m : markers) {
    if (!m.center_in_world.allFinite() || !m.normal_in_world.allFinite() || m.normal_in_world.norm() < 1e-9 ||
        !(m.radius > 0.0) || !std::isfinite(m.intensity)) {
      fail("a marker needs a finite centre, a non-zero normal, radius > 0 and a finite intensity");
    }
  }
}

struct SyntheticWorld::Impl {
  SynthOptions options;
  StereoCalibration calibration;
  Trajectory ground_truth;
  synth::Scene scene;
  std::vector<int> by_key;          // primitive indices sorted by key (street culling)
  std::vector<double> sorted_keys;  // their keys
  std::vector<int> always;          // markers: candidates in every frame
  std::vector<double> frame_keys;
  double keys_behind = 0.0, keys_ahead = 0.0;
  double exposure_phase[2] = {0.0, 0.0};

  std::vector<int> Candidates(int frame) const {
    std::vector<int> out;
    if (frame_keys.empty()) {
      out.resize(scene.primitives.size());
      std::iota(out.begin(), out.end(), 0);
      return out;
    }
    const auto lo = std::lower_bound(sorted_keys.begin(), sorted_keys.end(), frame_keys[frame] - keys_behind);
    const auto hi = std::upper_bound(sorted_keys.begin(), sorted_keys.end(), frame_keys[frame] + keys_ahead);
    out.assign(by_key.begin() + (lo - sorted_keys.begin()), by_key.begin() + (hi - sorted_keys.begin()));
    out.insert(out.end(), always.begin(), always.end());
    return out;
  }

  synth::PinholeView View(int frame, bool right) const {
    synth::PinholeView view;
    view.world_from_cam = ground_truth[frame];
    if (right) view.world_from_cam = view.world_from_cam * Eigen::Translation3d(calibration.rig.baseline, 0.0, 0.0);
    view.f = calibration.rig.f;
    view.cu = calibration.rig.cu + (right ? options.right_cu_offset_px : 0.0);
    view.cv = calibration.rig.cv;
    view.width = calibration.width;
    view.height = calibration.height;
    return view;
  }

  // Smooth drift in [1 - c, 1 + c] (two sinusoids of 15.7 s and 4.1 s), times the exposure step.
  double Gain(int frame) const {
    const double drift = 0.6 * std::sin(2.0 * kPi * frame / 157.0 + exposure_phase[0]) +
                         0.4 * std::sin(2.0 * kPi * frame / 41.0 + exposure_phase[1]);
    double gain = 1.0 + options.exposure_change * drift;
    if (options.exposure_jump_frame >= 0 && frame >= options.exposure_jump_frame) gain *= options.exposure_jump_gain;
    return gain;
  }

  void Finish(const cv::Mat1f& radiance, int frame, int camera, cv::Mat* out) const {
    const double sigma =
        options.heavy_noise_frames.Contains(frame) ? options.heavy_noise_sigma : options.noise_sigma;
    cv::Mat1f image = radiance * Gain(frame);
    if (sigma > 0.0) {
      cv::Mat1f noise(image.size());
      cv::RNG rng(MixSeed(MixSeed(options.seed, static_cast<uint64_t>(frame)), static_cast<uint64_t>(camera)));
      rng.fill(noise, cv::RNG::NORMAL, 0.0, sigma);
      image += noise;
    }
    image.convertTo(*out, CV_8U);  // rounds and saturates to [0, 255]
  }
};

SyntheticWorld::SyntheticWorld(const SynthOptions& options) : impl_(std::make_unique<Impl>()) {
  options.Check();
  Impl& w = *impl_;
  w.options = options;
  w.calibration = PresetCalibration(options.preset);
  synth::BuiltWorld built = options.preset == SynthPreset::kStreet
                                ? synth::BuildStreet(options.frames, options.frame_step, options.seed)
                                : synth::BuildIndoor(options.frames, options.frame_step, options.seed);
  // Re-anchor everything at the first left camera (KITTI: the first pose is the identity).
  const Eigen::Isometry3d world_from_map = built.map_from_cam.front().inverse();
  for (const Eigen::Isometry3d& map_from_cam : built.map_from_cam) {
    Eigen::Isometry3d pose = world_from_map * map_from_cam;
    // Re-orthonormalise: the product of many doubles must stay an exact rotation for the IO writers' checks.
    pose.linear() = Eigen::Quaterniond(pose.linear()).normalized().toRotationMatrix();
    w.ground_truth.push_back(pose);
  }
  w.scene = std::move(built.scene);
  for (synth::Primitive& prim : w.scene.primitives) synth::TransformPrimitive(world_from_map, &prim);
  w.scene.up_in_world = world_from_map.linear() * w.scene.up_in_world;
  w.frame_keys = std::move(built.frame_keys);
  w.keys_behind = built.keys_behind;
  w.keys_ahead = built.keys_ahead;
  w.by_key.resize(w.scene.primitives.size());
  std::iota(w.by_key.begin(), w.by_key.end(), 0);
  std::stable_sort(w.by_key.begin(), w.by_key.end(),
                   [&](int a, int b) { return w.scene.primitives[a].key < w.scene.primitives[b].key; });
  for (int index : w.by_key) w.sorted_keys.push_back(w.scene.primitives[index].key);
  for (const SynthMarker& marker : options.markers) {
    synth::Primitive disc = synth::MakeDisc(marker.center_in_world, marker.normal_in_world, marker.radius);
    disc.offset = static_cast<float>(marker.intensity);
    disc.surface = (1 << 30) + static_cast<int>(w.always.size());  // never shared with the world's surfaces
    w.always.push_back(static_cast<int>(w.scene.primitives.size()));
    w.scene.primitives.push_back(disc);
  }
  const uint64_t phase_bits = MixSeed(options.seed, 0xE6905ULL);
  w.exposure_phase[0] = 2.0 * kPi * static_cast<double>(phase_bits & 0xffff) / 65536.0;
  w.exposure_phase[1] = 2.0 * kPi * static_cast<double>((phase_bits >> 16) & 0xffff) / 65536.0;
}

SyntheticWorld::~SyntheticWorld() = default;
SyntheticWorld::SyntheticWorld(SyntheticWorld&&) noexcept = default;
SyntheticWorld& SyntheticWorld::operator=(SyntheticWorld&&) noexcept = default;

const SynthOptions& SyntheticWorld::Options() const { return impl_->options; }
int SyntheticWorld::NumFrames() const { return impl_->options.frames; }
const StereoCalibration& SyntheticWorld::Calibration() const { return impl_->calibration; }
const Trajectory& SyntheticWorld::GroundTruth() const { return impl_->ground_truth; }

std::vector<double> SyntheticWorld::Timestamps() const {
  std::vector<double> times(impl_->options.frames);
  for (int i = 0; i < impl_->options.frames; ++i) times[i] = i * kFrameDt;
  return times;
}

void SyntheticWorld::Render(int frame, cv::Mat* left, cv::Mat* right) const {
  const Impl& w = *impl_;
  if (frame < 0 || frame >= w.options.frames) {
    throw std::out_of_range("SyntheticWorld::Render: frame " + std::to_string(frame) + " outside [0, " +
                            std::to_string(w.options.frames) + ")");
  }
  const cv::Size size(w.calibration.width, w.calibration.height);
  if (InAny(w.options.black_frames, frame) || InAny(w.options.saturated_frames, frame)) {
    const double value = InAny(w.options.black_frames, frame) ? 0.0 : 255.0;
    *left = cv::Mat(size, CV_8UC1, cv::Scalar(value));
    *right = cv::Mat(size, CV_8UC1, cv::Scalar(value));
    return;
  }
  cv::Mat1f radiance_left, radiance_right;
  if (InAny(w.options.textureless_frames, frame)) {
    radiance_left = cv::Mat1f(size, 128.0f);
    radiance_right = cv::Mat1f(size, 128.0f);
  } else {
    const std::vector<int> candidates = w.Candidates(frame);
    synth::RenderRadiance(w.scene, candidates, w.View(frame, false), &radiance_left);
    synth::RenderRadiance(w.scene, candidates, w.View(frame, true), &radiance_right);
  }
  w.Finish(radiance_left, frame, 0, left);
  w.Finish(radiance_right, frame, 1, right);
}

void SyntheticWorld::RenderDepth(int frame, cv::Mat* depth_left) const {
  const Impl& w = *impl_;
  if (frame < 0 || frame >= w.options.frames) throw std::out_of_range("SyntheticWorld::RenderDepth: frame");
  cv::Mat1f depth;
  synth::RenderDepth(w.scene, w.Candidates(frame), w.View(frame, false), &depth);
  *depth_left = depth;
}

void WriteKittiLayout(const SyntheticWorld& world, const std::string& root, const std::string& sequence) {
  namespace fs = std::filesystem;
  if (sequence.empty() || sequence.find_first_of("/\\") != std::string::npos) {
    throw std::invalid_argument("WriteKittiLayout: bad sequence name '" + sequence + "'");
  }
  const fs::path seq_dir = fs::path(root) / "sequences" / sequence;
  MakeDir(seq_dir / "image_0");
  MakeDir(seq_dir / "image_1");
  MakeDir(fs::path(root) / "poses");
  WriteKittiCalib((seq_dir / "calib.txt").string(), world.Calibration().rig);
  WriteTimestamps((seq_dir / "times.txt").string(), world.Timestamps());
  WriteKittiTrajectory((fs::path(root) / "poses" / (sequence + ".txt")).string(), world.GroundTruth());
  char name[32];
  for (int i = 0; i < world.NumFrames(); ++i) {
    cv::Mat left, right;
    world.Render(i, &left, &right);
    std::snprintf(name, sizeof(name), "%06d.png", i);
    WritePng(seq_dir / "image_0" / name, left);
    WritePng(seq_dir / "image_1" / name, right);
  }
}

void WriteTsukubaLayout(const SyntheticWorld& world, const std::string& root, const std::string& illumination) {
  namespace fs = std::filesystem;
  if (illumination.empty() || illumination.find_first_of("/\\") != std::string::npos) {
    throw std::invalid_argument("WriteTsukubaLayout: bad illumination name '" + illumination + "'");
  }
  const fs::path dir = fs::path(root) / "illumination" / illumination;
  MakeDir(dir / "left");
  MakeDir(dir / "right");
  MakeDir(fs::path(root) / "groundtruth");
  WriteTsukubaCameraTrack((fs::path(root) / "groundtruth" / "camera_track.txt").string(), world.GroundTruth());
  // The world is sampled at 10 Hz, not the real dataset's 30 fps: the reader takes the rate from this file.
  WriteTsukubaFrameRate(root, 1.0 / kFrameDt);
  char name[96];
  for (int i = 0; i < world.NumFrames(); ++i) {
    cv::Mat left, right;
    world.Render(i, &left, &right);
    std::snprintf(name, sizeof(name), "tsukuba_%s_L_%05d.png", illumination.c_str(), i + 1);
    WritePng(dir / "left" / name, left);
    std::snprintf(name, sizeof(name), "tsukuba_%s_R_%05d.png", illumination.c_str(), i + 1);
    WritePng(dir / "right" / name, right);
  }
}

}  // namespace cforb

namespace cforb::synth_internal {

void MakeDir(const std::filesystem::path& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir)) {
    ThrowInputError(dir.string(), 0, "cannot create folder" + (ec ? ": " + ec.message() : std::string()));
  }
}

void WritePng(const std::filesystem::path& path, const cv::Mat& image) {
  bool ok = false;
  try {
    ok = cv::imwrite(path.string(), image, {cv::IMWRITE_PNG_COMPRESSION, 1});
  } catch (const cv::Exception&) {
    ok = false;
  }
  if (!ok) ThrowInputError(path.string(), 0, "cannot write image");
}

}  // namespace cforb::synth_internal
