#pragma once
// Parameter sweeps as data (cforb_sweep): a grid of flag values expanded to named configurations, the job list
// (one cforb_run per dataset sequence and configuration, each with its own flagfile and output folder) kept as a
// tab-separated manifest, and the pooled table of the finished jobs. No gflags and no files read here beyond the
// manifest, so all of it is unit-tested (tests/cli/sweep_grid_test.cc).
#include <string>
#include <utility>
#include <vector>

#include "cforb/eval/kitti_metric.h"

namespace cforb::tools {

// One swept flag: --name takes each of `values` in turn.
struct SweepParameter {
  std::string name;  // a cforb_run flag without the dashes, e.g. huber_px
  std::vector<std::string> values;
};

// "huber_px=0.5,1,2;window=0,5" -> {huber_px: 0.5 1 2}, {window: 0 5}. Throws FlagError naming --grid for an empty
// grid, a missing '=', an empty name or value, a name that is not [a-z0-9_], a value with whitespace or quotes,
// and a parameter or a value given twice.
std::vector<SweepParameter> ParseGrid(const std::string& text);

// One point of the grid: its values in the grid's parameter order and a name usable as a folder.
struct SweepConfig {
  std::string name;  // "huber_px-0.5_window-0"
  std::vector<std::pair<std::string, std::string>> values;
};

// The cartesian product, the last parameter varying fastest. Throws FlagError when two points get the same
// folder name (values that differ only in characters replaced by '_').
std::vector<SweepConfig> ExpandGrid(const std::vector<SweepParameter>& grid);

// One cforb_run of the sweep. `dataset` is the stem of the dataset flagfile (e.g. kitti), `flagfile` the job's
// own complete flagfile and `out` its output folder (both absolute once written by cforb_sweep).
struct SweepJob {
  std::string config;
  std::string dataset;
  std::string sequence;
  std::string flagfile;
  std::string out;
  std::vector<std::pair<std::string, std::string>> values;  // the config's grid values
};

// The manifest OUT/sweep.tsv: a header "index config dataset sequence flagfile out <param>..." and one row per
// job, tab-separated. Jobs must share the same parameter names.
std::string FormatManifest(const std::vector<SweepJob>& jobs);
// Throws InputError naming `path` and the line for a bad header, a wrong column count or an empty manifest.
std::vector<SweepJob> ParseManifest(const std::string& text, const std::string& path);

// The pooled numbers of one configuration: every segment of every sequence of every dataset averaged together
// (devkit pooling), not an average of per-sequence errors.
struct PooledConfig {
  std::string config;
  std::vector<std::pair<std::string, std::string>> values;
  int sequences = 0;
  int segments = 0;
  double t_err_percent = 0.0;  // NaN without segments
  double r_err_deg_per_m = 0.0;
};

// `evaluations[i]` is the evaluation of `jobs[i]`; configurations keep their first appearance's order.
std::vector<PooledConfig> PoolByConfig(const std::vector<SweepJob>& jobs,
                                       const std::vector<SequenceEvaluation>& evaluations);

// sweep.csv: "config,<param>...,sequences,segments,t_err_percent,r_err_deg_per_m", errors with 6 / 8 decimals.
std::string SweepCsv(const std::vector<PooledConfig>& pooled);
// The same as a markdown table (3 / 4 decimals, as cforb_compare).
std::string SweepMarkdown(const std::vector<PooledConfig>& pooled);

}  // namespace cforb::tools
