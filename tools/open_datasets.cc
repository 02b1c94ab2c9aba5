#include "tools/open_datasets.h"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "cforb/io/error.h"
#include "cforb/io/raw_datasets.h"
#include "cforb/synth/synthetic_world.h"

namespace fs = std::filesystem;

namespace cforb::tools {

std::string EnsureSyntheticSequence(const SynthConfig& synth, const std::string& sequence) {
  std::ostringstream name;
  name << synth.preset << "_f" << synth.frames << "_s" << synth.seed << "_n" << synth.noise_sigma;
  if (synth.right_cu_offset_px != 0.0) name << "_o" << synth.right_cu_offset_px;
  const fs::path root = fs::path(synth.cache_dir) / name.str();
  const fs::path marker = root / ("complete_" + sequence);
  if (fs::exists(marker)) return root.string();
  // Render into a private folder and rename it into place, so a concurrent or interrupted run never sees half
  // a sequence.
  std::error_code error;
  fs::create_directories(synth.cache_dir, error);
  if (error) ThrowInputError(synth.cache_dir, 0, "cannot create the synthetic cache folder: " + error.message());
  const fs::path staging = fs::path(synth.cache_dir) / (name.str() + ".tmp" + std::to_string(::getpid()));
  fs::remove_all(staging, error);
  SynthOptions options;
  options.preset = ParseSynthPreset(synth.preset);
  options.frames = synth.frames;
  options.seed = static_cast<uint32_t>(synth.seed);
  options.noise_sigma = synth.noise_sigma;
  options.right_cu_offset_px = synth.right_cu_offset_px;
  const SyntheticWorld world(options);
  WriteKittiLayout(world, staging.string(), sequence);
  std::ofstream(staging / ("complete_" + sequence)) << "rendered by cforb_run\n";
  fs::rename(staging, root, error);
  if (error) {
    fs::remove_all(staging, error);  // another process won the race: its copy is identical (same seed)
    if (!fs::exists(marker)) ThrowInputError(root.string(), 0, "could not place the rendered synthetic sequence");
  }
  return root.string();
}

std::vector<std::unique_ptr<StereoSequence>> OpenSequences(const RunConfig& config) {
  std::vector<std::unique_ptr<StereoSequence>> sequences;
  for (const std::string& name : config.sequences) {
    if (config.dataset == "kitti") {
      sequences.push_back(OpenKittiSequence(config.root, name, config.camera));
    } else if (config.dataset == "euroc" || config.dataset == "folder") {
      const std::string folder = name == "." ? config.root : (fs::path(config.root) / name).string();
      RectificationOptions rectification;
      rectification.alpha = config.rectify_alpha;
      if (config.dataset == "euroc") {
        EurocOptions options;
        options.rectification = rectification;
        sequences.push_back(OpenEurocSequence(folder, options));
      } else {
        StereoFolderOptions options;
        options.calibration = config.calibration;
        options.fps = config.folder_fps;
        options.rectification = rectification;
        sequences.push_back(OpenStereoFolder(folder, options));
      }
    } else if (config.dataset == "tsukuba") {
      sequences.push_back(OpenTsukubaSequence(config.root, name, TsukubaOptions{config.tsukuba_fps}));
    } else {
      sequences.push_back(OpenKittiSequence(EnsureSyntheticSequence(config.synth, name), name, KittiCamera::kGray));
    }
  }
  return sequences;
}

}  // namespace cforb::tools
