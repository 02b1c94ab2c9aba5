// cforb_eval: the KITTI odometry devkit metric (plus ATE and end drift) of estimated trajectories.
//   cforb_eval --gt=GT.txt --est=EST.txt [--lengths=5,10,20 --step=1] [--json] [--plot_dir=DIR]
//   cforb_eval --gt_dir=DIR --est_dir=DIR --sequences=00,06 [...]   (files NN.txt, errors pooled)
// Bad input: one line "error: file:line: problem" on stderr and exit code 1.
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include <gflags/gflags.h>

#include "cforb/eval/kitti_metric.h"
#include "cforb/eval/plots.h"
#include "cforb/eval/report.h"
#include "cforb/io/error.h"
#include "tools/tool_main.h"

DEFINE_string(gt, "", "ground-truth trajectory, KITTI rows (one pair mode)");
DEFINE_string(est, "", "estimated trajectory, KITTI rows (one pair mode)");
DEFINE_string(gt_dir, "", "folder of ground-truth NN.txt files (folder mode)");
DEFINE_string(est_dir, "", "folder of estimated NN.txt files (folder mode)");
DEFINE_string(sequences, "", "comma-separated sequence names for folder mode, e.g. 00,06");
DEFINE_string(lengths, "100,200,300,400,500,600,700,800", "segment lengths in metres (devkit: 100..800)");
DEFINE_int32(step, 10, "a segment starts every STEP frames (devkit: 10)");
DEFINE_bool(json, false, "print one JSON object instead of the table");
DEFINE_string(plot_dir, "", "if set, write gnuplot PNG plots into this folder");

namespace {

std::vector<std::string> SplitNames(const std::string& text) {
  std::vector<std::string> names;
  size_t begin = 0;
  while (begin <= text.size()) {
    const size_t end = std::min(text.find(',', begin), text.size());
    const std::string name = text.substr(begin, end - begin);
    if (name.empty() || name.find('/') != std::string::npos) {
      throw std::invalid_argument("--sequences must be a comma-separated list of names, got '" + text + "'");
    }
    names.push_back(name);
    begin = end + 1;
  }
  return names;
}

cforb::KittiEvaluation Evaluate(const cforb::KittiMetricOptions& options) {
  const bool pair_mode = !FLAGS_gt.empty() || !FLAGS_est.empty();
  const bool folder_mode = !FLAGS_gt_dir.empty() || !FLAGS_est_dir.empty() || !FLAGS_sequences.empty();
  if (pair_mode == folder_mode) {
    throw std::invalid_argument("give either --gt and --est, or --gt_dir, --est_dir and --sequences");
  }
  std::vector<cforb::SequenceEvaluation> sequences;
  if (pair_mode) {
    if (FLAGS_gt.empty() || FLAGS_est.empty()) throw std::invalid_argument("--gt and --est are both required");
    const std::string name = std::filesystem::path(FLAGS_est).stem().string();
    sequences.push_back(cforb::EvaluateKittiFiles(name, FLAGS_gt, FLAGS_est, options));
  } else {
    if (FLAGS_gt_dir.empty() || FLAGS_est_dir.empty() || FLAGS_sequences.empty()) {
      throw std::invalid_argument("--gt_dir, --est_dir and --sequences are all required in folder mode");
    }
    for (const std::string& name : SplitNames(FLAGS_sequences)) {
      sequences.push_back(cforb::EvaluateKittiFiles(name, FLAGS_gt_dir + "/" + name + ".txt",
                                                    FLAGS_est_dir + "/" + name + ".txt", options));
    }
  }
  return cforb::PoolEvaluations(std::move(sequences));
}

int Run() {
  cforb::KittiMetricOptions options;
  options.lengths = cforb::ParseLengthList(FLAGS_lengths);
  options.step = FLAGS_step;
  if (FLAGS_step < 1) throw std::invalid_argument("--step must be >= 1, got " + std::to_string(FLAGS_step));
  options.Check();

  const cforb::KittiEvaluation evaluation = Evaluate(options);
  if (evaluation.segments == 0) {
    std::fprintf(stderr, "note: no segment of the given lengths fits the ground truth; t_err/r_err undefined "
                         "(use shorter --lengths)\n");
  }
  if (FLAGS_json) {
    std::printf("%s\n", cforb::FormatEvaluationJson(evaluation).c_str());
  } else {
    std::printf("%s", cforb::FormatEvaluationTable(evaluation).c_str());
  }
  std::fflush(stdout);  // the numbers are out even if the plot folder then turns out unwritable
  if (!FLAGS_plot_dir.empty()) {
    const cforb::PlotResult plots = cforb::WriteEvaluationPlots(evaluation, FLAGS_plot_dir);
    if (!plots.plotted) std::fprintf(stderr, "%s\n", plots.message.c_str());
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return cforb::tools::ToolMain(argc, argv,
                                "cforb_eval --gt=GT.txt --est=EST.txt | --gt_dir=DIR --est_dir=DIR --sequences=00,06",
                                [] { return Run(); });
}
