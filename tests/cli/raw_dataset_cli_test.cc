// cforb_run --dataset=euroc / --dataset=folder through the real tool: a tiny hand-made EuRoC folder runs and
// writes TUM rows with the dataset's timestamps; broken calibration, unpaired timestamps, a missing calibration
// file and bad flags stop the run with one "error:" line naming the file; a wrong-size frame mid-run costs that
// frame only.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tests/io/euroc_fixture.h"
#include "tests/testing/cli_runner.h"
#include "tests/testing/test_data.h"

namespace cforb::testing {
namespace {

namespace fs = std::filesystem;

void ExpectFatal(const ToolRun& run, const std::vector<std::string>& parts) {
  EXPECT_EQ(run.exit_code, 1) << run.err;
  std::vector<std::string> errors;
  for (const auto& line : run.ErrLines()) {
    if (Contains(line, "error")) errors.push_back(line);
  }
  ASSERT_EQ(errors.size(), 1u) << "stderr:\n" << run.err;
  for (const auto& part : parts) EXPECT_TRUE(Contains(errors[0], part)) << "'" << part << "' not in: " << errors[0];
  EXPECT_FALSE(Contains(run.err, "terminate called")) << run.err;
}

std::vector<std::string> ReadLines(const std::string& path) {
  std::vector<std::string> lines;
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

class RawDatasetCli : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_FALSE(ToolsDir().empty()) << "CFORB_TOOLS_DIR not set";
    dir_ = MakeTempDir("raw_cli");
    root_ = dir_ + "/MH_tiny";
    WriteTinyEuroc(root_, tiny_);
    out_ = dir_ + "/out";
  }

  ToolRun Run(const std::string& dataset, const std::string& root, std::vector<std::string> extra = {}) const {
    std::vector<std::string> args = {"--dataset=" + dataset, "--root=" + root, "--out=" + out_, "--plots=false",
                                     "--eval_lengths=1", "--eval_step=1"};
    args.insert(args.end(), extra.begin(), extra.end());
    return RunTool("cforb_run", args, dir_);
  }

  TinyEuroc tiny_;
  std::string dir_, root_, out_;
};

TEST_F(RawDatasetCli, TinyEurocRunsWithTheDatasetsTimestamps) {
  const ToolRun run = Run("euroc", root_);
  EXPECT_EQ(run.exit_code, 0) << run.err;
  const std::vector<std::string> tum = ReadLines(out_ + "/MH_tiny_tum.txt");
  ASSERT_EQ(tum.size(), tiny_.left_ns.size());
  std::istringstream first(tum[3]);
  double t = 0.0;
  first >> t;
  EXPECT_NEAR(t, static_cast<double>(tiny_.left_ns[3]) * 1e-9, 1e-6) << tum[3];
}

TEST_F(RawDatasetCli, SensorYamlWithoutIntrinsicsStops) {
  const std::string path = root_ + "/mav0/cam1/sensor.yaml";
  std::string text = ReadWholeFile(path);
  text.erase(text.find("intrinsics:"), text.find('\n', text.find("intrinsics:")) - text.find("intrinsics:"));
  std::ofstream(path) << text;
  ExpectFatal(Run("euroc", root_), {"error: ", path, "missing key 'intrinsics'"});
}

TEST_F(RawDatasetCli, TimestampsThatNeverPairStop) {
  for (int64_t& t : tiny_.right_ns) t += 20000000;
  fs::remove_all(root_);
  WriteTinyEuroc(root_, tiny_);
  ExpectFatal(Run("euroc", root_), {root_ + "/mav0/cam1/data.csv", "no right timestamp pairs with a left one"});
}

TEST_F(RawDatasetCli, WrongSizeFrameMidRunIsSkippedAndMarkedLost) {
  const std::string path = root_ + "/mav0/cam0/data/" + std::to_string(tiny_.left_ns[4]) + ".png";
  WriteTinyImage(path, 32, 48, 0);
  const ToolRun run = Run("euroc", root_);
  EXPECT_EQ(run.exit_code, 0) << run.err;
  EXPECT_TRUE(Contains(run.err, "warning: MH_tiny frame 4 skipped, marked lost: " + path +
                                    ": image is 32x48, the calibration says 64x48"))
      << run.err;
  EXPECT_EQ(ReadLines(out_ + "/MH_tiny_tum.txt").size(), tiny_.left_ns.size());
}

TEST_F(RawDatasetCli, FolderWithoutCalibrationStops) {
  const std::string folder = dir_ + "/rig";
  fs::create_directories(folder + "/left");
  fs::create_directories(folder + "/right");
  ExpectFatal(Run("folder", folder), {folder, "no calibration file"});
  ExpectFatal(Run("folder", folder, {"--calibration=" + folder + "/nope.yaml"}),
              {folder + "/nope.yaml", "calibration file not found"});
}

TEST_F(RawDatasetCli, BadFlagsStop) {
  ExpectFatal(Run("euroc", ""), {"--root is required for --dataset=euroc"});
  ExpectFatal(Run("euroc", root_, {"--rectify_alpha=2"}), {"--rectify_alpha must be in [0, 1]"});
  ExpectFatal(Run("folder", root_, {"--folder_fps=0"}), {"--folder_fps must be > 0"});
}

}  // namespace
}  // namespace cforb::testing
