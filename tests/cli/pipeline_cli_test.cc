// cforb_run and cforb_compare end to end on a tiny synthetic street sequence (rendered by cforb_run into a
// temporary cache): output files, row counts, the identity first pose, the CSV columns, the summary and the
// evaluation; and the exit code plus the single "error: ..." line for bad flag values.
#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tests/testing/cli_runner.h"
#include "tests/testing/test_data.h"

namespace cforb::testing {
namespace {

namespace fs = std::filesystem;

constexpr int kFrames = 8;

// The flags of a tiny synthetic run into `out`, with the render cached in `cache`.
std::vector<std::string> TinyRun(const std::string& cache, const std::string& out) {
  return {"--dataset=synthetic", "--root=" + cache, "--synth_frames=" + std::to_string(kFrames),
          "--out=" + out,        "--plots=false",   "--eval_lengths=1,2,4",
          "--eval_step=1"};
}

std::vector<std::string> Split(const std::string& line, char separator) {
  std::vector<std::string> items;
  std::string item;
  for (char c : line) {
    if (c == separator) {
      items.push_back(item);
      item.clear();
    } else {
      item += c;
    }
  }
  items.push_back(item);
  return items;
}

class PipelineCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_FALSE(ToolsDir().empty()) << "CFORB_TOOLS_DIR not set";
    dir_ = MakeTempDir("pipeline_cli");
    cache_ = dir_ + "/cache";
  }
  std::string dir_;
  std::string cache_;
};

TEST_F(PipelineCliTest, RunWritesEveryFileWithOneRowPerFrame) {
  const std::string out = dir_ + "/run";
  const ToolRun run = RunTool("cforb_run", TinyRun(cache_, out), dir_);
  ASSERT_EQ(run.exit_code, 0) << run.err;

  const auto kitti = ReadLines(out + "/00.txt");
  ASSERT_EQ(static_cast<int>(kitti.size()), kFrames);
  EXPECT_EQ(kitti[0], "1 0 0 0 0 1 0 0 0 0 1 0");
  for (const auto& row : kitti) EXPECT_EQ(Split(row, ' ').size(), 12u) << row;
  const auto tum = ReadLines(out + "/00_tum.txt");
  ASSERT_EQ(static_cast<int>(tum.size()), kFrames);
  for (const auto& row : tum) EXPECT_EQ(Split(row, ' ').size(), 8u) << row;

  const auto csv = ReadLines(out + "/00_frames.csv");
  ASSERT_EQ(static_cast<int>(csv.size()), kFrames + 1);
  const auto header = Split(csv[0], ',');
  for (const std::string column : {"frame", "keypoints_left", "keypoints_right", "stereo_matches", "circular_matches",
                                   "inliers", "lost", "ms_total", "ms_detect", "ms_solver"}) {
    EXPECT_NE(std::find(header.begin(), header.end(), column), header.end()) << column;
  }
  const size_t lost_column = std::find(header.begin(), header.end(), "lost") - header.begin();
  for (int i = 1; i <= kFrames; ++i) {
    const auto cells = Split(csv[i], ',');
    ASSERT_EQ(cells.size(), header.size()) << csv[i];
    EXPECT_EQ(cells[0], std::to_string(i - 1));
    EXPECT_EQ(cells[lost_column], "0") << "frame " << i - 1 << " lost: " << csv[i];
  }

  EXPECT_TRUE(fs::exists(out + "/summary.md"));
  EXPECT_TRUE(Contains(ReadWholeFile(out + "/summary.json"), "\"t_err_percent\""));
  EXPECT_TRUE(Contains(ReadWholeFile(out + "/00_eval.json"), "\"t_err_percent\""));
  EXPECT_TRUE(fs::exists(out + "/00_eval.txt"));
  EXPECT_TRUE(Contains(run.out, "| 00 | 8 |")) << run.out;

  // The render is cached: a second run reuses it and gives the same poses.
  const std::string again = dir_ + "/again";
  const ToolRun second = RunTool("cforb_run", TinyRun(cache_, again), dir_);
  ASSERT_EQ(second.exit_code, 0) << second.err;
  EXPECT_EQ(ReadWholeFile(out + "/00.txt"), ReadWholeFile(again + "/00.txt"));
  int cached = 0;
  for (const auto& entry : fs::directory_iterator(cache_)) cached += entry.is_directory() ? 1 : 0;
  EXPECT_EQ(cached, 1);
}

TEST_F(PipelineCliTest, BadFlagValuesGiveOneErrorLineAndExitOne) {
  const std::string out = dir_ + "/bad";
  fs::create_directories(dir_);
  WriteFile(dir_ + "/a_file", "not a folder");
  struct Case {
    std::vector<std::string> args;
    std::string names;  // the error line must mention this
  };
  const std::vector<Case> cases = {
      {{"--solver=foo"}, "--solver"},
      {{"--window=-1"}, "--window"},
      {{"--window=1"}, "--window"},
      {{"--jobs=0"}, "--jobs"},
      {{"--dataset=nope"}, "--dataset"},
      {{"--camera=infrared"}, "--camera"},
      {{"--detector=sift"}, "--detector"},
      {{"--dataset=tsukuba", "--root=" + dir_, "--tsukuba_fps=-30"}, "--tsukuba_fps"},
      {{"--dataset=kitti", "--root=" + dir_ + "/missing", "--sequences=06"}, dir_ + "/missing"},
      {{"--out=" + dir_ + "/a_file/sub"}, dir_ + "/a_file/sub"},
  };
  for (const Case& c : cases) {
    std::vector<std::string> args = c.args;
    bool has_out = false;
    for (const auto& a : args) has_out = has_out || a.rfind("--out=", 0) == 0;
    if (!has_out) args.push_back("--out=" + out);
    ExpectOneErrorLine(RunTool("cforb_run", args, dir_, 60), c.names, c.args[0]);
  }
}

// cforb_bias on the tiny street: the frames before --bias_first_frame are tracked but not measured, the motion
// influence gives its translation, and its rotation comes as one grid per axis of --bias_rows x --bias_columns cells.
TEST_F(PipelineCliTest, BiasPrintsTheMotionInfluenceGrid) {
  std::vector<std::string> args = TinyRun(cache_, dir_ + "/bias");
  for (const char* flag : {"--bias_first_frame=3", "--bias_rows=2", "--bias_columns=3"}) args.push_back(flag);
  const ToolRun run = RunTool("cforb_bias", args, dir_);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_TRUE(Contains(run.out, "5 frame pairs")) << run.out;  // frames 3-7 against their previous frame
  EXPECT_TRUE(Contains(run.out, "| 3 of 3 |")) << run.out;
  EXPECT_TRUE(Contains(run.out, "mdeg per frame pair; translation x, y, z ")) << run.out;
  for (const char* axis : {"| pitch | 1 of 3 | 2 of 3 | 3 of 3 |", "| yaw |", "| roll |"}) {
    EXPECT_TRUE(Contains(run.out, axis)) << axis << "\n" << run.out;
  }
  EXPECT_TRUE(Contains(run.out, "| row 2 of 2 |")) << run.out;
  EXPECT_FALSE(Contains(run.out, "| row 3 of")) << run.out;

  for (const std::string bad : {"--bias_rows=0", "--bias_columns=0", "--bias_first_frame=-1"}) {
    ExpectOneErrorLine(RunTool("cforb_bias", {bad, "--synth_frames=3", "--root=" + cache_}, dir_, 60),
                       bad.substr(0, bad.find('=')), bad);
  }
}

// The Tsukuba round trip through the tools: cforb_synth writes the indoor world's 10 Hz next to the sequence
// (frame_rate.txt), cforb_run reads it back as the frame times; --tsukuba_fps overrides it.
TEST_F(PipelineCliTest, TsukubaLayoutKeepsTheSyntheticFrameRate) {
  const std::string root = dir_ + "/tsukuba";
  const ToolRun synth =
      RunTool("cforb_synth", {"--preset=indoor", "--layout=tsukuba", "--frames=4", "--out=" + root}, dir_);
  ASSERT_EQ(synth.exit_code, 0) << synth.err;
  EXPECT_EQ(ReadWholeFile(root + "/frame_rate.txt"), "10\n");
  const auto first_column = [](const std::vector<std::string>& rows) {
    std::vector<std::string> stamps;
    for (const auto& row : rows) stamps.push_back(Split(row, ' ')[0]);
    return stamps;
  };
  const std::vector<std::string> run_args = {"--dataset=tsukuba", "--root=" + root, "--sequences=daylight",
                                             "--plots=false", "--eval_lengths=0.1", "--eval_step=1"};
  std::vector<std::string> args = run_args;
  args.push_back("--out=" + dir_ + "/run10");
  const ToolRun run = RunTool("cforb_run", args, dir_);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_EQ(first_column(ReadLines(dir_ + "/run10/daylight_tum.txt")),
            (std::vector<std::string>{"0", "0.10000000000000001", "0.20000000000000001", "0.29999999999999999"}));
  args = run_args;
  args.insert(args.end(), {"--out=" + dir_ + "/run30", "--tsukuba_fps=30"});
  const ToolRun forced = RunTool("cforb_run", args, dir_);
  ASSERT_EQ(forced.exit_code, 0) << forced.err;
  EXPECT_EQ(first_column(ReadLines(dir_ + "/run30/daylight_tum.txt"))[3], "0.10000000000000001");
}

TEST_F(PipelineCliTest, CompareWritesOneTableRowPerConfig) {
  WriteFile(dir_ + "/gn.flags", "# test config\n--solver=gn\n--window=0\n");
  WriteFile(dir_ + "/ceres_window.flags", "--solver=ceres\n--window=3\n");
  const std::string out = dir_ + "/compare";
  std::vector<std::string> args = TinyRun(cache_, out);
  args.push_back("--configs=" + dir_ + "/gn.flags," + dir_ + "/ceres_window.flags");
  const ToolRun run = RunTool("cforb_compare", args, dir_);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const std::string table = ReadWholeFile(out + "/compare.md");
  EXPECT_TRUE(Contains(table, "| gn | 00 |")) << table;
  EXPECT_TRUE(Contains(table, "| ceres_window | 00 |")) << table;
  EXPECT_EQ(static_cast<int>(ReadLines(out + "/gn/00.txt").size()), kFrames);
  EXPECT_EQ(static_cast<int>(ReadLines(out + "/ceres_window/00.txt").size()), kFrames);
  EXPECT_TRUE(fs::exists(out + "/plots/00_trajectories.gp"));

  ExpectOneErrorLine(RunTool("cforb_compare", {"--configs=" + dir_ + "/nope.flags", "--out=" + out}, dir_, 60),
                     "nope.flags", "--configs=nope.flags");
}

}  // namespace
}  // namespace cforb::testing
