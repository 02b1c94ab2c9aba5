// StereoOdometry, the frontend alone and the solvers alone. Every call into C++ that does real work releases the
// GIL; each wrapper owns a mutex so two Python threads sharing one object queue instead of racing.
#include <memory>
#include <mutex>
#include <optional>

#include <pybind11/stl.h>

#include "cforb/features/frontend.h"
#include "cforb/odometry/stereo_odometry.h"
#include "python/src/bindings.h"
#include "python/src/convert.h"
#include "solvers/ceres_ransac.h"
#include "solvers/gauss_newton_ransac.h"
#include "solvers/sliding_window_ba.h"

namespace cforb::python {
namespace {

std::optional<Eigen::Isometry3d> OptionalPose(const py::object& pose, const char* what) {
  if (pose.is_none()) return std::nullopt;
  return PoseFromPython(pose, what);
}

// Correspondences as numpy columns. A class of our own: pybind11/stl.h would turn a bound std::vector into a list.
struct PyCorrespondences {
  Correspondences items;
};

template <int N>
py::array_t<double> Column(const Correspondences& items, Eigen::Matrix<double, N, 1> StereoCorrespondence::*field) {
  py::array_t<double> out({static_cast<py::ssize_t>(items.size()), static_cast<py::ssize_t>(N)});
  auto view = out.mutable_unchecked<2>();
  for (size_t i = 0; i < items.size(); ++i) {
    for (int k = 0; k < N; ++k) view(i, k) = (items[i].*field)(k);
  }
  return out;
}

template <int N>
void FillColumn(const py::object& value, const char* what, Eigen::Matrix<double, N, 1> StereoCorrespondence::*field,
                Correspondences* items) {
  if (value.is_none()) return;
  const py::array_t<double> array = MatrixArg(value, N, what);
  if (static_cast<size_t>(array.shape(0)) != items->size()) {
    throw py::value_error(std::string(what) + ": expected " + std::to_string(items->size()) + " rows, got " +
                          std::to_string(array.shape(0)));
  }
  auto view = array.unchecked<2>();
  for (size_t i = 0; i < items->size(); ++i) {
    for (int k = 0; k < N; ++k) ((*items)[i].*field)(k) = view(i, k);
  }
}

PyCorrespondences MakeCorrespondences(const py::object& point_in_prev, const py::object& left_in_cur,
                                      const py::object& right_in_cur, const py::object& left_in_prev,
                                      const py::object& right_in_prev, const py::object& track_id) {
  PyCorrespondences out;
  out.items.resize(MatrixArg(point_in_prev, 3, "point_in_prev").shape(0));
  FillColumn<3>(point_in_prev, "point_in_prev", &StereoCorrespondence::point_in_prev, &out.items);
  FillColumn<2>(left_in_cur, "left_in_cur", &StereoCorrespondence::left_in_cur, &out.items);
  FillColumn<2>(right_in_cur, "right_in_cur", &StereoCorrespondence::right_in_cur, &out.items);
  FillColumn<2>(left_in_prev, "left_in_prev", &StereoCorrespondence::left_in_prev, &out.items);
  FillColumn<2>(right_in_prev, "right_in_prev", &StereoCorrespondence::right_in_prev, &out.items);
  if (!track_id.is_none()) {
    const auto ids = py::array_t<int64_t, py::array::c_style | py::array::forcecast>::ensure(track_id);
    if (!ids || ids.ndim() != 1 || static_cast<size_t>(ids.shape(0)) != out.items.size()) {
      throw py::value_error("track_id: expected " + std::to_string(out.items.size()) + " integers");
    }
    for (size_t i = 0; i < out.items.size(); ++i) out.items[i].track_id = ids.at(i);
  }
  return out;
}

void BindCorrespondences(py::module_& m) {
  using C = PyCorrespondences;
  py::class_<C>(m, "Correspondences",
                "Circular matches between the previous and current stereo pairs, as numpy columns (copies). "
                "Build your own from arrays to feed CFORB's solvers.")
      .def(py::init(&MakeCorrespondences), py::arg("point_in_prev"), py::arg("left_in_cur"), py::arg("right_in_cur"),
           py::arg("left_in_prev") = py::none(), py::arg("right_in_prev") = py::none(),
           py::arg("track_id") = py::none(),
           "point_in_prev (N, 3) metres in the previous left camera; left_in_cur, right_in_cur (N, 2) pixels "
           "observed in the current pair; optional left_in_prev, right_in_prev (N, 2) and track_id (N,).")
      .def("__len__", [](const C& c) { return c.items.size(); })
      .def_property_readonly("point_in_prev", [](const C& c) { return Column<3>(c.items, &StereoCorrespondence::point_in_prev); },
                             "(N, 3) metres, triangulated in the previous left camera")
      .def_property_readonly("left_in_cur", [](const C& c) { return Column<2>(c.items, &StereoCorrespondence::left_in_cur); },
                             "(N, 2) pixels in the current left image")
      .def_property_readonly("right_in_cur", [](const C& c) { return Column<2>(c.items, &StereoCorrespondence::right_in_cur); },
                             "(N, 2) pixels in the current right image")
      .def_property_readonly("left_in_prev", [](const C& c) { return Column<2>(c.items, &StereoCorrespondence::left_in_prev); },
                             "(N, 2) pixels in the previous left image")
      .def_property_readonly("right_in_prev", [](const C& c) { return Column<2>(c.items, &StereoCorrespondence::right_in_prev); },
                             "(N, 2) pixels in the previous right image")
      .def_property_readonly("track_id",
                             [](const C& c) {
                               py::array_t<int64_t> out(static_cast<py::ssize_t>(c.items.size()));
                               for (size_t i = 0; i < c.items.size(); ++i) out.mutable_at(i) = c.items[i].track_id;
                               return out;
                             },
                             "(N,) track ids, stable while a feature keeps being matched");
}

void BindStats(py::module_& m) {
  using F = FrontendStats;
  StructBinder<F>(m, "FrontendStats", "Per-frame frontend counts and wall-clock milliseconds.")
      .ReadOnly("keypoints_left", &F::keypoints_left, "").ReadOnly("keypoints_right", &F::keypoints_right, "")
      .ReadOnly("stereo_matches", &F::stereo_matches, "").ReadOnly("circular_matches", &F::circular_matches, "")
      .ReadOnly("ms_detect", &F::ms_detect, "").ReadOnly("ms_describe", &F::ms_describe, "")
      .ReadOnly("ms_stereo", &F::ms_stereo, "").ReadOnly("ms_circular", &F::ms_circular, "")
      .ReadOnly("ms_extract_wall", &F::ms_extract_wall, "").ReadOnly("ms_total", &F::ms_total, "")
      .Finish();
  using D = SolverDiagnostics;
  StructBinder<D>(m, "SolverDiagnostics", "What a pose solve did.")
      .ReadOnly("hypotheses", &D::hypotheses, "minimal samples tried")
      .ReadOnly("iterations", &D::iterations, "refinement iterations")
      .ReadOnly("final_cost", &D::final_cost, "robust cost over the inliers")
      .ReadOnly("inliers", &D::inliers, "").ReadOnly("ms", &D::ms, "wall time of the solve")
      .Finish();
  using T = OdometryTimings;
  StructBinder<T>(m, "OdometryTimings", "Wall-clock milliseconds per stage of one track() call.")
      .ReadOnly("frontend", &T::frontend, "").ReadOnly("solver", &T::solver, "").ReadOnly("window", &T::window, "")
      .ReadOnly("offset", &T::offset, "").ReadOnly("total", &T::total, "")
      .Finish();
  using S = OdometryStats;
  StructBinder<S>(m, "OdometryStats", "Statistics of one frame.")
      .ReadOnly("frame", &S::frame, "0-based index since construction / reset()")
      .ReadOnly("timestamp", &S::timestamp, "").ReadOnly("frontend", &S::frontend, "FrontendStats")
      .ReadOnly("solver", &S::solver, "SolverDiagnostics").ReadOnly("inliers", &S::inliers, "")
      .ReadOnly("lost", &S::lost, "no motion measured: the constant-velocity prediction was used")
      .ReadOnly("lost_reason", &S::lost_reason, "empty unless lost")
      .ReadOnly("window_refined", &S::window_refined, "")
      .ReadOnly("disparity_offset_px", &S::disparity_offset_px, "offset the correspondences were corrected with")
      .ReadOnly("ms", &S::ms, "OdometryTimings")
      .Finish();
  StructBinder<TrackResult>(m, "TrackResult", "One frame's pose, motion and statistics.")
      .Computed("world_from_cam", [](const TrackResult& r) { return PoseToNumpy(r.world_from_cam); },
                "4x4 left-camera pose, first frame the identity (KITTI convention)")
      .Computed("cur_from_prev", [](const TrackResult& r) { return PoseToNumpy(r.cur_from_prev); },
                "4x4 motion applied for this frame")
      .ReadOnly("stats", &TrackResult::stats, "OdometryStats")
      .Finish();
}

class PyOdometry {
 public:
  PyOdometry(const StereoOdometryOptions& options, const StereoRig& rig) : odometry_(options, rig) {}

  TrackResult Track(const py::object& left, const py::object& right, double timestamp) {
    const cv::Mat left_view = ImageView(left, "left");
    const cv::Mat right_view = ImageView(right, "right");
    // The arguments' references keep both buffers alive while the GIL is released.
    py::gil_scoped_release release;
    std::lock_guard<std::mutex> lock(mutex_);
    return odometry_.Track(left_view, right_view, timestamp);
  }
  TrackResult Skip(double timestamp, const std::string& reason) {
    py::gil_scoped_release release;
    std::lock_guard<std::mutex> lock(mutex_);
    return odometry_.Skip(timestamp, reason);
  }
  void Reset() {
    py::gil_scoped_release release;
    std::lock_guard<std::mutex> lock(mutex_);
    odometry_.Reset();
  }
  const StereoOdometryOptions& options() const { return odometry_.options(); }
  const StereoRig& rig() const { return odometry_.rig(); }

 private:
  StereoOdometry odometry_;
  std::mutex mutex_;
};

void BindStereoOdometry(py::module_& m) {
  py::class_<PyOdometry>(m, "StereoOdometry",
                         "Stereo visual odometry: one track() call per rectified pair. The first frame is the "
                         "identity; a frame whose motion cannot be measured is marked lost and takes the "
                         "constant-velocity prediction.")
      .def(py::init<const StereoOdometryOptions&, const StereoRig&>(), py::arg("options"), py::arg("rig"),
           "Raises ValueError (the C++ message) for bad options or rig.")
      .def("track", &PyOdometry::Track, py::arg("left"), py::arg("right"), py::arg("timestamp") = 0.0,
           "Tracks one rectified pair of 2-D uint8 arrays of equal shape (read in place when rows are contiguous, "
           "never copied). Returns a TrackResult. Raises TypeError for a non-array or another dtype, ValueError for "
           "another shape, an empty image, non-adjacent pixels or a size change. Releases the GIL.")
      .def("skip", &PyOdometry::Skip, py::arg("timestamp"), py::arg("reason") = "skipped",
           "A frame without images: advances by the constant-velocity prediction and marks it lost.")
      .def("reset", &PyOdometry::Reset, "Back to the state after construction.")
      .def_property_readonly("options", [](const PyOdometry& o) { return o.options(); }, "a copy of the options")
      .def_property_readonly("rig", [](const PyOdometry& o) { return o.rig(); }, "a copy of the rig");
}

struct PyFrontendOutput {
  PyCorrespondences correspondences;
  FrontendStats stats;
};

class PyFrontend {
 public:
  PyFrontend(const FrontendOptions& options, const StereoRig& rig) : frontend_(options, rig) {}
  PyFrontendOutput Process(const py::object& left, const py::object& right, const py::object& predicted) {
    const cv::Mat left_view = ImageView(left, "left");
    const cv::Mat right_view = ImageView(right, "right");
    const std::optional<Eigen::Isometry3d> prediction = OptionalPose(predicted, "predicted_cur_from_prev");
    py::gil_scoped_release release;
    std::lock_guard<std::mutex> lock(mutex_);
    FrontendOutput out = frontend_.Process(left_view, right_view, prediction);
    return PyFrontendOutput{PyCorrespondences{std::move(out.correspondences)}, out.stats};
  }
  void Reset() {
    std::lock_guard<std::mutex> lock(mutex_);
    frontend_.Reset();
  }

 private:
  StereoFrontend frontend_;
  std::mutex mutex_;
};

void BindFrontend(py::module_& m) {
  py::class_<PyFrontendOutput>(m, "FrontendOutput", "Correspondences with the previous pair, and statistics.")
      .def_readonly("correspondences", &PyFrontendOutput::correspondences, "Correspondences (empty on the first frame)")
      .def_readonly("stats", &PyFrontendOutput::stats, "FrontendStats");
  py::class_<PyFrontend>(m, "StereoFrontend",
                         "The CFORB frontend alone: ORB + FREAK + stereo and circular matching against the previous "
                         "pair given to process().")
      .def(py::init<const FrontendOptions&, const StereoRig&>(), py::arg("options"), py::arg("rig"))
      .def("process", &PyFrontend::Process, py::arg("left"), py::arg("right"),
           py::arg("predicted_cur_from_prev") = py::none(),
           "One rectified pair (2-D uint8 arrays, as StereoOdometry.track); the optional 4x4 prediction centres "
           "the circular-matching windows. Returns a FrontendOutput. Releases the GIL.")
      .def("reset", &PyFrontend::Reset, "Forgets the previous frame and restarts track ids at 0.");
}

// Both frame-to-frame solvers behind one wrapper: they share PoseSolver::Solve.
template <typename Solver, typename Options>
class PySolver {
 public:
  explicit PySolver(const Options& options) : solver_(options) {}
  PoseSolverResult Solve(const StereoRig& rig, const PyCorrespondences& correspondences, const py::object& prior) {
    const std::optional<Eigen::Isometry3d> prior_pose = OptionalPose(prior, "prior_cur_from_prev");
    py::gil_scoped_release release;
    std::lock_guard<std::mutex> lock(mutex_);
    return solver_.Solve(rig, correspondences.items, prior_pose);
  }
  const Options& options() const { return solver_.options(); }

 private:
  Solver solver_;
  std::mutex mutex_;
};

template <typename Solver, typename Options>
void BindSolver(py::module_& m, const char* name, const char* doc) {
  using W = PySolver<Solver, Options>;
  py::class_<W>(m, name, doc)
      .def(py::init<const Options&>(), py::arg("options") = Options())
      .def("solve", &W::Solve, py::arg("rig"), py::arg("correspondences"), py::arg("prior_cur_from_prev") = py::none(),
           "cur_from_prev from Correspondences; the optional 4x4 prior seeds the solve. Returns a PoseSolverResult "
           "(failures are reported in it, not raised). Releases the GIL.")
      .def_property_readonly("options", [](const W& w) { return w.options(); });
}

void BindSolvers(py::module_& m) {
  py::enum_<SolverFailure>(m, "SolverFailure", "Why a solve failed.")
      .value("NONE", SolverFailure::kNone).value("TOO_FEW_POINTS", SolverFailure::kTooFewPoints)
      .value("DEGENERATE", SolverFailure::kDegenerate).value("NO_CONSENSUS", SolverFailure::kNoConsensus)
      .value("NO_CONVERGENCE", SolverFailure::kNoConvergence);
  using R = PoseSolverResult;
  StructBinder<R>(m, "PoseSolverResult", "A frame-to-frame solve.")
      .ReadOnly("success", &R::success, "").ReadOnly("failure", &R::failure, "SolverFailure")
      .ReadOnly("failure_reason", &R::failure_reason, "empty on success")
      .Computed("cur_from_prev", [](const R& r) { return PoseToNumpy(r.cur_from_prev); }, "4x4; identity on failure")
      .Computed("inliers", [](const R& r) {
                  py::array_t<bool> out(static_cast<py::ssize_t>(r.inliers.size()));
                  for (size_t i = 0; i < r.inliers.size(); ++i) out.mutable_at(i) = r.inliers[i];
                  return out;
                }, "(N,) bool, one per correspondence")
      .ReadOnly("diagnostics", &R::diagnostics, "SolverDiagnostics")
      .Finish();
  BindSolver<CeresRansac, CeresRansacOptions>(m, "CeresRansac",
                                              "RANSAC over 3-point samples, then a Huber-robust Ceres refinement.");
  BindSolver<GaussNewtonRansac, GaussNewtonRansacOptions>(m, "GaussNewtonRansac",
                                                          "The paper's solver: Gauss-Newton RANSAC (libviso2's).");
}

WindowFrame MakeWindowFrame(const py::object& world_from_cam, const py::object& track_id, const py::object& left,
                            const py::object& right) {
  WindowFrame frame;
  frame.world_from_cam = PoseFromPython(world_from_cam, "world_from_cam");
  const auto ids = py::array_t<int64_t, py::array::c_style | py::array::forcecast>::ensure(track_id);
  if (!ids || ids.ndim() != 1) throw py::value_error("track_id: expected a 1-D array of integers");
  const py::array_t<double> l = MatrixArg(left, 2, "left"), r = MatrixArg(right, 2, "right");
  if (l.shape(0) != ids.shape(0) || r.shape(0) != ids.shape(0)) {
    throw py::value_error("left and right need one (u, v) row per track_id");
  }
  for (py::ssize_t i = 0; i < ids.shape(0); ++i) {
    frame.observations.push_back({ids.at(i), {l.at(i, 0), l.at(i, 1)}, {r.at(i, 0), r.at(i, 1)}});
  }
  return frame;
}

void BindWindow(py::module_& m) {
  py::class_<WindowFrame>(m, "WindowFrame", "One frame of a sliding window: initial pose and observations.")
      .def(py::init(&MakeWindowFrame), py::arg("world_from_cam"), py::arg("track_id"), py::arg("left"),
           py::arg("right"), "4x4 pose, (N,) track ids, (N, 2) left and right pixels.")
      .def_property_readonly("world_from_cam", [](const WindowFrame& f) { return PoseToNumpy(f.world_from_cam); })
      .def("__len__", [](const WindowFrame& f) { return f.observations.size(); });
  using R = SlidingWindowResult;
  StructBinder<R>(m, "SlidingWindowResult", "A window refinement.")
      .ReadOnly("success", &R::success, "").ReadOnly("failure_reason", &R::failure_reason, "")
      .Computed("world_from_cam", [](const R& r) { return TrajectoryToNumpy(r.world_from_cam); }, "(K, 4, 4)")
      .Computed("point_in_world", [](const R& r) {
                  py::dict out;
                  for (const auto& [id, p] : r.point_in_world) out[py::int_(id)] = py::make_tuple(p.x(), p.y(), p.z());
                  return out;
                }, "{track_id: (x, y, z)}")
      .ReadOnly("num_points", &R::num_points, "").ReadOnly("num_residuals", &R::num_residuals, "")
      .ReadOnly("num_warm_points", &R::num_warm_points, "of num_points, started from initial points")
      .ReadOnly("initial_cost", &R::initial_cost, "").ReadOnly("final_cost", &R::final_cost, "")
      .ReadOnly("ms", &R::ms, "")
      .Finish();
  py::class_<SlidingWindowBA>(m, "SlidingWindowBA", "Bundle adjustment over K frames; the oldest pose stays fixed.")
      .def(py::init<const SlidingWindowOptions&>(), py::arg("options") = SlidingWindowOptions())
      .def("refine",
           [](const SlidingWindowBA& ba, const StereoRig& rig, const std::vector<WindowFrame>& frames) {
             py::gil_scoped_release release;
             return ba.Refine(rig, frames);
           },
           py::arg("rig"), py::arg("frames"), "frames: WindowFrame list, oldest first. Releases the GIL.");
}

}  // namespace

void BindOdometry(py::module_& m) {
  BindCorrespondences(m);
  BindStats(m);
  BindStereoOdometry(m);
  BindFrontend(m);
  BindSolvers(m);
  BindWindow(m);
}

}  // namespace cforb::python
