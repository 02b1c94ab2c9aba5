// cforb_sweep's bad input: one "error: ..." line naming the flag or the file, exit 1, before any job runs; and a
// collection over a job that did not finish names its pose file. The sweep itself, run here, on Slurm and under
// GNU parallel, is tests/cluster/cluster_sweep_test.sh.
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

class SweepCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_FALSE(ToolsDir().empty()) << "CFORB_TOOLS_DIR not set";
    dir_ = MakeTempDir("sweep_cli");
  }
  std::string dir_;
};

TEST_F(SweepCliTest, BadFlagsGiveOneErrorLineAndNoJobs) {
  struct Case {
    std::vector<std::string> args;
    std::string names;
  };
  const std::vector<Case> cases = {
      {{"--grid=huber_px"}, "--grid"},
      {{"--grid=no_such_flag=1,2"}, "--no_such_flag"},
      {{"--grid=out=a,b"}, "--out"},
      {{"--grid=window=0,1"}, "--window"},  // ConfigFromFlags rejects a 1-frame window
      {{"--grid=huber_px=one"}, "--huber_px"},
      {{"--grid=huber_px=1", "--action=run"}, "--action"},
      {{"--grid=huber_px=1", "--datasets=" + dir_ + "/missing.flags"}, dir_ + "/missing.flags"},
      {{"--grid=huber_px=1", "--cforb_run=" + dir_ + "/nope"}, dir_ + "/nope"},
      {{"--action=collect", "--out=" + dir_ + "/empty"}, dir_ + "/empty/sweep.tsv"},
  };
  for (const Case& c : cases) {
    std::vector<std::string> args = c.args;
    if (c.args.front().rfind("--action=collect", 0) != 0) args.push_back("--out=" + dir_ + "/out");
    ExpectOneErrorLine(RunTool("cforb_sweep", args, dir_), c.names, c.args.front());
    EXPECT_FALSE(fs::exists(dir_ + "/out/jobs.txt")) << c.args.front();
  }
}

// A job list written with --action=jobs, one job's poses cut short as by a task killed mid-sequence: the
// collection fails on that file and writes no table.
TEST_F(SweepCliTest, CollectNamesTheUnfinishedJob) {
  CFORB_DATA_ROOT_OR_SKIP(data);
  const std::string flags = dir_ + "/kitti.flags";
  WriteFile(flags, "--dataset=kitti\n--root=" + data + "/kitti\n--sequences=06\n--max_frames=4\n"
                   "--eval_lengths=1,2\n--eval_step=1\n");
  const std::string out = dir_ + "/sweep";
  const ToolRun jobs = RunTool("cforb_sweep", {"--grid=huber_px=1,2", "--datasets=" + flags, "--action=jobs",
                                               "--plots=false", "--out=" + out},
                               dir_);
  ASSERT_EQ(jobs.exit_code, 0) << jobs.err;
  ASSERT_EQ(ReadLines(out + "/jobs.txt").size(), 2u);
  const auto flagfile = ReadLines(out + "/flags/0000.flags");
  EXPECT_NE(std::find(flagfile.begin(), flagfile.end(), "--huber_px=1"), flagfile.end());
  EXPECT_NE(std::find(flagfile.begin(), flagfile.end(), "--out=" + out + "/runs/huber_px-1/kitti_06"),
            flagfile.end());
  // Three of four poses, as a killed task leaves them (the identity rows are valid KITTI rows).
  for (const std::string config : {"huber_px-1", "huber_px-2"}) {
    const std::string run = out + "/runs/" + config + "/kitti_06";
    fs::create_directories(run);
    std::string rows;
    for (int i = 0; i < (config == "huber_px-1" ? 4 : 3); ++i) rows += "1 0 0 0 0 1 0 0 0 0 1 0\n";
    WriteFile(run + "/06.txt", rows);
  }
  const ToolRun collect = RunTool("cforb_sweep", {"--action=collect", "--out=" + out}, dir_);
  ExpectOneErrorLine(collect, out + "/runs/huber_px-2/kitti_06/06.txt", "collect");
  EXPECT_TRUE(Contains(collect.err, "3 poses for 4 frames")) << collect.err;
  EXPECT_FALSE(fs::exists(out + "/sweep.csv"));
}

}  // namespace
}  // namespace cforb::testing
