#include "tools/run_config.h"

#include <cmath>
#include <cstdlib>
#include <sstream>

#include "tools/run_flags.h"

namespace cforb::tools {
namespace {

double ParseDouble(const std::string& flag, const std::string& text) {
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !std::isfinite(value)) {
    throw FlagError("--" + flag + ": '" + text + "' is not a number");
  }
  return value;
}

std::string DefaultCacheDir() {
  if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg != nullptr && *xdg != '\0') {
    return std::string(xdg) + "/cforb/synthetic";
  }
  if (const char* home = std::getenv("HOME"); home != nullptr && *home != '\0') {
    return std::string(home) + "/.cache/cforb/synthetic";
  }
  return "cforb_data/synthetic";
}

void ApplyFrontendFlags(FrontendOptions* frontend) {
  if (FLAGS_detector == "orb") {
    frontend->extractor.detector = DetectorType::kOrb;
  } else if (FLAGS_detector == "brisk") {
    frontend->extractor.detector = DetectorType::kBrisk;
  } else {
    throw FlagError("--detector must be orb or brisk, got '" + FLAGS_detector + "'");
  }
  if (FLAGS_descriptor == "freak") {
    frontend->extractor.descriptor = DescriptorType::kFreak;
  } else if (FLAGS_descriptor == "orb") {
    frontend->extractor.descriptor = DescriptorType::kOrb;
  } else {
    throw FlagError("--descriptor must be freak or orb, got '" + FLAGS_descriptor + "'");
  }
  frontend->extractor.orb_features = FLAGS_orb_features;
  frontend->extractor.orb_levels = FLAGS_orb_levels;
  frontend->extractor.orb_fast_threshold = FLAGS_orb_fast_threshold;
  frontend->extractor.brisk_threshold = FLAGS_brisk_threshold;
  frontend->extractor.bucketing.cell_size = FLAGS_bucket_size;
  frontend->extractor.bucketing.max_per_cell = FLAGS_bucket_max;
  frontend->stereo.max_vertical_px = FLAGS_max_vertical_px;
  frontend->stereo.max_disparity = FLAGS_max_disparity;
  frontend->stereo.max_distance_fraction = FLAGS_stereo_max_distance;
  frontend->stereo.ratio = FLAGS_stereo_ratio;
  frontend->stereo.mutual = FLAGS_stereo_mutual;
  frontend->stereo.subpixel_half_window = FLAGS_subpixel_half_window;
  frontend->circular.subpixel_half_window = FLAGS_temporal_subpixel_half_window;
  frontend->circular.prev_left_window_half = FLAGS_circular_window;
  frontend->circular.cur_right_window_half = FLAGS_circular_window;
  frontend->circular.predicted_window_half = FLAGS_circular_predicted_window;
  frontend->circular.max_distance_fraction = FLAGS_circular_max_distance;
  frontend->parallel_left_right = FLAGS_parallel_left_right;
}

void ApplySolverFlags(StereoOdometryOptions* options) {
  if (FLAGS_solver == "gn") {
    options->solver = SolverKind::kGaussNewton;
  } else if (FLAGS_solver == "ceres") {
    options->solver = SolverKind::kCeres;
  } else {
    throw FlagError("--solver must be gn or ceres, got '" + FLAGS_solver + "'");
  }
  if (FLAGS_window < 0 || FLAGS_window == 1) {
    throw FlagError("--window must be 0 (off) or >= 2, got " + std::to_string(FLAGS_window));
  }
  options->window_size = FLAGS_window;
  options->min_correspondences = FLAGS_min_correspondences;
  options->min_inliers = FLAGS_min_inliers;
  options->max_translation_m = FLAGS_max_translation_m;
  options->max_rotation_deg = FLAGS_max_rotation_deg;
  options->use_motion_prior = FLAGS_motion_prior;
  if (FLAGS_ransac_iterations != -1) {
    options->gauss_newton.ransac_iterations = FLAGS_ransac_iterations;
    options->ceres.ransac_iterations = FLAGS_ransac_iterations;
  }
  if (FLAGS_inlier_threshold_px2 != -1.0) {
    options->gauss_newton.inlier_threshold_px2 = FLAGS_inlier_threshold_px2;
    options->ceres.inlier_threshold_px2 = FLAGS_inlier_threshold_px2;
  }
  if (FLAGS_huber_px != -1.0) options->ceres.huber_delta_px = FLAGS_huber_px;
  options->ceres.refine_points = FLAGS_refine_points;
  options->ceres.use_ceres = FLAGS_refine_with_ceres;
  options->gauss_newton.seed = static_cast<uint64_t>(FLAGS_solver_seed);
  options->ceres.seed = static_cast<uint64_t>(FLAGS_solver_seed);
  if (FLAGS_disparity_offset == "auto") {
    options->disparity_offset.estimate = true;
  } else {
    char* end = nullptr;
    const double value = std::strtod(FLAGS_disparity_offset.c_str(), &end);
    if (FLAGS_disparity_offset.empty() || *end != '\0' || !std::isfinite(value)) {
      throw FlagError("--disparity_offset must be auto or a number of pixels, got '" + FLAGS_disparity_offset + "'");
    }
    options->disparity_offset.estimate = false;
    options->disparity_offset.initial_px = value;
  }
}

}  // namespace

std::vector<std::string> SplitList(const std::string& text) {
  std::vector<std::string> items;
  std::stringstream stream(text);
  std::string item;
  while (std::getline(stream, item, ',')) {
    if (!item.empty()) items.push_back(item);
  }
  return items;
}

RunConfig ConfigFromFlags() {
  RunConfig config;
  config.dataset = FLAGS_dataset;
  if (config.dataset != "kitti" && config.dataset != "tsukuba" && config.dataset != "synthetic" &&
      config.dataset != "euroc" && config.dataset != "folder") {
    throw FlagError("--dataset must be kitti, tsukuba, synthetic, euroc or folder, got '" + FLAGS_dataset + "'");
  }
  const bool raw_dataset = config.dataset == "euroc" || config.dataset == "folder";
  config.root = FLAGS_root;
  config.sequences = SplitList(FLAGS_sequences);
  if (config.sequences.empty()) {
    if (config.dataset == "kitti") throw FlagError("--sequences is required for --dataset=kitti (e.g. 06,01)");
    // euroc / folder without --sequences: --root is the sequence folder itself.
    config.sequences = {raw_dataset ? "." : config.dataset == "tsukuba" ? "daylight" : "00"};
  }
  if (config.dataset == "kitti" && config.root.empty()) {
    throw FlagError("--root is required for --dataset=kitti (the folder holding sequences/ and poses/)");
  }
  if (config.dataset == "tsukuba" && config.root.empty()) throw FlagError("--root is required for --dataset=tsukuba");
  if (raw_dataset && config.root.empty()) {
    throw FlagError("--root is required for --dataset=" + config.dataset + " (the sequence folder, or the folder "
                    "holding the --sequences folders)");
  }
  config.calibration = FLAGS_calibration;
  if (!(FLAGS_folder_fps > 0.0) || !std::isfinite(FLAGS_folder_fps)) {
    throw FlagError("--folder_fps must be > 0, got " + std::to_string(FLAGS_folder_fps));
  }
  config.folder_fps = FLAGS_folder_fps;
  if (!(FLAGS_rectify_alpha >= 0.0 && FLAGS_rectify_alpha <= 1.0)) {
    throw FlagError("--rectify_alpha must be in [0, 1], got " + std::to_string(FLAGS_rectify_alpha));
  }
  config.rectify_alpha = FLAGS_rectify_alpha;
  if (FLAGS_camera == "gray") {
    config.camera = KittiCamera::kGray;
  } else if (FLAGS_camera == "color") {
    config.camera = KittiCamera::kColor;
  } else {
    throw FlagError("--camera must be gray or color, got '" + FLAGS_camera + "'");
  }
  if (FLAGS_max_frames < 0) throw FlagError("--max_frames must be >= 0, got " + std::to_string(FLAGS_max_frames));
  config.max_frames = FLAGS_max_frames;
  if (!(FLAGS_tsukuba_fps >= 0.0) || !std::isfinite(FLAGS_tsukuba_fps)) {
    throw FlagError("--tsukuba_fps must be > 0 (or 0: from the sequence), got " + std::to_string(FLAGS_tsukuba_fps));
  }
  config.tsukuba_fps = FLAGS_tsukuba_fps;

  config.synth.preset = FLAGS_synth_preset;
  if (config.synth.preset != "street" && config.synth.preset != "indoor") {
    throw FlagError("--synth_preset must be street or indoor, got '" + FLAGS_synth_preset + "'");
  }
  if (FLAGS_synth_frames < 2) throw FlagError("--synth_frames must be >= 2, got " + std::to_string(FLAGS_synth_frames));
  config.synth.frames = FLAGS_synth_frames;
  config.synth.seed = FLAGS_synth_seed;
  if (FLAGS_synth_noise < 0.0) throw FlagError("--synth_noise must be >= 0");
  config.synth.noise_sigma = FLAGS_synth_noise;
  config.synth.right_cu_offset_px = FLAGS_synth_right_cu_offset;
  config.synth.cache_dir = config.dataset == "synthetic" && !config.root.empty() ? config.root : DefaultCacheDir();

  if (FLAGS_out.empty()) throw FlagError("--out must name a folder");
  config.out = FLAGS_out;
  if (FLAGS_jobs < 1) throw FlagError("--jobs must be >= 1, got " + std::to_string(FLAGS_jobs));
  config.jobs = FLAGS_jobs;
  for (const std::string& item : SplitList(FLAGS_eval_lengths)) {
    const double length = ParseDouble("eval_lengths", item);
    if (!(length > 0.0)) throw FlagError("--eval_lengths: lengths must be > 0, got " + item);
    config.eval_lengths.push_back(length);
  }
  if (FLAGS_eval_step < 1) throw FlagError("--eval_step must be >= 1, got " + std::to_string(FLAGS_eval_step));
  config.eval_step = FLAGS_eval_step;
  config.plots = FLAGS_plots;

  ApplyFrontendFlags(&config.odometry.frontend);
  ApplySolverFlags(&config.odometry);
  try {
    config.odometry.Check();
  } catch (const std::invalid_argument& e) {
    throw FlagError(std::string("bad option: ") + e.what());
  }
  config.label = std::string(SolverKindName(config.odometry.solver)) +
                 (config.odometry.window_size > 0 ? "+window" + std::to_string(config.odometry.window_size) : "");
  return config;
}

}  // namespace cforb::tools
