// cforb_compare: several cforb_run configurations on the same sequences, one table and overlaid trajectories.
//
//   cforb_compare --flagfile=configs/kitti.flags
//       --configs=configs/gn.flags,configs/ceres.flags,configs/ceres_window.flags --figure2 --out=results/compare
//
// The flags on the command line (here configs/kitti.flags) are the base; each config flagfile is applied on top of
// them in turn (gflags' own flagfile reader, so a config is exactly what `cforb_run --flagfile=...` would see).
// Writes OUT/compare.md, OUT/<config>/ (every config's cforb_run outputs), OUT/plots/NN_trajectories.png and,
// with --figure2, the paper's figure 2 (inlier percentage per frame, ORB vs BRISK detectors): OUT/figure2.{png,md,csv}.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <map>
#include <sstream>

#include <gflags/gflags.h>
#include <glog/logging.h>

#include "cforb/io/error.h"
#include "cforb/io/trajectory_io.h"
#include "tools/batch_runner.h"
#include "tools/open_datasets.h"
#include "tools/result_writers.h"
#include "tools/run_config.h"
#include "tools/run_flags.h"
#include "tools/tool_main.h"

DEFINE_string(configs, "", "comma-separated cforb_run flagfiles, each applied on top of the command-line flags");
DEFINE_bool(figure2, false,
            "also run the base configuration with --detector=orb and --detector=brisk on the first sequence and "
            "plot the inlier percentage per frame (the paper's figure 2)");

namespace fs = std::filesystem;

namespace cforb::tools {
namespace {

struct ConfigRun {
  std::string name;  // the flagfile's stem, e.g. ceres_window
  RunConfig config;
  std::vector<SequenceResult> results;
  EvalNumbers pooled;
};

std::string Cell(const EvalNumbers& eval, bool translation) {
  if (!eval.valid) return "n/a";
  return translation ? Fixed(eval.t_err_percent, 3) : Fixed(eval.r_err_deg_per_m, 4);
}

// gnuplot is optional at run time: without it the tables are still written.
void RunGnuplot(const std::string& script_path) {
  const std::string command = "gnuplot '" + script_path + "' > /dev/null 2>&1";
  if (std::system(command.c_str()) != 0) {
    std::fprintf(stderr, "warning: gnuplot failed on %s (is gnuplot installed?); plot skipped\n", script_path.c_str());
  }
}

// Runs one configuration with the current flags; `out` replaces the config's own --out.
ConfigRun RunConfigNow(const std::string& name, const std::string& out) {
  ConfigRun run;
  run.name = name;
  run.config = ConfigFromFlags();
  run.config.label = name;
  run.config.out = out;
  const auto sequences = OpenSequences(run.config);
  run.results = RunSequences(run.config, sequences, out);
  run.pooled = PooledEval(run.config, run.results, out);
  // Ground truth next to the estimates, for the overlaid plots.
  for (const SequenceResult& r : run.results) {
    if (r.ground_truth) WriteKittiTrajectory(out + "/" + r.name + "_gt.txt", *r.ground_truth);
  }
  return run;
}

std::string CompareTable(const std::vector<ConfigRun>& runs) {
  std::ostringstream md;
  md << "| config | sequence | t_err % | r_err deg/m | segments | median ms/frame | lost frames |\n";
  md << "|---|---|---:|---:|---:|---:|---:|\n";
  for (const ConfigRun& run : runs) {
    std::vector<double> all_ms;
    int lost = 0;
    for (const SequenceResult& r : run.results) {
      md << "| " << run.name << " | " << r.name << " | " << Cell(r.eval, true) << " | " << Cell(r.eval, false)
         << " | " << r.eval.segments << " | " << Fixed(r.median_ms_total, 1) << " | " << r.lost_frames << " |\n";
      for (size_t i = 1; i < r.stats.size(); ++i) all_ms.push_back(r.stats[i].ms.total);
      lost += r.lost_frames;
    }
    if (run.results.size() > 1) {
      md << "| " << run.name << " | pooled | " << Cell(run.pooled, true) << " | " << Cell(run.pooled, false)
         << " | " << run.pooled.segments << " | " << Fixed(Median(all_ms), 1) << " | " << lost << " |\n";
    }
  }
  return md.str();
}

// One PNG per sequence: ground truth and every config in the x-z plane (KITTI rows: x is column 4, z column 12).
void PlotTrajectories(const std::vector<ConfigRun>& runs, const std::string& out) {
  if (runs.empty()) return;
  const std::string plots = out + "/plots";
  EnsureWritableDir(plots);
  for (size_t s = 0; s < runs.front().results.size(); ++s) {
    const std::string seq = runs.front().results[s].name;
    const std::string script = plots + "/" + seq + "_trajectories.gp";
    std::ostringstream gp;
    gp << "set terminal pngcairo size 900,700\nset output '" << plots << "/" << seq << "_trajectories.png'\n"
       << "set title 'sequence " << seq << "' noenhanced\nset xlabel 'x [m]'\nset ylabel 'z [m]'\n"
       << "set key outside bottom center horizontal noenhanced\nset grid\nplot ";
    bool first = true;
    const std::string gt = runs.front().config.out + "/" + seq + "_gt.txt";
    if (fs::exists(gt)) {
      gp << "'" << gt << "' using 4:12 with lines lw 3 lc rgb 'black' title 'ground truth'";
      first = false;
    }
    for (const ConfigRun& run : runs) {
      gp << (first ? "" : ", ") << "'" << run.config.out << "/" << seq << ".txt' using 4:12 with lines lw 2 title '"
         << run.name << "'";
      first = false;
    }
    gp << "\n";
    WriteTextFile(script, gp.str());
    RunGnuplot(script);
  }
}

double InlierPercent(const OdometryStats& s) {
  return s.frontend.circular_matches > 0 ? 100.0 * s.inliers / s.frontend.circular_matches : 0.0;
}

// The paper's figure 2: the percentage of circular matches that are inliers (Definition 1) per frame, for the ORB
// and the BRISK detector, everything else as in the base configuration.
std::string Figure2(const std::string& out) {
  std::map<std::string, ConfigRun> runs;
  for (const std::string detector : {"orb", "brisk"}) {
    gflags::FlagSaver saver;
    FLAGS_detector = detector;
    runs[detector] = RunConfigNow(detector, out + "/figure2/" + detector);
    runs[detector].results.resize(1);  // the figure is one sequence; the first configured one
  }
  const SequenceResult& orb = runs["orb"].results.front();
  const SequenceResult& brisk = runs["brisk"].results.front();
  const size_t frames = std::min(orb.stats.size(), brisk.stats.size());
  std::ostringstream csv;
  csv << "frame,orb_inlier_percent,brisk_inlier_percent,orb_inliers,brisk_inliers,orb_circular,brisk_circular\n";
  for (size_t i = 1; i < frames; ++i) {
    csv << i << ',' << Fixed(InlierPercent(orb.stats[i]), 3) << ',' << Fixed(InlierPercent(brisk.stats[i]), 3) << ','
        << orb.stats[i].inliers << ',' << brisk.stats[i].inliers << ',' << orb.stats[i].frontend.circular_matches
        << ',' << brisk.stats[i].frontend.circular_matches << '\n';
  }
  WriteTextFile(out + "/figure2.csv", csv.str());

  const std::string script = out + "/figure2.gp";
  std::ostringstream gp;
  gp << "set terminal pngcairo size 900,500\nset output '" << out << "/figure2.png'\n"
     << "set title 'inlier percentage per frame, sequence " << orb.name << "'\nset xlabel 'frame'\n"
     << "set ylabel 'inliers / circular matches [%]'\nset yrange [0:100]\nset key bottom right\nset grid\n"
     << "set datafile separator ','\n"
     << "plot '" << out << "/figure2.csv' using 1:2 every ::1 with linespoints lw 2 title 'ORB', '' using 1:3 "
     << "every ::1 with linespoints lw 2 title 'BRISK'\n";
  WriteTextFile(script, gp.str());
  RunGnuplot(script);

  std::ostringstream md;
  md << "| detector | mean inlier % | median inlier % | min inlier % | mean circular matches | mean inliers | "
        "t_err % | r_err deg/m | lost |\n|---|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const auto& [name, result] : {std::pair<std::string, const SequenceResult*>{"ORB", &orb}, {"BRISK", &brisk}}) {
    std::vector<double> percent;
    double circular = 0.0;
    double inliers = 0.0;
    for (size_t i = 1; i < result->stats.size(); ++i) {
      percent.push_back(InlierPercent(result->stats[i]));
      circular += result->stats[i].frontend.circular_matches;
      inliers += result->stats[i].inliers;
    }
    const double n = std::max<double>(1.0, static_cast<double>(percent.size()));
    double mean = 0.0;
    for (double p : percent) mean += p / n;
    md << "| " << name << " | " << Fixed(mean, 1) << " | " << Fixed(Median(percent), 1) << " | "
       << Fixed(percent.empty() ? 0.0 : *std::min_element(percent.begin(), percent.end()), 1) << " | "
       << Fixed(circular / n, 0) << " | " << Fixed(inliers / n, 0) << " | " << Cell(result->eval, true) << " | "
       << Cell(result->eval, false) << " | " << result->lost_frames << " |\n";
  }
  WriteTextFile(out + "/figure2.md", md.str());
  return md.str();
}

int Run(const char* argv0) {
  const std::vector<std::string> config_files = SplitList(FLAGS_configs);
  if (config_files.empty() && !FLAGS_figure2) {
    throw FlagError("--configs must list at least one flagfile (e.g. configs/gn.flags,configs/ceres.flags)");
  }
  const RunConfig base = ConfigFromFlags();  // checks the base flags before any work
  const std::string out = base.out;
  EnsureWritableDir(out);

  std::vector<ConfigRun> runs;
  for (const std::string& file : config_files) {
    if (!fs::is_regular_file(file)) ThrowInputError(file, 0, "--configs: no such flagfile");
    const std::string name = fs::path(file).stem().string();
    gflags::FlagSaver saver;  // every config starts from the base flags
    if (!gflags::ReadFromFlagsFile(file, argv0, false)) ThrowInputError(file, 0, "--configs: bad flag in flagfile");
    std::fprintf(stderr, "config %s\n", name.c_str());
    runs.push_back(RunConfigNow(name, out + "/" + name));
  }
  std::string report;
  if (!runs.empty()) {
    report = CompareTable(runs);
    WriteTextFile(out + "/compare.md", report);
    PlotTrajectories(runs, out);
  }
  if (FLAGS_figure2) {
    const std::string figure = Figure2(out);
    report += "\nfigure 2 (inliers / circular matches per frame, ORB vs BRISK):\n\n" + figure;
  }
  std::cout << report << "results in " << out << "/\n";
  return 0;
}

}  // namespace
}  // namespace cforb::tools

int main(int argc, char** argv) {
  const char* program = argv[0];
  return cforb::tools::ToolMain(argc, argv,
                                "runs several cforb_run configurations on the same sequences.\n"
                                "  cforb_compare --flagfile=configs/kitti.flags "
                                "--configs=configs/gn.flags,configs/ceres.flags --figure2",
                                RunFlagGroups(), [program] { return cforb::tools::Run(program); });
}
