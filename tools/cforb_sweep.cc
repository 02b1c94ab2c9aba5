// cforb_sweep: a grid of cforb_run flag values over one or more datasets, run here or by a batch engine, pooled.
//
//   cforb_sweep --grid="huber_px=0.5,1,2;window=0,5" --datasets=configs/synthetic.flags,configs/kitti.flags
//       --out=results/sweep --jobs=2                       # write the jobs, run them here, collect
//   cforb_sweep --action=jobs ... --out=results/sweep        # only write OUT/jobs.txt for Slurm / GNU parallel
//   cforb_sweep --action=collect --out=results/sweep        # pool the finished jobs of OUT/sweep.tsv
//
// Every configuration of the grid runs every sequence of every dataset flagfile as its own cforb_run, with its own
// complete flagfile OUT/flags/NNNN.flags (the dataset flagfile, then the cforb_run flags given to cforb_sweep, then
// the grid values: later ones win) and output folder OUT/runs/<config>/<dataset>_<sequence>/. OUT/jobs.txt holds
// one command line per job, OUT/sweep.tsv what each job is. The collection pools all segments of all sequences of
// a configuration (devkit pooling) into OUT/sweep.{csv,md}, writes OUT/sweep_sequences.csv and, with --plots,
// OUT/plots/<param>.png (the errors against each swept parameter).
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include <gflags/gflags.h>
#include <glog/logging.h>

#include "cforb/eval/kitti_metric.h"
#include "cforb/io/error.h"
#include "cforb/io/trajectory_io.h"
#include "tools/open_datasets.h"
#include "tools/result_writers.h"
#include "tools/run_config.h"
#include "tools/run_flags.h"
#include "tools/sweep_grid.h"
#include "tools/tool_main.h"

DEFINE_string(grid, "", "the swept cforb_run flags and their values, e.g. \"huber_px=0.5,1,2;window=0,5\"");
DEFINE_string(datasets, "",
              "comma-separated dataset flagfiles (e.g. configs/synthetic.flags,configs/kitti.flags), each with its "
              "--sequences; empty: the cforb_run flags given here are the one dataset");
DEFINE_string(action, "local",
              "local: write the jobs, run them here on --jobs processes, collect | jobs: only write OUT/jobs.txt "
              "| collect: pool the finished jobs listed in OUT/sweep.tsv");
DEFINE_string(cforb_run, "", "the cforb_run executable the jobs call (default: the one next to cforb_sweep)");

namespace fs = std::filesystem;

namespace cforb::tools {
namespace {

// Flags of cforb_sweep itself that a job must not inherit: it gets its own --out, --jobs=1 and one sequence.
const std::set<std::string> kSweepOwned = {"out", "jobs", "sequences"};

bool IsRunFlag(const gflags::CommandLineFlagInfo& info) {
  return info.filename.find("run_flags.cc") != std::string::npos;
}

// The cforb_run flags set away from their defaults (on the command line, by a flagfile or by SetCommandLineOption).
std::vector<std::pair<std::string, std::string>> SetRunFlags() {
  std::vector<gflags::CommandLineFlagInfo> all;
  gflags::GetAllFlags(&all);
  std::vector<std::pair<std::string, std::string>> set;
  for (const auto& info : all) {
    if (IsRunFlag(info) && !info.is_default) set.emplace_back(info.name, info.current_value);
  }
  return set;
}

void SetFlag(const std::string& name, const std::string& value, const std::string& where) {
  if (gflags::SetCommandLineOption(name.c_str(), value.c_str()).empty()) {
    throw FlagError(where + ": --" + name + "=" + value + " is not a valid value");
  }
}

std::string ShellQuote(const std::string& text) {
  std::string quoted = "'";
  for (char c : text) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}

std::string CforbRunPath() {
  if (!FLAGS_cforb_run.empty()) return fs::absolute(FLAGS_cforb_run).string();
  std::error_code error;
  const fs::path self = fs::read_symlink("/proc/self/exe", error);
  if (error) throw FlagError("--cforb_run is needed: cannot locate this executable (" + error.message() + ")");
  return (self.parent_path() / "cforb_run").string();
}

std::string JobName(size_t index) {
  char name[16];
  std::snprintf(name, sizeof(name), "%04zu", index);
  return name;
}

// Expands the grid over the datasets, writes every job's flagfile, OUT/sweep.tsv and OUT/jobs.txt.
std::vector<SweepJob> WriteJobs(const std::string& out) {
  const std::vector<SweepConfig> configs = ExpandGrid(ParseGrid(FLAGS_grid));
  for (const auto& [name, value] : configs.front().values) {
    gflags::CommandLineFlagInfo info;
    if (!gflags::GetCommandLineFlagInfo(name.c_str(), &info) || !IsRunFlag(info) || kSweepOwned.count(name)) {
      throw FlagError("--grid: --" + name + " is not a cforb_run flag that a sweep can vary");
    }
  }
  const std::vector<std::pair<std::string, std::string>> common = SetRunFlags();
  std::vector<std::string> datasets = SplitList(FLAGS_datasets);
  if (datasets.empty()) datasets.push_back("");
  const std::string tool = CforbRunPath();
  if (!fs::is_regular_file(tool)) ThrowInputError(tool, 0, "no cforb_run executable here (see --cforb_run)");

  std::vector<SweepJob> jobs;
  std::vector<std::string> flagfiles;  // the text of each job's flagfile
  for (const SweepConfig& config : configs) {
    for (const std::string& dataset : datasets) {
      gflags::FlagSaver dataset_saver;
      if (!dataset.empty()) {
        if (!fs::is_regular_file(dataset)) ThrowInputError(dataset, 0, "--datasets: no such flagfile");
        if (!gflags::ReadFromFlagsFile(dataset, "cforb_sweep", false)) {
          ThrowInputError(dataset, 0, "--datasets: bad flag in flagfile");
        }
        for (const auto& [name, value] : common) SetFlag(name, value, "the cforb_sweep command line");
      }
      const std::string dataset_name = dataset.empty() ? FLAGS_dataset : fs::path(dataset).stem().string();
      for (const auto& [name, value] : config.values) SetFlag(name, value, "--grid");
      // Jobs may run from another folder (a Slurm node's working directory): relative paths are resolved now.
      if (!FLAGS_root.empty()) SetFlag("root", fs::absolute(FLAGS_root).lexically_normal().string(), "--root");
      const RunConfig checked = ConfigFromFlags();  // a bad grid value fails here, before any job is written
      for (const std::string& sequence : checked.sequences) {
        gflags::FlagSaver sequence_saver;
        SweepJob job;
        job.config = config.name;
        job.dataset = dataset_name;
        job.sequence = sequence;
        job.values = config.values;
        job.out = (fs::path(out) / "runs" / config.name / (dataset_name + "_" + sequence)).string();
        job.flagfile = (fs::path(out) / "flags" / (JobName(jobs.size()) + ".flags")).string();
        SetFlag("sequences", sequence, "--sequences");
        SetFlag("out", job.out, "--out");
        SetFlag("jobs", "1", "--jobs");
        std::ostringstream text;
        text << "# cforb_sweep job " << jobs.size() << ": config " << config.name << ", dataset " << dataset_name
             << ", sequence " << sequence << "\n";
        for (const auto& [name, value] : SetRunFlags()) text << "--" << name << "=" << value << "\n";
        jobs.push_back(job);
        flagfiles.push_back(text.str());
      }
    }
  }
  EnsureWritableDir(out + "/flags");
  std::string lines;
  for (size_t i = 0; i < jobs.size(); ++i) {
    WriteTextFile(jobs[i].flagfile, flagfiles[i]);
    lines += ShellQuote(tool) + " --flagfile=" + ShellQuote(jobs[i].flagfile) + "\n";
  }
  WriteTextFile(out + "/sweep.tsv", FormatManifest(jobs));
  WriteTextFile(out + "/jobs.txt", lines);
  std::fprintf(stderr, "%zu jobs (%zu configurations) in %s/jobs.txt\n", jobs.size(), configs.size(), out.c_str());
  return jobs;
}

// Runs one job line through /bin/sh, stdout and stderr into `log`; returns the exit status (128+N for signal N).
int RunJobLine(const std::string& line, const std::string& log) {
  const std::string command = line + " >" + ShellQuote(log) + " 2>&1 </dev/null";
  const char* argv[] = {"/bin/sh", "-c", command.c_str(), nullptr};
  pid_t pid = 0;
  if (posix_spawn(&pid, "/bin/sh", nullptr, nullptr, const_cast<char* const*>(argv), environ) != 0) return 127;
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return 127;
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

// The job lines of OUT/jobs.txt on FLAGS_jobs processes at a time, as an engine would run them.
void RunJobsHere(const std::string& out, size_t count) {
  std::vector<std::string> lines;
  std::ifstream in(out + "/jobs.txt");
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  if (lines.size() != count) ThrowInputError(out + "/jobs.txt", 0, "does not list the jobs of sweep.tsv");
  EnsureWritableDir(out + "/logs");
  std::atomic<size_t> next{0};
  std::mutex mutex;
  std::vector<std::string> failures;
  auto worker = [&] {
    for (size_t i = next++; i < lines.size(); i = next++) {
      const std::string log = out + "/logs/" + JobName(i) + ".log";
      const int status = RunJobLine(lines[i], log);
      std::lock_guard<std::mutex> lock(mutex);
      if (status != 0) {
        failures.push_back("job " + std::to_string(i) + " exited " + std::to_string(status) + " (log " + log + ")");
      }
      std::fprintf(stderr, "job %zu/%zu %s\n", i + 1, lines.size(), status == 0 ? "done" : "FAILED");
    }
  };
  std::vector<std::thread> threads;
  const int workers = std::max(1, std::min<int>(FLAGS_jobs, static_cast<int>(lines.size())));
  for (int t = 0; t < workers; ++t) threads.emplace_back(worker);
  for (std::thread& t : threads) t.join();
  if (!failures.empty()) {
    std::sort(failures.begin(), failures.end());
    throw std::runtime_error(std::to_string(failures.size()) + " of " + std::to_string(lines.size()) +
                             " jobs failed, first: " + failures.front());
  }
}

// One finished job's evaluation: its flagfile gives the ground truth and the metric options, exactly as it ran.
SequenceEvaluation EvaluateJob(const SweepJob& job) {
  gflags::FlagSaver saver;
  if (!gflags::ReadFromFlagsFile(job.flagfile, "cforb_sweep", false)) {
    ThrowInputError(job.flagfile, 0, "cannot read the job's flagfile");
  }
  const RunConfig config = ConfigFromFlags();
  const auto sequences = OpenSequences(config);
  const StereoSequence& sequence = *sequences.front();
  std::optional<Trajectory> gt = sequence.GroundTruth();
  if (!gt) ThrowInputError(job.flagfile, 0, "sequence " + job.sequence + " has no ground truth to pool");
  const int frames = config.max_frames > 0 ? std::min(config.max_frames, sequence.NumFrames()) : sequence.NumFrames();
  if (static_cast<int>(gt->size()) > frames) gt->resize(frames);
  const std::string est_path = job.out + "/" + job.sequence + ".txt";
  if (!fs::is_regular_file(est_path)) ThrowInputError(est_path, 0, "missing: the job did not run");
  const Trajectory est = ReadKittiTrajectory(est_path);
  if (est.size() != gt->size()) {
    ThrowInputError(est_path, 0,
                    std::to_string(est.size()) + " poses for " + std::to_string(gt->size()) +
                        " frames: the job did not finish");
  }
  KittiMetricOptions options;
  if (!config.eval_lengths.empty()) options.lengths = config.eval_lengths;
  options.step = config.eval_step;
  return EvaluateSequence(job.dataset + "_" + job.sequence, *gt, est, options);
}

std::string Cell(double value, int digits) { return std::isfinite(value) ? Fixed(value, digits) : "nan"; }

// Per parameter, the pooled errors against its values, one line per combination of the other parameters.
void PlotParameters(const std::vector<PooledConfig>& pooled, const std::string& out) {
  if (pooled.empty()) return;
  const std::string plots = out + "/plots";
  EnsureWritableDir(plots);
  const size_t params = pooled.front().values.size();
  for (size_t p = 0; p < params; ++p) {
    const std::string name = pooled.front().values[p].first;
    std::vector<std::string> values;  // in grid order
    std::map<std::string, std::vector<const PooledConfig*>> groups;
    std::vector<std::string> group_order;
    for (const PooledConfig& c : pooled) {
      if (std::find(values.begin(), values.end(), c.values[p].second) == values.end()) {
        values.push_back(c.values[p].second);
      }
      std::string others;
      for (size_t q = 0; q < params; ++q) {
        if (q != p) others += (others.empty() ? "" : " ") + c.values[q].first + "=" + c.values[q].second;
      }
      if (!groups.count(others)) group_order.push_back(others);
      groups[others].push_back(&c);
    }
    std::ostringstream data;
    for (const std::string& group : group_order) {
      data << "# " << (group.empty() ? name : group) << "\n";
      for (const PooledConfig* c : groups[group]) {
        const size_t x = std::find(values.begin(), values.end(), c->values[p].second) - values.begin();
        data << x << ' ' << c->values[p].second << ' ' << Cell(c->t_err_percent, 6) << ' '
             << Cell(c->r_err_deg_per_m, 8) << "\n";
      }
      data << "\n\n";
    }
    const std::string dat = plots + "/" + name + ".dat";
    WriteTextFile(dat, data.str());
    std::ostringstream gp;
    gp << "set terminal pngcairo size 1000,450\nset output '" << plots << "/" << name << ".png'\n"
       << "set multiplot layout 1,2 title 'pooled error against " << name << "' noenhanced\nset grid\n"
       << "set key top left noenhanced\nset xlabel '" << name << "' noenhanced\nset offsets 0.2,0.2,0,0\n";
    for (const auto& [column, label] : {std::pair<int, std::string>{3, "t_err [%]"}, {4, "r_err [deg/m]"}}) {
      gp << "set ylabel '" << label << "' noenhanced\nplot ";
      for (size_t g = 0; g < group_order.size(); ++g) {
        gp << (g ? ", " : "") << "'" << dat << "' index " << g << " using 1:" << column
           << ":xtic(2) with linespoints lw 2 title '" << (group_order[g].empty() ? name : group_order[g]) << "'";
      }
      gp << "\n";
    }
    gp << "unset multiplot\n";
    const std::string script = plots + "/" + name + ".gp";
    WriteTextFile(script, gp.str());
    if (std::system(("gnuplot '" + script + "' > /dev/null 2>&1").c_str()) != 0) {
      std::fprintf(stderr, "warning: gnuplot failed on %s (is gnuplot installed?); plot skipped\n", script.c_str());
    }
  }
}

void Collect(const std::string& out, bool plots) {
  const std::string manifest = out + "/sweep.tsv";
  std::ifstream in(manifest);
  if (!in) ThrowInputError(manifest, 0, "cannot read the sweep manifest (run --action=jobs first)");
  std::stringstream text;
  text << in.rdbuf();
  const std::vector<SweepJob> jobs = ParseManifest(text.str(), manifest);
  std::vector<SequenceEvaluation> evaluations;
  std::ostringstream per_sequence;
  per_sequence << "config,dataset,sequence,poses,segments,t_err_percent,r_err_deg_per_m\n";
  for (const SweepJob& job : jobs) {
    evaluations.push_back(EvaluateJob(job));
    const KittiEvaluation alone = PoolEvaluations({evaluations.back()});
    per_sequence << job.config << ',' << job.dataset << ',' << job.sequence << ',' << evaluations.back().num_poses
                 << ',' << alone.segments << ',' << Cell(alone.t_err_percent, 6) << ','
                 << Cell(alone.r_err_deg_per_m, 8) << '\n';
  }
  const std::vector<PooledConfig> pooled = PoolByConfig(jobs, evaluations);
  WriteTextFile(out + "/sweep.csv", SweepCsv(pooled));
  WriteTextFile(out + "/sweep_sequences.csv", per_sequence.str());
  const std::string table = SweepMarkdown(pooled);
  WriteTextFile(out + "/sweep.md", table);
  if (plots) PlotParameters(pooled, out);
  std::cout << table << "pooled over " << jobs.size() << " jobs; results in " << out << "/\n";
}

int Run() {
  if (FLAGS_action != "local" && FLAGS_action != "jobs" && FLAGS_action != "collect") {
    throw FlagError("--action must be local, jobs or collect, got '" + FLAGS_action + "'");
  }
  if (FLAGS_jobs < 1) throw FlagError("--jobs must be >= 1, got " + std::to_string(FLAGS_jobs));
  const std::string out = fs::absolute(FLAGS_out).lexically_normal().string();
  const bool plots = FLAGS_plots;
  if (FLAGS_action != "collect") {
    const std::vector<SweepJob> jobs = WriteJobs(out);
    if (FLAGS_action == "jobs") {
      std::cout << out << "/jobs.txt\n";
      return 0;
    }
    RunJobsHere(out, jobs.size());
  }
  Collect(out, plots);
  return 0;
}

}  // namespace
}  // namespace cforb::tools

int main(int argc, char** argv) {
  return cforb::tools::ToolMain(argc, argv,
                                "a grid of cforb_run flag values, run here or as a job list, pooled.\n"
                                "  cforb_sweep --grid=\"huber_px=0.5,1,2;window=0,5\" "
                                "--datasets=configs/synthetic.flags,configs/kitti.flags --jobs=2 --out=results/sweep",
                                RunFlagGroups(), [] { return cforb::tools::Run(); });
}
