// The definitions of the flags cforb_run, cforb_compare and cforb_bias share: names, defaults and help texts,
// nothing else (tools/run_config.cc turns their values into a RunConfig). Defaults come from the library's
// options structs, so the command line and the library cannot disagree.
#include "tools/run_flags.h"

#include "cforb/io/raw_datasets.h"
#include "cforb/odometry/stereo_odometry.h"
#include "cforb/synth/synthetic_world.h"

namespace {

std::string DetectorName(cforb::DetectorType type) { return type == cforb::DetectorType::kBrisk ? "brisk" : "orb"; }
std::string DescriptorName(cforb::DescriptorType type) {
  return type == cforb::DescriptorType::kOrb ? "orb" : "freak";
}

const cforb::StereoOdometryOptions kDefaults;
const cforb::FrontendOptions& kFrontend = kDefaults.frontend;

}  // namespace

// Dataset.
DEFINE_string(dataset, "synthetic",
              "kitti | tsukuba | synthetic | euroc (EuRoC MAV ASL folders) | folder (left/, right/ and a "
              "calibration file of one's own rig); euroc and folder are rectified while loading");
DEFINE_string(root, "",
              "dataset folder: kitti: the folder holding sequences/ and poses/; tsukuba: the dataset root; "
              "euroc/folder: the sequence folder, or the folder holding the --sequences folders; "
              "synthetic: where rendered sequences are cached (default $XDG_CACHE_HOME/cforb/synthetic, "
              "~/.cache/cforb/synthetic or ./cforb_data/synthetic)");
DEFINE_string(sequences, "", "comma-separated sequences (kitti: 06,01; tsukuba: illuminations, e.g. daylight; "
              "synthetic: 00; euroc/folder: sub-folders of --root, e.g. MH_01_easy); empty: 00 (synthetic), daylight "
              "(tsukuba), --root itself (euroc, folder); required for kitti");
DEFINE_string(camera, "gray", "kitti camera pair: gray (image_0/1, P0/P1) | color (image_2/3, P2/P3)");
DEFINE_int32(max_frames, 0, "process only the first N frames of every sequence (0: all)");
DEFINE_double(tsukuba_fps, 0.0,
              "tsukuba frame rate, frames per second (0: ROOT/frame_rate.txt when present, else the real "
              "dataset's 30)");
DEFINE_string(calibration, "",
              "folder: the stereo calibration file (OpenCV FileStorage K1 D1 K2 D2 R T image_width image_height, or "
              "Kalibr camchain.yaml); empty: calibration.yaml|.yml|.xml or camchain.yaml in the sequence folder");
DEFINE_double(folder_fps, cforb::StereoFolderOptions().fps,
              "folder: frames per second for the timestamps when the sequence folder has no times.txt");
DEFINE_double(rectify_alpha, cforb::RectificationOptions().alpha,
              "euroc/folder: rectification alpha (cv::stereoRectify): 0 keeps only valid pixels, 1 all raw pixels");
DEFINE_string(synth_preset, "street", "synthetic world preset: street | indoor");
DEFINE_int32(synth_frames, 300, "frames of the synthetic sequence");
DEFINE_int32(synth_seed, 1, "seed of the synthetic world");
DEFINE_double(synth_noise, cforb::SynthOptions().noise_sigma, "image noise sigma (grey levels) of the synthetic world");
DEFINE_double(synth_right_cu_offset, 0.0,
              "render the synthetic right image with its principal point this many px right of the calibration "
              "(a KITTI-like disparity offset, docs/bias.md)");

// Output and evaluation.
DEFINE_string(out, "cforb_results", "output folder");
DEFINE_int32(jobs, 1, "sequences processed in parallel (results are identical for any value)");
DEFINE_string(eval_lengths, "", "evaluation segment lengths in metres, e.g. 5,10,20,30,40; empty: official 100..800");
DEFINE_int32(eval_step, 10, "evaluation start-frame step (devkit: 10)");
DEFINE_bool(plots, true, "write gnuplot PNG plots next to the evaluation");
DEFINE_bool(overwrite, false,
            "cforb_run: redo sequences whose outputs in --out are complete (OUT/NN.done); without it they are kept "
            "and only re-evaluated, and incomplete ones are redone from their first frame");
DEFINE_int32(resource_every, 0,
             "cforb_run: every N frames a row of OUT/NN_resources.csv (frame, resident memory kB, ms/frame); 0: off");

// Odometry.
DEFINE_string(solver, "ceres", "frame-to-frame solver: gn (Gauss-Newton RANSAC, the paper) | ceres (Huber RANSAC)");
DEFINE_int32(window, 0, "sliding-window bundle adjustment over the last K frames; 0 off, otherwise K >= 2");
DEFINE_int32(min_correspondences, kDefaults.min_correspondences, "fewer circular matches mark a frame lost");
DEFINE_int32(min_inliers, kDefaults.min_inliers, "fewer solver inliers mark a frame lost");
DEFINE_double(max_translation_m, kDefaults.max_translation_m, "larger per-frame translations mark a frame lost");
DEFINE_double(max_rotation_deg, kDefaults.max_rotation_deg, "larger per-frame rotations mark a frame lost");
DEFINE_bool(motion_prior, kDefaults.use_motion_prior,
            "give the constant-velocity prediction to the frontend and the solver");

// Frontend.
DEFINE_string(detector, DetectorName(kFrontend.extractor.detector), "keypoint detector: orb | brisk");
DEFINE_string(descriptor, DescriptorName(kFrontend.extractor.descriptor), "descriptor: freak | orb");
DEFINE_int32(orb_features, kFrontend.extractor.orb_features,
             "ORB keypoints kept before bucketing, the strongest over the whole image (0: every corner, bucketing "
             "alone chooses)");
DEFINE_int32(orb_levels, kFrontend.extractor.orb_levels, "ORB pyramid levels");
DEFINE_int32(orb_fast_threshold, kFrontend.extractor.orb_fast_threshold, "ORB FAST threshold");
DEFINE_int32(brisk_threshold, kFrontend.extractor.brisk_threshold, "BRISK detection threshold");
DEFINE_int32(bucket_size, kFrontend.extractor.bucketing.cell_size, "bucketing cell size, px");
DEFINE_int32(bucket_max, kFrontend.extractor.bucketing.max_per_cell, "keypoints kept per cell (0: no bucketing)");
DEFINE_double(max_vertical_px, kFrontend.stereo.max_vertical_px, "stereo vertical constraint, px");
DEFINE_double(max_disparity, kFrontend.stereo.max_disparity, "stereo horizontal constraint, px");
DEFINE_double(stereo_max_distance, kFrontend.stereo.max_distance_fraction,
              "stereo matches farther than this fraction of the descriptor bits are refused");
DEFINE_double(stereo_ratio, kFrontend.stereo.ratio, "stereo ratio test (1 disables)");
DEFINE_bool(stereo_mutual, kFrontend.stereo.mutual, "stereo mutual-best check");
DEFINE_int32(subpixel_half_window, kFrontend.stereo.subpixel_half_window,
             "half size of the SAD patch of the sub-pixel disparity refinement, px (0: off)");
DEFINE_int32(temporal_subpixel_half_window, kFrontend.circular.subpixel_half_window,
             "half size of the SAD patch of the sub-pixel temporal (previous -> current left) refinement, px (0: off)");
DEFINE_double(circular_window, kFrontend.circular.prev_left_window_half,
              "circular matching window half-size without a prediction, px");
DEFINE_double(circular_predicted_window, kFrontend.circular.predicted_window_half,
              "circular matching window half-size around predicted positions, px");
DEFINE_double(circular_max_distance, kFrontend.circular.max_distance_fraction,
              "temporal matches farther than this fraction of the bits are refused");
DEFINE_bool(parallel_left_right, kFrontend.parallel_left_right, "extract left and right features on two threads");

// Solvers.
DEFINE_int32(ransac_iterations, -1, "RANSAC samples (-1: the solver's default)");
DEFINE_double(inlier_threshold_px2, -1.0, "Definition 1 inlier threshold, px^2 (-1: the solver's default)");
DEFINE_double(huber_px, -1.0, "ceres: Huber loss delta, px (-1: default)");
DEFINE_bool(refine_points, false, "ceres: also refine the points with their previous-frame observations");
DEFINE_bool(refine_with_ceres, false,
            "ceres: the inlier refinement by Ceres instead of the built-in Levenberg-Marquardt (the same steps)");
DEFINE_int32(solver_seed, 0, "RANSAC seed");
DEFINE_string(disparity_offset, "auto",
              "the rig's disparity offset, px: auto (self-calibrated while tracking, docs/bias.md) or a fixed value "
              "(0: trust the calibration)");

// A name not defined in this build is skipped, and a shared flag no group names is still listed (under
// "run_flags flags", which tests/cli/help_test.cc refuses): add new flags here.
const std::vector<cforb::tools::FlagGroup>& RunFlagGroups() {
  static const std::vector<cforb::tools::FlagGroup> groups = {
      {"Dataset",
       {"dataset", "root", "sequences", "camera", "max_frames", "tsukuba_fps", "calibration", "folder_fps",
        "rectify_alpha", "synth_preset", "synth_frames", "synth_seed", "synth_noise", "synth_right_cu_offset"}},
      {"Output and evaluation",
       {"out", "jobs", "eval_lengths", "eval_step", "plots", "overwrite", "resource_every"}},
      {"Odometry",
       {"solver", "window", "min_correspondences", "min_inliers", "max_translation_m", "max_rotation_deg",
        "motion_prior"}},
      {"Frontend",
       {"detector", "descriptor", "orb_features", "orb_levels", "orb_fast_threshold", "brisk_threshold",
        "bucket_size", "bucket_max", "max_vertical_px", "max_disparity", "stereo_max_distance", "stereo_ratio",
        "stereo_mutual", "subpixel_half_window", "temporal_subpixel_half_window", "circular_window",
        "circular_predicted_window", "circular_max_distance", "parallel_left_right"}},
      {"Solvers",
       {"ransac_iterations", "inlier_threshold_px2", "huber_px", "refine_points", "refine_with_ceres", "solver_seed",
        "disparity_offset"}},
  };
  return groups;
}
