// cforb_synth: renders a synthetic stereo sequence with exact ground truth into the KITTI or Tsukuba layout.
//
//   cforb_synth --preset=street --frames=1100 --seed=1 --out=/tmp/synth --sequence=00
//   cforb_synth --preset=indoor --layout=tsukuba --illumination=daylight --out=/tmp/tsukuba
//   cforb_synth --black_frames=50:52 --textureless_frames=100:105 --exposure_jump_frame=150 ...  (hard images)
#include <cstdio>
#include <exception>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include <gflags/gflags.h>

#include "cforb/io/error.h"
#include "cforb/synth/euroc_layout.h"
#include "cforb/synth/synthetic_world.h"
#include "tools/tool_main.h"

DEFINE_string(preset, "street", "street (KITTI 00 intrinsics, 1241x376) or indoor (Tsukuba-like, 640x480)");
DEFINE_int32(frames, 200, "number of stereo frames (10 Hz)");
DEFINE_uint32(seed, 1, "world, trajectory and noise seed");
DEFINE_double(noise, 1.0, "Gaussian image noise sigma, grey levels");
DEFINE_double(exposure_change, 0.0, "max relative gain drift over the sequence, in [0, 0.9]");
DEFINE_double(right_cu_offset, 0.0,
              "render the right image with its principal point this many px right of the written calibration "
              "(a KITTI-like disparity offset, docs/bias.md)");
DEFINE_int32(frame_step, 1, "frame i shows the 10 Hz motion sample i * frame_step (very fast motion)");
DEFINE_string(out, "", "output root folder (created)");
DEFINE_string(layout, "kitti",
              "kitti: ROOT/sequences/NN + ROOT/poses/NN.txt; tsukuba: ROOT/illumination/...; euroc: ROOT/mav0/... "
              "unrectified (distorted, slightly rotated cameras, docs/datasets.md); euroc_rectified: the same layout "
              "with the rendered rectified images");
DEFINE_string(sequence, "00", "KITTI sequence name");
DEFINE_string(illumination, "daylight", "Tsukuba illumination folder name");
DEFINE_string(black_frames, "", "frame ranges rendered black, BEGIN:END[,BEGIN:END...] (END exclusive)");
DEFINE_string(saturated_frames, "", "frame ranges rendered white (255)");
DEFINE_string(textureless_frames, "", "frame ranges rendered flat grey (plus noise)");
DEFINE_string(heavy_noise_frames, "", "one frame range with --heavy_noise_sigma instead of --noise");
DEFINE_double(heavy_noise_sigma, 30.0, "noise sigma inside --heavy_noise_frames");
DEFINE_int32(exposure_jump_frame, -1, "from this frame on, multiply the gain by --exposure_jump_gain (-1: never)");
DEFINE_double(exposure_jump_gain, 1.0, "gain factor of the exposure jump");

namespace {

std::vector<cforb::FrameRange> ParseRanges(const std::string& flag, const std::string& text) {
  std::vector<cforb::FrameRange> ranges;
  std::stringstream list(text);
  std::string item;
  while (std::getline(list, item, ',')) {
    cforb::FrameRange range;
    char colon = 0, extra = 0;
    if (std::sscanf(item.c_str(), "%d %c %d %c", &range.begin, &colon, &range.end, &extra) != 3 || colon != ':') {
      throw std::invalid_argument("--" + flag + ": expected BEGIN:END, got '" + item + "'");
    }
    ranges.push_back(range);
  }
  return ranges;
}

cforb::SynthOptions OptionsFromFlags() {
  cforb::SynthOptions options;
  options.preset = cforb::ParseSynthPreset(FLAGS_preset);
  options.frames = FLAGS_frames;
  options.seed = FLAGS_seed;
  options.noise_sigma = FLAGS_noise;
  options.right_cu_offset_px = FLAGS_right_cu_offset;
  options.exposure_change = FLAGS_exposure_change;
  options.frame_step = FLAGS_frame_step;
  options.black_frames = ParseRanges("black_frames", FLAGS_black_frames);
  options.saturated_frames = ParseRanges("saturated_frames", FLAGS_saturated_frames);
  options.textureless_frames = ParseRanges("textureless_frames", FLAGS_textureless_frames);
  const auto heavy = ParseRanges("heavy_noise_frames", FLAGS_heavy_noise_frames);
  if (heavy.size() > 1) throw std::invalid_argument("--heavy_noise_frames: one range only");
  if (!heavy.empty()) options.heavy_noise_frames = heavy[0];
  options.heavy_noise_sigma = FLAGS_heavy_noise_sigma;
  options.exposure_jump_frame = FLAGS_exposure_jump_frame;
  options.exposure_jump_gain = FLAGS_exposure_jump_gain;
  options.Check();
  return options;
}

int Run() {
  if (FLAGS_out.empty()) throw std::invalid_argument("--out is required");
  if (FLAGS_layout != "kitti" && FLAGS_layout != "tsukuba" && FLAGS_layout != "euroc" &&
      FLAGS_layout != "euroc_rectified") {
    throw std::invalid_argument("--layout must be kitti, tsukuba, euroc or euroc_rectified, got '" + FLAGS_layout +
                                "'");
  }
  const cforb::SynthOptions options = OptionsFromFlags();
  // Fail on an unwritable output before spending seconds on building the world.
  std::error_code ec;
  std::filesystem::create_directories(FLAGS_out, ec);
  if (ec || !std::filesystem::is_directory(FLAGS_out)) {
    cforb::ThrowInputError(FLAGS_out, 0, "cannot create output folder" + (ec ? ": " + ec.message() : ""));
  }
  const cforb::SyntheticWorld world(options);
  if (FLAGS_layout == "kitti") {
    cforb::WriteKittiLayout(world, FLAGS_out, FLAGS_sequence);
  } else if (FLAGS_layout == "tsukuba") {
    cforb::WriteTsukubaLayout(world, FLAGS_out, FLAGS_illumination);
  } else {
    cforb::EurocLayoutOptions euroc;
    euroc.unrectified = FLAGS_layout == "euroc";
    cforb::WriteEurocLayout(world, FLAGS_out, euroc);
  }
  std::printf("wrote %d %s frames (%s layout) to %s\n", world.NumFrames(), FLAGS_preset.c_str(),
              FLAGS_layout.c_str(), FLAGS_out.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return cforb::tools::ToolMain(argc, argv,
                                "cforb_synth --out=ROOT [--preset=street|indoor] [--layout=kitti|tsukuba] ...",
                                {{"World and motion", {"preset", "frames", "seed", "frame_step"}},
                                 {"Output", {"out", "layout", "sequence", "illumination"}},
                                 {"Images", {"noise", "exposure_change", "right_cu_offset"}},
                                 {"Hard images",
                                  {"black_frames", "saturated_frames", "textureless_frames", "heavy_noise_frames",
                                   "heavy_noise_sigma", "exposure_jump_frame", "exposure_jump_gain"}}},
                                [] { return Run(); });
}
