#pragma once
// The flags cforb_run, cforb_compare and cforb_bias share (defined, with their help texts and defaults, in
// tools/run_flags.cc). Only tools/run_config.cc reads them to build a RunConfig; a tool that needs one value
// itself (cforb_compare's --detector override) includes this header instead of re-declaring it.
#include <vector>

#include <gflags/gflags.h>

#include "tools/tool_help.h"

// Dataset.
DECLARE_string(dataset);
DECLARE_string(root);
DECLARE_string(sequences);
DECLARE_string(camera);
DECLARE_int32(max_frames);
DECLARE_double(tsukuba_fps);
DECLARE_string(calibration);
DECLARE_double(folder_fps);
DECLARE_double(rectify_alpha);
DECLARE_string(synth_preset);
DECLARE_int32(synth_frames);
DECLARE_int32(synth_seed);
DECLARE_double(synth_noise);
DECLARE_double(synth_right_cu_offset);

// Output and evaluation.
DECLARE_string(out);
DECLARE_int32(jobs);
DECLARE_string(eval_lengths);
DECLARE_int32(eval_step);
DECLARE_bool(plots);

// Odometry.
DECLARE_string(solver);
DECLARE_int32(window);
DECLARE_int32(min_correspondences);
DECLARE_int32(min_inliers);
DECLARE_double(max_translation_m);
DECLARE_double(max_rotation_deg);
DECLARE_bool(motion_prior);

// Frontend.
DECLARE_string(detector);
DECLARE_string(descriptor);
DECLARE_int32(orb_features);
DECLARE_int32(orb_levels);
DECLARE_int32(orb_fast_threshold);
DECLARE_int32(brisk_threshold);
DECLARE_int32(bucket_size);
DECLARE_int32(bucket_max);
DECLARE_double(max_vertical_px);
DECLARE_double(max_disparity);
DECLARE_double(stereo_max_distance);
DECLARE_double(stereo_ratio);
DECLARE_bool(stereo_mutual);
DECLARE_int32(subpixel_half_window);
DECLARE_int32(temporal_subpixel_half_window);
DECLARE_double(circular_window);
DECLARE_double(circular_predicted_window);
DECLARE_double(circular_max_distance);
DECLARE_bool(parallel_left_right);

// Solvers.
DECLARE_int32(ransac_iterations);
DECLARE_double(inlier_threshold_px2);
DECLARE_double(huber_px);
DECLARE_bool(refine_points);
DECLARE_bool(refine_with_ceres);
DECLARE_int32(solver_seed);
DECLARE_string(disparity_offset);

// Their groups for --help (tools/tool_help.h), in the order of the definitions.
const std::vector<cforb::tools::FlagGroup>& RunFlagGroups();
