#pragma once
// The devkit's gnuplot PNG plots of a KittiEvaluation.
#include <string>
#include <vector>

#include "cforb/eval/kitti_metric.h"

namespace cforb {

struct PlotResult {
  bool plotted = false;             // false when gnuplot is missing or failed (the evaluation itself stands)
  std::string message;              // one line saying why plots were skipped, empty on success
  std::vector<std::string> images;  // PNG paths written
};

// Writes into `dir` (created if needed): <seq>_path.png (x-z plane, estimate against ground truth) per sequence,
// and <tag>_tl.png, <tag>_rl.png, <tag>_ts.png, <tag>_rs.png (t_err / r_err against segment length and speed) of the
// pooled errors, <tag> being the sequence name for one sequence and "all" otherwise. Like the devkit, a length or
// speed bin is plotted only with at least 3 segments. Data (.dat) and script (.gp) files stay next to the PNGs.
// Throws InputError naming `dir` when it cannot be created or written.
PlotResult WriteEvaluationPlots(const KittiEvaluation& evaluation, const std::string& dir);

}  // namespace cforb
