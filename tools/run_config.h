#pragma once
// The cforb_run flags (tools/run_flags.h) turned into one checked RunConfig: what cforb_run, cforb_compare and
// cforb_bias run, and the only place that reads those flags.
#include <stdexcept>
#include <string>
#include <vector>

#include "cforb/io/stereo_sequence.h"
#include "cforb/odometry/stereo_odometry.h"

namespace cforb::tools {

// A bad flag value; the message names the flag ("--solver must be gn or ceres, got 'foo'").
class FlagError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct SynthConfig {
  std::string preset = "street";  // street | indoor
  int frames = 300;
  int seed = 1;
  double noise_sigma = 1.0;
  double right_cu_offset_px = 0.0;  // SynthOptions::right_cu_offset_px: a KITTI-like calibration error
  std::string cache_dir;  // where rendered sequences are kept between runs
};

struct RunConfig {
  std::string label;                 // cforb_compare: the config's name; cforb_run: the solver description
  std::string dataset = "synthetic";  // kitti | tsukuba | synthetic | euroc | folder
  std::string root;                  // dataset folder (kitti: holds sequences/ and poses/)
  std::vector<std::string> sequences;
  KittiCamera camera = KittiCamera::kGray;
  int max_frames = 0;  // 0: all frames
  double tsukuba_fps = 0.0;  // 0: the sequence's own (TsukubaOptions::fps)
  // Raw datasets (euroc, folder), rectified while loading (docs/datasets.md).
  std::string calibration;     // folder: the calibration file; empty: found in the sequence folder
  double folder_fps = 10.0;    // folder: timestamps i / fps without a times.txt
  double rectify_alpha = 0.0;  // cv::stereoRectify alpha: 0 valid pixels only, 1 every raw pixel
  SynthConfig synth;
  StereoOdometryOptions odometry;
  std::vector<double> eval_lengths;  // empty: the official 100..800 m
  int eval_step = 10;
  bool plots = true;
  std::string out;
  int jobs = 1;
};

// The current values of the cforb_run flags (defined in run_flags.cc), checked. Throws FlagError.
RunConfig ConfigFromFlags();
// Splits "a,b,c" (empty items dropped).
std::vector<std::string> SplitList(const std::string& text);

}  // namespace cforb::tools
