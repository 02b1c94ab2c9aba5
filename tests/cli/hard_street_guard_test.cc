// The CI guard of issue 9: the 1,000-frame hard synthetic street (configs/synthetic_hard.flags: the right image
// rendered 0.5 px off its calibration, as KITTI's pairs are, and twice the noise) through cforb_run with the
// official 100-800 m lengths. Without the disparity-offset self-calibration it overestimates the path; with it,
// it must stay as accurate as the clean street. Renders into its own cache folder (about a minute), so it is
// labelled slow and left out of the sanitizer pass.
#include <string>

#include <gtest/gtest.h>

#include "tests/testing/cli_runner.h"
#include "tests/testing/test_data.h"

namespace cforb::testing {
namespace {

double JsonNumber(const std::string& json, const std::string& key) {
  const size_t at = json.find("\"" + key + "\": ");
  if (at == std::string::npos) return -1.0;
  return std::stod(json.substr(at + key.size() + 4));
}

TEST(HardStreetGuard, OfficialLengthsStayAccurate) {
  const std::string dir = MakeTempDir("hard_street");
  const std::string configs = CFORB_CONFIGS_DIR;
  const ToolRun run = RunTool("cforb_run",
                              {"--flagfile=" + configs + "/synthetic_hard.flags", "--flagfile=" + configs + "/ceres.flags",
                               "--root=" + dir + "/cache",
                               "--plots=false", "--out=" + dir + "/out"},
                              dir, 900);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const std::string summary = ReadWholeFile(dir + "/out/summary.json");
  const double t_err = JsonNumber(summary, "t_err_percent");
  const double r_err = JsonNumber(summary, "r_err_deg_per_m");
  std::printf("[hard_street] t_err %.3f %%  r_err %.5f deg/m\n", t_err, r_err);
  // Measured 0.139 % / 0.0007 deg/m (docs/results.md, 2026-12-15; 0.170 % / 0.0008 with the capped detector,
  // docs/bias.md); with --disparity_offset=0 the same run gave 2.253 % / 0.0048 deg/m.
  EXPECT_GT(t_err, 0.0);
  EXPECT_LT(t_err, 0.25);
  EXPECT_LT(r_err, 0.0015);
  EXPECT_NE(summary.find("\"segments\": 369"), std::string::npos) << summary;
}

}  // namespace
}  // namespace cforb::testing
