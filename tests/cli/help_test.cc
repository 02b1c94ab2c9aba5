// --help and --helpshort of every tool (tools/tool_help.h): exit 0, the tool's own flags first in titled groups
// with their defaults, no glog flag before the closing pointer to --helpfull, and --helpfull still gflags' full
// list.
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tests/testing/cli_runner.h"
#include "tests/testing/test_data.h"

namespace cforb::testing {
namespace {

constexpr char kHelpfullLine[] = "Logging (glog) and gflags' own flags: --helpfull";

size_t Find(const std::string& text, const std::string& part) { return text.find(part); }

class HelpTest : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override { dir_ = MakeTempDir("help"); }
  std::string dir_;
};

TEST_P(HelpTest, HelpAndHelpshortListTheToolFlagsAndHideLogging) {
  for (const char* flag : {"--help", "--helpshort"}) {
    SCOPED_TRACE(GetParam() + " " + flag);
    const ToolRun run = RunTool(GetParam(), {flag}, dir_, 30);
    ASSERT_EQ(run.exit_code, 0) << run.err;
    const std::string& text = run.out;
    EXPECT_EQ(Find(text, "No modules matched"), std::string::npos);
    EXPECT_NE(Find(text, ":\n  --"), std::string::npos) << text;  // a titled group opening with a flag
    // glog's flags are not listed, only pointed at, on the last line.
    for (const char* logging : {"--logtostderr", "--minloglevel", "--v=", "--vmodule"}) {
      EXPECT_EQ(Find(text, logging), std::string::npos) << logging;
    }
    ASSERT_GE(text.size(), sizeof(kHelpfullLine));
    EXPECT_EQ(text.substr(text.size() - sizeof(kHelpfullLine)), std::string(kHelpfullLine) + "\n");
  }
}

INSTANTIATE_TEST_SUITE_P(Tools, HelpTest,
                         ::testing::Values("cforb_compare", "cforb_bias", "cforb_eval", "cforb_synth", "cforb_sweep",
                                           "cforb_train_freak"));

TEST(HelpGroupsTest, RunListsTheSharedFlagsInTheirGroupsWithDefaults) {
  const std::string dir = MakeTempDir("help_run");
  const ToolRun run = RunTool("cforb_run", {"--help"}, dir, 30);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const std::string& text = run.out;
  // The groups in order, each holding one of its flags with the default the flag definition gives.
  const std::vector<std::pair<std::string, std::string>> groups = {
      {"\nDataset:\n", "  --dataset=\"synthetic\"  (string)\n"},
      {"\nOutput and evaluation:\n", "  --jobs=1  (int32)\n"},
      {"\nOdometry:\n", "  --solver=\"ceres\"  (string)\n"},
      {"\nFrontend:\n", "  --stereo_max_distance=0.25  (double)\n"},
      {"\nSolvers:\n", "  --solver_seed=0  (int32)\n"},
  };
  size_t previous = 0;
  for (const auto& [title, flag] : groups) {
    const size_t at = Find(text, title);
    ASSERT_NE(at, std::string::npos) << title << text;
    EXPECT_GT(at, previous) << title;
    const size_t flag_at = Find(text, flag);
    EXPECT_GT(flag_at, at) << flag;
    const size_t next_group = Find(text.substr(at + title.size()), "\n\n");
    EXPECT_LT(flag_at, at + title.size() + next_group) << flag << " outside " << title;
    previous = at;
  }
  // Every shared flag is in a group (none falls through to a "run_flags flags:" catch-all), and the help
  // text starts with the usage message.
  EXPECT_EQ(Find(text, "run_flags flags:"), std::string::npos);
  EXPECT_EQ(Find(text, "stereo visual odometry"), 0u);
}

TEST(HelpGroupsTest, OwnFlagsComeBeforeTheSharedOnes) {
  const std::string dir = MakeTempDir("help_compare");
  const ToolRun run = RunTool("cforb_compare", {"--helpshort"}, dir, 30);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const size_t own = Find(run.out, "\ncforb_compare flags:\n  --configs=\"\"  (string)\n");
  ASSERT_NE(own, std::string::npos) << run.out;
  EXPECT_LT(own, Find(run.out, "\nDataset:\n"));
}

TEST(HelpGroupsTest, HelpfullKeepsTheLoggingFlags) {
  const std::string dir = MakeTempDir("help_full");
  const ToolRun run = RunTool("cforb_synth", {"--helpfull"}, dir, 30);
  EXPECT_NE(Find(run.out, "-logtostderr"), std::string::npos) << run.out;
  EXPECT_NE(Find(run.out, "-frames"), std::string::npos);
}

}  // namespace
}  // namespace cforb::testing
