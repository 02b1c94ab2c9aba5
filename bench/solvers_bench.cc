// Speed of the pose solvers on synthetic KITTI-like problems (tests/solvers/synthetic_stereo.h): each
// frame-to-frame solver at 100 / 300 / 1000 correspondences with 30 % mismatches, and the window BA with K = 5
// (cold, and warm-started as StereoOdometry runs it).
// Links cforb_solvers only (no OpenCV).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <unordered_map>
#include <vector>

#include "solvers/ceres_ransac.h"
#include "solvers/disparity_offset.h"
#include "solvers/gauss_newton_ransac.h"
#include "solvers/sliding_window_ba.h"
#include "tests/solvers/synthetic_stereo.h"

namespace cforb {
namespace {

constexpr int kProblems = 8;  // cycled, so one lucky sample set does not decide the time

std::vector<testing::SyntheticProblem> Problems(int num_points) {
  std::vector<testing::SyntheticProblem> problems;
  for (int seed = 1; seed <= kProblems; ++seed) {
    testing::SyntheticOptions options;
    options.num_points = num_points;
    options.outlier_ratio = 0.3;
    options.seed = seed;
    problems.push_back(testing::MakeSyntheticProblem(options));
  }
  return problems;
}

void RunSolver(benchmark::State& state, PoseSolver& solver) {
  const std::vector<testing::SyntheticProblem> problems = Problems(static_cast<int>(state.range(0)));
  int k = 0, failures = 0;
  double inliers = 0.0;
  for (auto _ : state) {
    const testing::SyntheticProblem& p = problems[k++ % kProblems];
    const PoseSolverResult result = solver.Solve(p.rig, p.correspondences);
    failures += !result.success;
    inliers += result.diagnostics.inliers;
    benchmark::DoNotOptimize(result);
  }
  state.counters["inliers"] = benchmark::Counter(inliers, benchmark::Counter::kAvgIterations);
  state.counters["failures"] = failures;
}

void BM_GaussNewtonRansac(benchmark::State& state) {
  GaussNewtonRansac solver;  // defaults: 200 samples, no early exit (libviso2)
  RunSolver(state, solver);
}

void BM_CeresRansac(benchmark::State& state) {
  CeresRansac solver;  // defaults: closed-form hypotheses, early exit, Ceres on the pose with the points fixed
  RunSolver(state, solver);
}

void BM_CeresRansacRefinePoints(benchmark::State& state) {
  CeresRansacOptions options;
  options.refine_points = true;
  CeresRansac solver(options);
  RunSolver(state, solver);
}

// One Refine() per frame on the K newest frames of a drive, poses perturbed as a frame-to-frame estimate would be.
// Arg 1: 0 = the built-in solver (the default), 1 = Ceres' SPARSE_SCHUR, 2 = Ceres' ITERATIVE_SCHUR, 3 = Ceres'
// DENSE_SCHUR.
void BM_SlidingWindowBA(benchmark::State& state) {
  const int window = static_cast<int>(state.range(0));
  const int solver = state.range(1);
  // 1100 points give ~500 observations a frame, about what a bucketed KITTI frontend tracks.
  const testing::SyntheticSequence sequence = testing::MakeSyntheticSequence(40, 1100, 0.5, 5);
  std::vector<std::vector<WindowFrame>> windows;
  for (int last = window - 1; last < 40; ++last) {
    std::vector<WindowFrame> frames;
    for (int k = last - window + 1; k <= last; ++k) {
      WindowFrame frame;
      frame.world_from_cam = sequence.world_from_cam[k];
      frame.world_from_cam.translation() += Eigen::Vector3d(0.01, -0.01, 0.02) * (k - (last - window + 1));
      frame.observations = sequence.observations[k];
      frames.push_back(std::move(frame));
    }
    windows.push_back(std::move(frames));
  }
  SlidingWindowOptions options;
  options.window_size = window;
  options.use_sparse_schur = solver == 1;
  options.use_iterative_schur = solver == 2;
  options.use_ceres = solver == 3;
  const SlidingWindowBA ba(options);
  size_t k = 0;
  double residuals = 0.0, points = 0.0;
  for (auto _ : state) {
    const SlidingWindowResult result = ba.Refine(sequence.rig, windows[k++ % windows.size()]);
    residuals += result.num_residuals;
    points += result.num_points;
    benchmark::DoNotOptimize(result);
  }
  state.counters["residuals"] = benchmark::Counter(residuals, benchmark::Counter::kAvgIterations);
  state.counters["points"] = benchmark::Counter(points, benchmark::Counter::kAvgIterations);
}

// As StereoOdometry runs it (issue 15): each window starts from the previous window's refined points
// (SlidingWindowOptions.warm_start) and the poses the previous refinement left, the newest pose perturbed as a
// frame-to-frame estimate would be; one iteration (warm_max_iterations). The initial points of every window are
// computed once, outside the timed loop, by running the chain of windows.
void BM_SlidingWindowBAWarm(benchmark::State& state) {
  const int window = static_cast<int>(state.range(0));
  const testing::SyntheticSequence sequence = testing::MakeSyntheticSequence(40, 1100, 0.5, 5);
  SlidingWindowOptions options;
  options.window_size = window;
  const SlidingWindowBA ba(options);
  std::vector<Eigen::Isometry3d> poses = sequence.world_from_cam;
  std::vector<std::vector<WindowFrame>> windows;
  std::vector<std::unordered_map<int64_t, Eigen::Vector3d>> initial_points;
  std::unordered_map<int64_t, Eigen::Vector3d> points;
  for (int last = 1; last < 40; ++last) {
    const int first = std::max(0, last - window + 1);
    poses[last] = poses[last - 1] * sequence.world_from_cam[last - 1].inverse() * sequence.world_from_cam[last] *
                  Eigen::Translation3d(0.01, -0.01, 0.02);
    std::vector<WindowFrame> frames;
    for (int k = first; k <= last; ++k) frames.push_back({poses[k], sequence.observations[k]});
    const SlidingWindowResult result = ba.Refine(sequence.rig, frames, &points);
    if (last >= window) {  // full windows after the first one only
      windows.push_back(frames);
      initial_points.push_back(points);
    }
    for (int k = first; k <= last; ++k) poses[k] = result.world_from_cam[k - first];
    points = result.point_in_world;
  }
  size_t k = 0;
  double residuals = 0.0, warm = 0.0;
  for (auto _ : state) {
    const size_t i = k++ % windows.size();
    const SlidingWindowResult result = ba.Refine(sequence.rig, windows[i], &initial_points[i]);
    residuals += result.num_residuals;
    warm += static_cast<double>(result.num_warm_points) / std::max(1, result.num_points);
    benchmark::DoNotOptimize(result);
  }
  state.counters["residuals"] = benchmark::Counter(residuals, benchmark::Counter::kAvgIterations);
  state.counters["warm_share"] = benchmark::Counter(warm, benchmark::Counter::kAvgIterations);
}

// The per-frame self-calibration of the disparity offset (solvers/disparity_offset.h) on the solver's inliers,
// started from the true pose as it is from the solver's.
void BM_DisparityOffset(benchmark::State& state) {
  std::vector<testing::SyntheticProblem> problems;
  for (int seed = 1; seed <= kProblems; ++seed) {
    testing::SyntheticOptions options;
    options.num_points = static_cast<int>(state.range(0));
    options.outlier_ratio = 0.0;
    options.seed = seed;
    problems.push_back(testing::MakeSyntheticProblem(options));
  }
  const DisparityOffsetOptions options;
  int k = 0, invalid = 0;
  for (auto _ : state) {
    const testing::SyntheticProblem& p = problems[k++ % kProblems];
    const DisparityOffsetEstimate estimate = EstimateDisparityOffset(p.rig, p.correspondences, {}, p.cur_from_prev, options);
    invalid += !estimate.valid;
    benchmark::DoNotOptimize(estimate);
  }
  state.counters["invalid"] = invalid;
}

BENCHMARK(BM_GaussNewtonRansac)->Arg(100)->Arg(300)->Arg(1000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_CeresRansac)->Arg(100)->Arg(300)->Arg(1000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_CeresRansacRefinePoints)->Arg(100)->Arg(300)->Arg(1000)->Unit(benchmark::kMillisecond);
// The cost curve against K (docs/results.md, "Speed"), and the three Schur solvers at K = 5 and 20.
BENCHMARK(BM_SlidingWindowBA)
    ->ArgsProduct({{2, 5, 10, 20}, {0}})
    ->Args({5, 1})
    ->Args({5, 2})
    ->Args({5, 3})
    ->Args({20, 1})
    ->Args({20, 2})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SlidingWindowBAWarm)->Arg(5)->Arg(10)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DisparityOffset)->Arg(100)->Arg(300)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace cforb

BENCHMARK_MAIN();
