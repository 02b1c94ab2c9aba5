// cforb_sweep's unit: the --grid syntax and its errors, the expansion order and folder names, the manifest round
// trip, and pooling over segments (not an average of per-sequence errors).
#include "tools/sweep_grid.h"

#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "cforb/io/error.h"
#include "tools/run_config.h"

namespace cforb::tools {
namespace {

TEST(SweepGridTest, ParsesNamesAndValuesInOrder) {
  const auto grid = ParseGrid("huber_px=0.5,1,2;window=0,5");
  ASSERT_EQ(grid.size(), 2u);
  EXPECT_EQ(grid[0].name, "huber_px");
  EXPECT_EQ(grid[0].values, (std::vector<std::string>{"0.5", "1", "2"}));
  EXPECT_EQ(grid[1].name, "window");
  EXPECT_EQ(grid[1].values, (std::vector<std::string>{"0", "5"}));
}

TEST(SweepGridTest, BadGridsNameTheFlagAndTheProblem) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"", "empty"},
      {"huber_px", "no '='"},
      {"=1,2", "not a flag name"},
      {"Huber=1", "not a flag name"},
      {"huber_px=", "empty value"},
      {"huber_px=1,,2", "empty value"},
      {"huber_px=1 2", "spaces"},
      {"huber_px=1;huber_px=2", "twice"},
      {"huber_px=1,1", "twice"},
      {"huber_px=1;", "no '='"},
  };
  for (const auto& [text, problem] : cases) {
    try {
      ParseGrid(text);
      ADD_FAILURE() << "accepted '" << text << "'";
    } catch (const FlagError& e) {
      const std::string message = e.what();
      EXPECT_NE(message.find("--grid"), std::string::npos) << message;
      EXPECT_NE(message.find(problem), std::string::npos) << text << ": " << message;
    }
  }
}

TEST(SweepGridTest, ExpandsTheProductLastParameterFastest) {
  const auto configs = ExpandGrid(ParseGrid("huber_px=0.5,1,2;window=0,5"));
  ASSERT_EQ(configs.size(), 6u);
  const std::vector<std::string> names = {"huber_px-0.5_window-0", "huber_px-0.5_window-5", "huber_px-1_window-0",
                                          "huber_px-1_window-5",   "huber_px-2_window-0",   "huber_px-2_window-5"};
  for (size_t i = 0; i < names.size(); ++i) EXPECT_EQ(configs[i].name, names[i]);
  EXPECT_EQ(configs[3].values, (std::vector<std::pair<std::string, std::string>>{{"huber_px", "1"}, {"window", "5"}}));
}

TEST(SweepGridTest, FolderNamesReplaceOddCharactersAndMustStayUnique) {
  const auto configs = ExpandGrid(ParseGrid("eval_lengths=5,10"));
  EXPECT_EQ(configs[0].name, "eval_lengths-5");
  EXPECT_EQ(ExpandGrid(ParseGrid("disparity_offset=a/b"))[0].name, "disparity_offset-a_b");
  EXPECT_THROW(ExpandGrid(ParseGrid("disparity_offset=a/b,a:b")), FlagError);
}

SweepJob Job(const std::string& config, const std::string& sequence, const std::string& value) {
  return {config, "synthetic", sequence, "/s/flags/x.flags", "/s/runs/" + config + "/synthetic_" + sequence,
          {{"huber_px", value}}};
}

TEST(SweepGridTest, ManifestRoundTrips) {
  const std::vector<SweepJob> jobs = {Job("huber_px-1", "00", "1"), Job("huber_px-2", "00", "2")};
  const std::string text = FormatManifest(jobs);
  EXPECT_EQ(text.substr(0, text.find('\n')), "index\tconfig\tdataset\tsequence\tflagfile\tout\thuber_px");
  const auto parsed = ParseManifest(text, "sweep.tsv");
  ASSERT_EQ(parsed.size(), 2u);
  EXPECT_EQ(parsed[1].config, "huber_px-2");
  EXPECT_EQ(parsed[1].out, "/s/runs/huber_px-2/synthetic_00");
  EXPECT_EQ(parsed[1].values, jobs[1].values);
}

TEST(SweepGridTest, BadManifestNamesFileAndLine) {
  const std::string good = FormatManifest({Job("a", "00", "1")});
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"", "sweep.tsv:1"},
      {"config\tindex\n", "sweep.tsv:1"},
      {good.substr(0, good.find('\n') + 1), "sweep.tsv:2"},  // header only
      {good + "1\ta\tsynthetic\n", "sweep.tsv:3"},           // short row
      {good + good.substr(good.find('\n') + 1), "sweep.tsv:3"},  // index 0 again
  };
  for (const auto& [text, where] : cases) {
    try {
      ParseManifest(text, "sweep.tsv");
      ADD_FAILURE() << "accepted:\n" << text;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(where), std::string::npos) << e.what();
    }
  }
}

SequenceEvaluation WithSegments(const std::string& name, const std::vector<double>& t_errors) {
  SequenceEvaluation evaluation;
  evaluation.name = name;
  for (double t : t_errors) {
    SegmentError segment;
    segment.length_m = 10.0;
    segment.t_err_per_m = t;  // x100 = %
    segment.r_err_rad_per_m = t / 100.0;
    evaluation.segments.push_back(segment);
  }
  evaluation.num_poses = 1 + static_cast<int>(t_errors.size());
  return evaluation;
}

TEST(SweepGridTest, PoolsSegmentsOfAllSequencesNotSequenceMeans) {
  // Config a: one sequence with 3 segments at 1 % and one with 1 segment at 5 %. Pooled over segments that is
  // (3 * 1 + 5) / 4 = 2 %; the mean of the two sequences would be 3 %.
  const std::vector<SweepJob> jobs = {Job("a", "00", "1"), Job("b", "00", "2"), Job("a", "01", "1")};
  const std::vector<SequenceEvaluation> evaluations = {WithSegments("00", {0.01, 0.01, 0.01}),
                                                       WithSegments("00", {0.04}), WithSegments("01", {0.05})};
  const auto pooled = PoolByConfig(jobs, evaluations);
  ASSERT_EQ(pooled.size(), 2u);
  EXPECT_EQ(pooled[0].config, "a");
  EXPECT_EQ(pooled[0].sequences, 2);
  EXPECT_EQ(pooled[0].segments, 4);
  EXPECT_NEAR(pooled[0].t_err_percent, 2.0, 1e-12);
  EXPECT_EQ(pooled[1].config, "b");
  EXPECT_NEAR(pooled[1].t_err_percent, 4.0, 1e-12);

  const std::string csv = SweepCsv(pooled);
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "config,huber_px,sequences,segments,t_err_percent,r_err_deg_per_m");
  EXPECT_NE(csv.find("\na,1,2,4,2.000000,"), std::string::npos) << csv;
  EXPECT_NE(SweepMarkdown(pooled).find("| a | 1 | 2 | 4 | 2.000 |"), std::string::npos) << SweepMarkdown(pooled);
}

TEST(SweepGridTest, ConfigWithoutSegmentsHasNanErrors) {
  const auto pooled = PoolByConfig({Job("a", "00", "1")}, {WithSegments("00", {})});
  ASSERT_EQ(pooled.size(), 1u);
  EXPECT_EQ(pooled[0].segments, 0);
  EXPECT_TRUE(std::isnan(pooled[0].t_err_percent));
  EXPECT_NE(SweepCsv(pooled).find(",0,nan,nan"), std::string::npos) << SweepCsv(pooled);
}

}  // namespace
}  // namespace cforb::tools
