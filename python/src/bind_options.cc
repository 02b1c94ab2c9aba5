// StereoRig, the enums and every options struct, nested as in C++ (options.frontend.extractor.orb_features).
#include <pybind11/stl.h>

#include "cforb/eval/kitti_metric.h"
#include "cforb/odometry/stereo_odometry.h"
#include "cforb/synth/synthetic_world.h"
#include "python/src/bindings.h"
#include "python/src/convert.h"
#include "solvers/ransac.h"

namespace cforb::python {
namespace {

// Enums take their C++ spelling as a string too (options.solver = "gn"), like the tools' flags.
template <typename E>
void BindEnum(py::module_& m, const char* name, const char* doc,
              const std::vector<std::pair<const char*, E>>& values) {
  py::enum_<E> binding(m, name, doc);
  for (const auto& [text, value] : values) binding.value(text, value);
  binding.def(py::init([values, name = std::string(name)](const std::string& text) {
                std::string known;
                for (const auto& [candidate, value] : values) {
                  if (text == candidate) return value;
                  known += (known.empty() ? "" : ", ") + std::string(candidate);
                }
                throw py::value_error(name + " must be one of " + known + ", got '" + text + "'");
              }),
              "From its name, e.g. \"ceres\".");
  py::implicitly_convertible<py::str, E>();
}

void BindEnums(py::module_& m) {
  BindEnum<SolverKind>(m, "SolverKind", "Frame-to-frame solver: gn (Gauss-Newton RANSAC, the paper) or ceres.",
                       {{"gn", SolverKind::kGaussNewton}, {"ceres", SolverKind::kCeres}});
  BindEnum<DetectorType>(m, "DetectorType", "Keypoint detector.",
                         {{"orb", DetectorType::kOrb}, {"brisk", DetectorType::kBrisk}});
  BindEnum<DescriptorType>(m, "DescriptorType", "Binary descriptor.",
                           {{"freak", DescriptorType::kFreak}, {"orb", DescriptorType::kOrb}});
  BindEnum<CeresRansacOptions::Hypothesis>(
      m, "CeresHypothesis", "How CeresRansac makes a hypothesis from a 3-point sample.",
      {{"closed_form", CeresRansacOptions::Hypothesis::kClosedForm},
       {"gauss_newton", CeresRansacOptions::Hypothesis::kGaussNewton}});
  BindEnum<SynthPreset>(m, "SynthPreset", "Synthetic world.",
                        {{"street", SynthPreset::kStreet}, {"indoor", SynthPreset::kIndoor}});
}

void BindRig(py::module_& m) {
  StructBinder<StereoRig>(m, "StereoRig",
                          "Rectified stereo rig: focal length f and principal point (cu, cv) in pixels, shared by "
                          "both cameras; the right camera sits `baseline` metres along the left camera's +x.")
      .Field("f", &StereoRig::f, "focal length, px")
      .Field("cu", &StereoRig::cu, "principal point u, px")
      .Field("cv", &StereoRig::cv, "principal point v, px")
      .Field("baseline", &StereoRig::baseline, "metres, > 0")
      .KeywordInit()
      .Finish()
      .def(py::init([](double f, double cu, double cv, double baseline) { return StereoRig{f, cu, cv, baseline}; }),
           py::arg("f"), py::arg("cu"), py::arg("cv"), py::arg("baseline"))
      .def("is_valid", &StereoRig::IsValid, "True when every field is finite, f > 0 and baseline > 0.")
      .def("check", &CheckRig, "Raises ValueError unless the rig is valid.");
}

void BindFrontendOptions(py::module_& m) {
  StructBinder<BucketingOptions>(m, "BucketingOptions", "Keypoints spread over a grid: the strongest per cell.")
      .Field("cell_size", &BucketingOptions::cell_size, "px, square cells")
      .Field("max_per_cell", &BucketingOptions::max_per_cell, "strongest kept per cell; 0 disables bucketing")
      .KeywordInit().Finish().def("check", &BucketingOptions::Check, "Raises ValueError naming a bad field.");
  StructBinder<FreakOptions>(m, "FreakOptions", "CFORB's FREAK descriptor pattern.")
      .Field("orientation_normalized", &FreakOptions::orientation_normalized, "rotate the pattern to the keypoint")
      .Field("scale_normalized", &FreakOptions::scale_normalized, "scale the pattern with the keypoint size")
      .Field("pattern_scale", &FreakOptions::pattern_scale, "outer radius, px, at the reference keypoint size")
      .Field("n_octaves", &FreakOptions::n_octaves, "octaves of precomputed pattern scales")
      .KeywordInit().Finish().def("check", &FreakOptions::Check, "Raises ValueError naming a bad field.");
  using EO = ExtractorOptions;
  StructBinder<EO>(m, "ExtractorOptions", "Detection, bucketing and description of one image.")
      .Field("detector", &EO::detector, "DetectorType or 'orb' / 'brisk'")
      .Field("orb_features", &EO::orb_features, "ORB keypoints kept before bucketing (0: every corner, bucketing alone chooses)")
      .Field("orb_levels", &EO::orb_levels, "ORB pyramid levels")
      .Field("orb_scale_factor", &EO::orb_scale_factor, "ORB pyramid scale factor")
      .Field("orb_fast_threshold", &EO::orb_fast_threshold, "ORB FAST threshold")
      .Field("orb_edge_threshold", &EO::orb_edge_threshold, "px border without keypoints")
      .Field("brisk_threshold", &EO::brisk_threshold, "BRISK detection threshold")
      .Field("brisk_octaves", &EO::brisk_octaves, "BRISK octaves")
      .Field("bucketing", &EO::bucketing, "BucketingOptions")
      .Field("descriptor", &EO::descriptor, "DescriptorType or 'freak' / 'orb'")
      .Field("freak", &EO::freak, "FreakOptions, used with the FREAK descriptor")
      .KeywordInit().Finish().def("check", &EO::Check, "Raises ValueError naming a bad field.");
  using SO = StereoMatchOptions;
  StructBinder<SO>(m, "StereoMatchOptions", "Left-right matching under the vertical and horizontal constraints.")
      .Field("max_vertical_px", &SO::max_vertical_px, "|v_l - v_r| limit, px")
      .Field("min_disparity", &SO::min_disparity, "px")
      .Field("max_disparity", &SO::max_disparity, "px")
      .Field("max_distance_fraction", &SO::max_distance_fraction, "best distance <= this fraction of the bits")
      .Field("ratio", &SO::ratio, "best < ratio * second best; 1 disables")
      .Field("mutual", &SO::mutual, "mutual-best check")
      .Field("subpixel_half_window", &SO::subpixel_half_window, "SAD half window of sub-pixel disparity; 0 disables")
      .KeywordInit().Finish().def("check", &SO::Check, "Raises ValueError naming a bad field.");
  using CO = CircularMatchOptions;
  StructBinder<CO>(m, "CircularMatchOptions", "Previous-current matching windows and acceptance tests.")
      .Field("prev_left_window_half", &CO::prev_left_window_half, "px, without a motion prediction")
      .Field("cur_right_window_half", &CO::cur_right_window_half, "px, without a motion prediction")
      .Field("use_motion_prediction", &CO::use_motion_prediction, "centre the windows on predicted positions")
      .Field("predicted_window_half", &CO::predicted_window_half, "px, with a prediction")
      .Field("max_distance_fraction", &CO::max_distance_fraction, "refuse temporal matches farther than this")
      .Field("ratio", &CO::ratio, "best < ratio * second best in each window")
      .Field("subpixel_half_window", &CO::subpixel_half_window,
             "SAD half window of the sub-pixel temporal refinement; 0 (default) keeps integer pixels")
      .KeywordInit().Finish().def("check", &CO::Check, "Raises ValueError naming a bad field.");
  using FO = FrontendOptions;
  StructBinder<FO>(m, "FrontendOptions", "The CFORB frontend: extraction, stereo and circular matching.")
      .Field("extractor", &FO::extractor, "ExtractorOptions")
      .Field("stereo", &FO::stereo, "StereoMatchOptions")
      .Field("circular", &FO::circular, "CircularMatchOptions")
      .Field("cascade_coarse_threshold", &FO::cascade_coarse_threshold, "FREAK cascade threshold; -1 disables")
      .Field("min_triangulation_disparity", &FO::min_triangulation_disparity, "px")
      .Field("right_max_per_cell", &FO::right_max_per_cell, "bucketing cap of the right image; 0 keeps all")
      .Field("parallel_left_right", &FO::parallel_left_right, "extract left and right on two threads")
      .KeywordInit().Finish().def("check", &FO::Check, "Raises ValueError naming a bad field.");
}

// The RANSAC fields both solvers' options share, under the same names.
template <typename O>
StructBinder<O>& RansacFields(StructBinder<O>& b) {
  return b.Field("ransac_iterations", &O::ransac_iterations, "minimal samples drawn at most")
      .Field("confidence", &O::confidence, "early exit once this sure of an outlier-free sample; 1 disables")
      .Field("inlier_threshold_px2", &O::inlier_threshold_px2, "Definition 1 theta, px^2 (left + right)")
      .Field("min_inliers", &O::min_inliers, "fewer inliers is a failure")
      .Field("min_depth_m", &O::min_depth_m, "closer points are not used")
      .Field("max_depth_m", &O::max_depth_m, "farther points count as at infinity")
      .Field("seed", &O::seed, "RANSAC seed");
}

void BindSolverOptions(py::module_& m) {
  using GO = GaussNewtonRansacOptions;
  StructBinder<GO> gn(m, "GaussNewtonRansacOptions", "The paper's solver: Gauss-Newton on 3-point RANSAC samples.");
  RansacFields(gn)
      .Field("minimal_max_iterations", &GO::minimal_max_iterations, "GN steps per minimal solve")
      .Field("minimal_step_tolerance", &GO::minimal_step_tolerance, "convergence of a minimal solve")
      .Field("refine_max_iterations", &GO::refine_max_iterations, "GN steps of the inlier refinement")
      .Field("refine_step_tolerance", &GO::refine_step_tolerance, "convergence of the refinement")
      .Field("reselect_rounds", &GO::reselect_rounds, "inlier re-selections after refining")
      .KeywordInit().Finish().def("check", &GO::Check, "Raises ValueError naming a bad field.");
  using CRO = CeresRansacOptions;
  StructBinder<CRO> ceres(m, "CeresRansacOptions", "RANSAC then a Huber-robust Ceres refinement (the default).");
  RansacFields(ceres)
      .Field("hypothesis", &CRO::hypothesis, "CeresHypothesis or 'closed_form' / 'gauss_newton'")
      .Field("minimal_gn_iterations", &CRO::minimal_gn_iterations, "polish steps of a hypothesis")
      .Field("local_optimization", &CRO::local_optimization, "GN on the best hypothesis' inliers, then re-select")
      .Field("huber_delta_px", &CRO::huber_delta_px, "Huber delta, px")
      .Field("solver_iterations", &CRO::solver_iterations, "refinement iterations")
      .Field("function_tolerance", &CRO::function_tolerance, "relative cost-change stop of the refinement (as Ceres')")
      .Field("refine_points", &CRO::refine_points, "refine the inliers' points too (two-view stereo BA)")
      .Field("use_ceres", &CRO::use_ceres, "the refinement by Ceres instead of the built-in solver (the same steps)")
      .KeywordInit().Finish().def("check", &CRO::Check, "Raises ValueError naming a bad field.");
  using WO = SlidingWindowOptions;
  StructBinder<WO>(m, "SlidingWindowOptions", "Bundle adjustment over the last K frames.")
      .Field("window_size", &WO::window_size, "K (StereoOdometryOptions.window_size overrides it)")
      .Field("huber_delta_px", &WO::huber_delta_px, "Huber delta, px")
      .Field("max_iterations", &WO::max_iterations, "LM iterations (cold windows)")
      .Field("min_track_frames", &WO::min_track_frames, "frames a point needs to be used")
      .Field("use_ceres", &WO::use_ceres, "Ceres' DENSE_SCHUR instead of the built-in solver")
      .Field("use_sparse_schur", &WO::use_sparse_schur, "Ceres' SPARSE_SCHUR instead of the built-in solver")
      .Field("min_disparity_px", &WO::min_disparity_px, "triangulate from the first observation above this")
      .Field("function_tolerance", &WO::function_tolerance, "relative cost-change stop (as Ceres')")
      .Field("warm_start", &WO::warm_start, "StereoOdometry passes the last window's points to the next")
      .Field("warm_max_iterations", &WO::warm_max_iterations, "LM iterations when most points start warm")
      .KeywordInit().Finish().def("check", &WO::Check, "Raises ValueError naming a bad field.");
  using DO = DisparityOffsetOptions;
  StructBinder<DO>(m, "DisparityOffsetOptions", "Self-calibration of the rig's disparity offset (docs/bias.md).")
      .Field("estimate", &DO::estimate, "False keeps initial_px for the whole sequence")
      .Field("initial_px", &DO::initial_px, "offset used until frames are pooled")
      .Field("prior_sigma_px", &DO::prior_sigma_px, "weak prior on the pooled value")
      .Field("max_abs_px", &DO::max_abs_px, "larger per-frame estimates are skipped")
      .Field("significance_sigmas", &DO::significance_sigmas,
             "apply the pooled offset only once this many sigmas from initial_px; 0 applies it at once")
      .Field("min_inliers", &DO::min_inliers, "fewer points give no estimate")
      .Field("huber_delta_px", &DO::huber_delta_px, "Huber delta, px")
      .Field("max_iterations", &DO::max_iterations, "Gauss-Newton iterations")
      .KeywordInit().Finish().def("check", &DO::Check, "Raises ValueError naming a bad field.");
}

void BindOdometryOptions(py::module_& m) {
  using O = StereoOdometryOptions;
  StructBinder<O>(m, "StereoOdometryOptions",
                  "Everything StereoOdometry takes; the defaults are the C++ defaults (and cforb_run's).")
      .Field("frontend", &O::frontend, "FrontendOptions")
      .Field("solver", &O::solver, "SolverKind or 'gn' / 'ceres'")
      .Field("gauss_newton", &O::gauss_newton, "GaussNewtonRansacOptions")
      .Field("ceres", &O::ceres, "CeresRansacOptions")
      .Field("window_size", &O::window_size, "sliding-window BA over the last K frames; 0 off, else >= 2")
      .Field("window", &O::window, "SlidingWindowOptions")
      .Field("disparity_offset", &O::disparity_offset, "DisparityOffsetOptions")
      .Field("min_correspondences", &O::min_correspondences, "fewer circular matches mark a frame lost")
      .Field("min_inliers", &O::min_inliers, "fewer solver inliers mark a frame lost")
      .Field("max_translation_m", &O::max_translation_m, "larger per-frame translations mark a frame lost")
      .Field("max_rotation_deg", &O::max_rotation_deg, "larger per-frame rotations mark a frame lost")
      .Field("use_motion_prior", &O::use_motion_prior, "constant-velocity prior for frontend and solver")
      .KeywordInit().Finish().def("check", &O::Check, "Raises ValueError naming the bad field.");
}

void BindOtherOptions(py::module_& m) {
  StructBinder<KittiMetricOptions>(m, "KittiMetricOptions", "Segment lengths and step of the KITTI metric.")
      .Field("lengths", &KittiMetricOptions::lengths, "segment lengths, m (devkit 100..800); assign a new list")
      .Field("step", &KittiMetricOptions::step, "a segment starts every `step` frames")
      .Field("frame_period_s", &KittiMetricOptions::frame_period_s, "for the speed bins; KITTI is 10 Hz")
      .KeywordInit().Finish().def("check", &KittiMetricOptions::Check, "Raises ValueError naming a bad field.");
  using S = SynthOptions;
  StructBinder<S>(m, "SynthOptions", "The synthetic stereo world (docs/synthetic.md); hard-image ranges not exposed.")
      .Field("preset", &S::preset, "SynthPreset or 'street' / 'indoor'")
      .Field("frames", &S::frames, "number of frames")
      .Field("seed", &S::seed, "world seed")
      .Field("noise_sigma", &S::noise_sigma, "Gaussian image noise, grey levels")
      .Field("exposure_change", &S::exposure_change, "max relative gain drift over the sequence")
      .Field("frame_step", &S::frame_step, "frame i shows 10 Hz sample i * frame_step")
      .Field("right_cu_offset_px", &S::right_cu_offset_px,
             "right principal point rendered this many px off the calibration (docs/bias.md)")
      .Field("heavy_noise_sigma", &S::heavy_noise_sigma, "noise of the heavy-noise frames")
      .Field("exposure_jump_frame", &S::exposure_jump_frame, "-1: never")
      .Field("exposure_jump_gain", &S::exposure_jump_gain, "gain factor from exposure_jump_frame on")
      .KeywordInit().Finish().def("check", &S::Check, "Raises ValueError naming a bad field.");
}

}  // namespace

void BindOptions(py::module_& m) {
  BindEnums(m);
  BindRig(m);
  BindFrontendOptions(m);
  BindSolverOptions(m);
  BindOdometryOptions(m);
  BindOtherOptions(m);
}

}  // namespace cforb::python
