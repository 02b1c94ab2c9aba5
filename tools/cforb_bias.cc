// cforb_bias: measures the frontend's depth bias against ground truth (docs/bias.md). For every pair of
// consecutive frames, the circular matches' previous stereo points are moved by the TRUE motion and compared with
// the current observations; the signed residuals are binned by disparity and image column, and the depth scale and
// disparity offset the data implies are fitted (cforb/eval/motion_bias.h).
//
//   cforb_bias --flagfile=configs/kitti.flags                      # KITTI 06 from ../shared/data
//   cforb_bias --dataset=synthetic --synth_frames=50               # must show no bias
//
// Takes cforb_run's dataset and frontend flags; the measurement itself is MeasureFrontendBias().
#include <iostream>
#include <string>

#include <gflags/gflags.h>

#include "cforb/eval/frontend_bias.h"
#include "cforb/io/error.h"
#include "tools/open_datasets.h"
#include "tools/run_config.h"
#include "tools/run_flags.h"
#include "tools/tool_main.h"

DEFINE_double(bias_outlier_px, cforb::MotionBiasOptions().outlier_px,
              "residuals above this (px) are counted as outliers and left out of the statistics");

DEFINE_int32(bias_first_frame, cforb::MotionBiasOptions().first_frame,
             "frames before this one are tracked but not measured (KITTI 06: 12, its ground truth is extrapolated "
             "before)");
DEFINE_int32(bias_columns, cforb::MotionBiasOptions().column_bins, "image columns of the binned tables");
DEFINE_int32(bias_rows, cforb::MotionBiasOptions().row_bins, "image rows of the rotation-influence grid");

namespace cforb::tools {
namespace {

int Run() {
  const RunConfig config = ConfigFromFlags();
  MotionBiasOptions options;
  options.outlier_px = FLAGS_bias_outlier_px;
  options.first_frame = FLAGS_bias_first_frame;
  options.column_bins = FLAGS_bias_columns;
  options.row_bins = FLAGS_bias_rows;
  auto require = [](bool ok, const std::string& flag, int value, const char* bound) {
    if (!ok) throw FlagError("--" + flag + " must be " + bound + ", got " + std::to_string(value));
  };
  require(FLAGS_bias_first_frame >= 0, "bias_first_frame", FLAGS_bias_first_frame, ">= 0");
  require(FLAGS_bias_columns >= 1, "bias_columns", FLAGS_bias_columns, ">= 1");
  require(FLAGS_bias_rows >= 1, "bias_rows", FLAGS_bias_rows, ">= 1");
  for (const auto& sequence : OpenSequences(config)) {
    std::cout << "## " << config.dataset << " " << sequence->Name() << "\n\n"
              << MeasureFrontendBias(*sequence, config.odometry.frontend, options, config.max_frames).Markdown()
              << "\n";
  }
  return 0;
}

}  // namespace
}  // namespace cforb::tools

int main(int argc, char** argv) {
  return cforb::tools::ToolMain(argc, argv,
                                "depth bias of the frontend against ground truth.\n"
                                "  cforb_bias --flagfile=configs/kitti.flags",
                                RunFlagGroups(), [] { return cforb::tools::Run(); });
}
