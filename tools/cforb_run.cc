// cforb_run: stereo visual odometry over dataset sequences, one result folder per run.
//
//   cforb_run                                   # the embedded default: synthetic street, 300 frames, evaluated
//   cforb_run --flagfile=configs/kitti.flags --out=results/kitti
//
// Per sequence NN: OUT/NN.txt (KITTI rows), OUT/NN_tum.txt, OUT/NN_frames.csv, and with ground truth
// OUT/NN_eval.{json,txt} and OUT/plots/; for the run OUT/summary.md and OUT/summary.json.
#include <signal.h>

#include <atomic>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <set>
#include <sstream>
#include <vector>

#include <gflags/gflags.h>
#include <glog/logging.h>

#include "tools/batch_runner.h"
#include "tools/open_datasets.h"
#include "tools/result_writers.h"
#include "tools/run_config.h"
#include "tools/run_flags.h"
#include "tools/tool_main.h"

DECLARE_bool(overwrite);
DECLARE_int32(resource_every);

namespace cforb::tools {
namespace {

// The signal (SIGINT, SIGTERM) that asked the run to stop; 0 while none has. Lock-free, so the handler may set it.
std::atomic<int> g_stop_signal{0};
static_assert(std::atomic<int>::is_always_lock_free);

void OnStopSignal(int signal) { g_stop_signal.store(signal); }

// SIGINT / SIGTERM finish the frame in hand and stop (rows are on disk row by row anyway); SA_RESETHAND makes a
// second one kill the run at once.
void InstallStopHandlers() {
  struct sigaction action {};
  action.sa_handler = OnStopSignal;
  action.sa_flags = SA_RESETHAND;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

std::string ErrCell(const EvalNumbers& eval, bool translation) {
  if (!eval.valid) return "n/a";
  return translation ? Fixed(eval.t_err_percent, 3) : Fixed(eval.r_err_deg_per_m, 4);
}

std::string SummaryMarkdown(const RunConfig& config, const std::vector<SequenceResult>& results,
                            const EvalNumbers& pooled) {
  std::ostringstream md;
  md << "| sequence | frames | t_err % | r_err deg/m | segments | lost | median ms/frame |\n";
  md << "|---|---:|---:|---:|---:|---:|---:|\n";
  int frames = 0;
  int lost = 0;
  std::vector<double> all_ms;
  for (const SequenceResult& r : results) {
    md << "| " << r.name << " | " << r.world_from_cam.size() << " | " << ErrCell(r.eval, true) << " | "
       << ErrCell(r.eval, false) << " | " << r.eval.segments << " | " << r.lost_frames << " | "
       << Fixed(r.median_ms_total, 1) << " |\n";
    frames += static_cast<int>(r.world_from_cam.size());
    lost += r.lost_frames;
    for (size_t i = 1; i < r.stats.size(); ++i) all_ms.push_back(r.stats[i].ms.total);
  }
  if (results.size() > 1) {
    md << "| pooled | " << frames << " | " << ErrCell(pooled, true) << " | " << ErrCell(pooled, false) << " | "
       << pooled.segments << " | " << lost << " | " << Fixed(Median(all_ms), 1) << " |\n";
  }
  md << "\ndataset " << config.dataset << ", solver " << config.label << ", lengths "
     << (config.eval_lengths.empty() ? std::string("100..800 (official)") : "custom") << ", step "
     << config.eval_step << "\n";
  for (const SequenceResult& r : results) {
    if (!r.eval.valid && !r.eval.note.empty()) md << "- " << r.name << ": " << r.eval.note << "\n";
  }
  return md.str();
}

std::string SummaryJson(const RunConfig& config, const std::vector<SequenceResult>& results,
                        const EvalNumbers& pooled) {
  auto eval_json = [](const EvalNumbers& e) {
    std::ostringstream j;
    if (!e.valid) return std::string("null");
    j << "{\"t_err_percent\": " << Fixed(e.t_err_percent, 6) << ", \"r_err_deg_per_m\": " << Fixed(e.r_err_deg_per_m, 8)
      << ", \"segments\": " << e.segments << "}";
    return j.str();
  };
  std::ostringstream json;
  json << "{\"dataset\": \"" << config.dataset << "\", \"solver\": \"" << SolverKindName(config.odometry.solver)
       << "\", \"window\": " << config.odometry.window_size << ", \"sequences\": [";
  for (size_t i = 0; i < results.size(); ++i) {
    const SequenceResult& r = results[i];
    json << (i ? ", " : "") << "{\"name\": \"" << r.name << "\", \"frames\": " << r.world_from_cam.size()
         << ", \"lost_frames\": " << r.lost_frames << ", \"median_ms_per_frame\": " << Fixed(r.median_ms_total, 3)
         << ", \"eval\": " << eval_json(r.eval) << "}";
  }
  json << "], \"pooled\": " << eval_json(pooled) << "}\n";
  return json.str();
}

// The shared run flags a sequence's rows depend on, one "name=value" line each, for the completion marker: the
// output, evaluation and scheduling flags are left out (evaluation is redone on every run anyway).
std::string RowSettings() {
  static const std::set<std::string> kNotRowFlags = {"out",     "jobs",         "overwrite", "resource_every",
                                                     "plots",   "eval_lengths", "eval_step"};
  std::vector<gflags::CommandLineFlagInfo> flags;
  gflags::GetAllFlags(&flags);
  std::string text;
  for (const gflags::CommandLineFlagInfo& flag : flags) {
    const std::string suffix = "run_flags.cc";
    const bool shared = flag.filename.size() >= suffix.size() &&
                        flag.filename.compare(flag.filename.size() - suffix.size(), suffix.size(), suffix) == 0;
    if (shared && kNotRowFlags.count(flag.name) == 0) text += flag.name + "=" + flag.current_value + "\n";
  }
  return text;
}

int Run() {
  const RunConfig config = ConfigFromFlags();
  if (FLAGS_resource_every < 0) {
    throw FlagError("--resource_every must be >= 0, got " + std::to_string(FLAGS_resource_every));
  }
  EnsureWritableDir(config.out);
  const auto sequences = OpenSequences(config);
  BatchOptions options;
  options.resume = !FLAGS_overwrite;
  options.config_text = RowSettings();
  options.resource_every = FLAGS_resource_every;
  options.stop_signal = &g_stop_signal;
  // Installed only now: a signal during the synthetic render (into a private folder) simply ends the process.
  InstallStopHandlers();
  std::vector<SequenceResult> results;
  try {
    results = RunSequences(config, sequences, config.out, options);
  } catch (const RunInterrupted& e) {
    const int signal = g_stop_signal.load();
    std::fprintf(stderr, "stopped by %s: %s; finished sequences are kept (%s.done), rerun to complete the rest\n",
                 signal == SIGINT ? "SIGINT" : "SIGTERM", e.what(), "NN");
    return 128 + signal;
  }
  const EvalNumbers pooled = PooledEval(config, results, config.out);
  const std::string summary = SummaryMarkdown(config, results, pooled);
  WriteTextFile(config.out + "/summary.md", summary);
  WriteTextFile(config.out + "/summary.json", SummaryJson(config, results, pooled));
  std::cout << summary << "results in " << config.out << "/\n";
  return 0;
}

}  // namespace
}  // namespace cforb::tools

int main(int argc, char** argv) {
  return cforb::tools::ToolMain(argc, argv,
                                "stereo visual odometry over dataset sequences.\n"
                                "  cforb_run                                  synthetic street default (rendered "
                                "once, then cached)\n"
                                "  cforb_run --flagfile=configs/kitti.flags   KITTI 06 from ../shared/data",
                                RunFlagGroups(), [] { return cforb::tools::Run(); });
}
