// The bad-input matrix of issue 6 through the real command-line tools: each case breaks one thing in a small copy
// of real KITTI frames (or in a flag) and checks the exit code, the single stderr line naming the file (and line)
// with the problem, and, for a frame that breaks mid-run, that every row is still on disk.
//
// Behaviour the cases pin down (docs/reliability.md):
//   - anything found when a sequence is opened (folders, names, counts, first-frame sizes, calib, times, ground truth)
//     and any bad flag stops the run before any work: exit 1, one "error: FILE[:LINE]: problem" line;
//   - a frame that cannot be read later on (truncated, not an image, wrong size) costs that frame only: one
//     "warning:" line naming the file, the frame is marked lost, the run goes on and exits 0.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "tests/testing/cli_runner.h"
#include "tests/testing/test_data.h"

namespace cforb::testing {
namespace {

namespace fs = std::filesystem;

constexpr int kFrames = 4;

// Lines of stderr that mention `needle`.
std::vector<std::string> LinesWith(const ToolRun& run, const std::string& needle) {
  std::vector<std::string> lines;
  for (const auto& line : run.ErrLines()) {
    if (Contains(line, needle)) lines.push_back(line);
  }
  return lines;
}

// The run stopped cleanly (exit 1, no signal, no sanitizer report) with exactly one error line, and that line holds
// every one of `parts` (the file, the line number, the problem).
void ExpectFatal(const ToolRun& run, const std::vector<std::string>& parts) {
  EXPECT_EQ(run.exit_code, 1) << run.err;
  std::vector<std::string> errors;
  for (const auto& line : run.ErrLines()) {
    std::string lower = line;
    std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return std::tolower(c); });
    if (Contains(lower, "error")) errors.push_back(line);
  }
  ASSERT_EQ(errors.size(), 1u) << "stderr:\n" << run.err;
  for (const auto& part : parts) EXPECT_TRUE(Contains(errors[0], part)) << "'" << part << "' not in: " << errors[0];
  EXPECT_FALSE(Contains(run.err, "terminate called")) << run.err;
  EXPECT_FALSE(Contains(run.err, "Sanitizer")) << run.err;
}

std::vector<std::string> SplitCsv(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream in(line);
  for (std::string cell; std::getline(in, cell, ',');) cells.push_back(cell);
  return cells;
}

// Every row of a KITTI trajectory file: 12 finite numbers.
void ExpectFiniteKittiRows(const std::string& path, int rows) {
  const auto lines = ReadLines(path);
  ASSERT_EQ(static_cast<int>(lines.size()), rows) << path;
  for (const auto& line : lines) {
    std::istringstream in(line);
    int count = 0;
    for (std::string token; in >> token; ++count) {
      EXPECT_TRUE(std::isfinite(std::strtod(token.c_str(), nullptr))) << path << ": " << line;
    }
    EXPECT_EQ(count, 12) << path << ": " << line;
  }
}

void TruncateFile(const std::string& path, size_t bytes) { fs::resize_file(path, bytes); }

void ResizeImage(const std::string& path, int width, int height) {
  cv::Mat image = cv::imread(path, cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(image.empty()) << path;
  cv::Mat resized;
  cv::resize(image, resized, cv::Size(width, height));
  ASSERT_TRUE(cv::imwrite(path, resized)) << path;
}

// Rewrites `path` with `edit` applied to each line (1-based numbers); `edit` returns false to drop the line.
template <typename Edit>
void EditLines(const std::string& path, Edit edit) {
  std::string contents;
  int number = 0;
  for (std::string line : ReadLines(path)) {
    if (edit(++number, &line)) contents += line + "\n";
  }
  WriteFile(path, contents);
}

// Replaces the `index`-th whitespace token of the line.
std::string ReplaceToken(const std::string& line, int index, const std::string& value) {
  std::istringstream in(line);
  std::string out;
  int i = 0;
  for (std::string token; in >> token; ++i) out += (out.empty() ? "" : " ") + (i == index ? value : token);
  return out;
}

// ---------------------------------------------------------------------------------------------------------------
// cforb_run on a 4-frame copy of KITTI 06.

class CforbRunBadInput : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_FALSE(ToolsDir().empty()) << "CFORB_TOOLS_DIR not set";
    CFORB_DATA_ROOT_OR_SKIP(data);
    data_ = data;
    dir_ = MakeTempDir("bad_input");
    root_ = dir_ + "/kitti";
    CopyKittiClip(data_, "kitti", "06", kFrames, root_);
    seq_ = root_ + "/sequences/06";
    out_ = dir_ + "/out";
  }

  // Short clips: metre-scale evaluation segments, no gnuplot, one job.
  ToolRun Run(std::vector<std::string> extra = {}, const std::string& sequences = "06") const {
    std::vector<std::string> args = {"--dataset=kitti", "--root=" + root_, "--sequences=" + sequences,
                                     "--out=" + out_,   "--plots=false",   "--eval_lengths=1,2",
                                     "--eval_step=1"};
    args.insert(args.end(), extra.begin(), extra.end());
    return RunTool("cforb_run", args, dir_);
  }

  // A frame broken after the sequence was opened: one warning naming the file, that frame lost, every row on disk.
  void ExpectFrameSkipped(const ToolRun& run, const std::string& broken_file, int frame) {
    EXPECT_EQ(run.exit_code, 0) << run.err;
    const auto lines = LinesWith(run, broken_file);
    ASSERT_EQ(lines.size(), 1u) << "stderr:\n" << run.err;
    EXPECT_TRUE(Contains(lines[0], "warning")) << lines[0];
    EXPECT_TRUE(LinesWith(run, "error").empty()) << run.err;
    ExpectFiniteKittiRows(out_ + "/06.txt", kFrames);
    EXPECT_EQ(ReadLines(out_ + "/06_tum.txt").size(), static_cast<size_t>(kFrames));
    const auto csv = ReadLines(out_ + "/06_frames.csv");
    ASSERT_EQ(csv.size(), static_cast<size_t>(kFrames + 1));
    const auto header = SplitCsv(csv[0]);
    const size_t lost_column = std::find(header.begin(), header.end(), "lost") - header.begin();
    ASSERT_LT(lost_column, header.size()) << csv[0];
    for (int i = 0; i < kFrames; ++i) {
      const auto row = SplitCsv(csv[i + 1]);
      ASSERT_GT(row.size(), lost_column) << csv[i + 1];
      EXPECT_EQ(row[0], std::to_string(i));
      if (i == frame) EXPECT_EQ(row[lost_column], "1") << "the broken frame must be marked lost: " << csv[i + 1];
    }
  }

  std::string data_, dir_, root_, seq_, out_;
};

// The control: the intact clip runs, so every failure below is caused by the one thing each case breaks.
TEST_F(CforbRunBadInput, IntactClipRuns) {
  const ToolRun run = Run();
  EXPECT_EQ(run.exit_code, 0) << run.err;
  EXPECT_TRUE(LinesWith(run, "error").empty()) << run.err;
  EXPECT_TRUE(LinesWith(run, "warning").empty()) << run.err;
  ExpectFiniteKittiRows(out_ + "/06.txt", kFrames);
  EXPECT_EQ(ReadLines(out_ + "/06_frames.csv").size(), static_cast<size_t>(kFrames + 1));
}

TEST_F(CforbRunBadInput, MissingSequenceFolder) {
  ExpectFatal(Run({}, "07"), {root_ + "/sequences/07", "not found"});
}

TEST_F(CforbRunBadInput, EmptyImageFolder) {
  for (int i = 0; i < kFrames; ++i) fs::remove(seq_ + "/image_0/" + KittiFrameName(i));
  ExpectFatal(Run(), {seq_ + "/image_0", "no .png"});
}

TEST_F(CforbRunBadInput, LeftRightFrameCountMismatch) {
  fs::remove(seq_ + "/image_1/" + KittiFrameName(kFrames - 1));
  ExpectFatal(Run(), {seq_ + "/image_1", "3 images", "4 frames"});
}

TEST_F(CforbRunBadInput, LeftRightSizeMismatch) {
  ResizeImage(seq_ + "/image_1/000000.png", 600, 200);
  ExpectFatal(Run(), {seq_ + "/image_1/000000.png", "600x200"});
}

TEST_F(CforbRunBadInput, FrameMissingInTheMiddle) {
  // Stops: with a gap every later frame would be paired with the wrong timestamp and ground-truth pose.
  fs::remove(seq_ + "/image_0/000002.png");
  ExpectFatal(Run(), {seq_ + "/image_0/000002.png", "missing"});
}

TEST_F(CforbRunBadInput, TruncatedFirstFrame) {
  // The first pair fixes the image size of the sequence, so it is read (and must be readable) at open time.
  TruncateFile(seq_ + "/image_0/000000.png", 2000);
  ExpectFatal(Run(), {seq_ + "/image_0/000000.png", "truncated PNG"});
}

TEST_F(CforbRunBadInput, TruncatedPngMidRunIsSkippedAndMarkedLost) {
  TruncateFile(seq_ + "/image_0/000002.png", 2000);
  ExpectFrameSkipped(Run(), seq_ + "/image_0/000002.png", 2);
}

TEST_F(CforbRunBadInput, TextFileNamedPngMidRunIsSkippedAndMarkedLost) {
  WriteFile(seq_ + "/image_1/000002.png", "this is not a PNG image\n");
  ExpectFrameSkipped(Run(), seq_ + "/image_1/000002.png", 2);
}

TEST_F(CforbRunBadInput, WrongSizeFrameMidRunIsSkippedAndMarkedLost) {
  ResizeImage(seq_ + "/image_1/000001.png", 600, 200);
  ExpectFrameSkipped(Run(), seq_ + "/image_1/000001.png", 1);
}

TEST_F(CforbRunBadInput, CalibMissing) {
  fs::remove(seq_ + "/calib.txt");
  ExpectFatal(Run(), {seq_ + "/calib.txt", "cannot open"});
}

TEST_F(CforbRunBadInput, CalibLacksP1) {
  EditLines(seq_ + "/calib.txt", [](int, std::string* line) { return line->rfind("P1:", 0) != 0; });
  ExpectFatal(Run(), {seq_ + "/calib.txt", "P1"});
}

TEST_F(CforbRunBadInput, CalibNonNumeric) {
  EditLines(seq_ + "/calib.txt", [](int number, std::string* line) {
    if (number == 2) *line = ReplaceToken(*line, 4, "4.0e+02x");
    return true;
  });
  ExpectFatal(Run(), {seq_ + "/calib.txt:2", "not a number", "4.0e+02x"});
}

TEST_F(CforbRunBadInput, CalibWrongNumberOfValues) {
  EditLines(seq_ + "/calib.txt", [](int number, std::string* line) {
    if (number == 1) *line += " 1.0";
    return true;
  });
  ExpectFatal(Run(), {seq_ + "/calib.txt:1", "expected 12 numbers, found 13"});
}

TEST_F(CforbRunBadInput, CalibZeroFocalLength) {
  EditLines(seq_ + "/calib.txt", [](int, std::string* line) {
    if (line->rfind("P0:", 0) == 0) *line = ReplaceToken(*line, 1, "0.0");
    return true;
  });
  ExpectFatal(Run(), {seq_ + "/calib.txt", "focal length must be positive"});
}

TEST_F(CforbRunBadInput, CalibNegativeBaseline) {
  // P1[0][3] = -f * baseline; a positive value puts the right camera to the left.
  EditLines(seq_ + "/calib.txt", [](int, std::string* line) {
    if (line->rfind("P1:", 0) == 0) *line = ReplaceToken(*line, 4, "3.798145000000e+02");
    return true;
  });
  ExpectFatal(Run(), {seq_ + "/calib.txt", "baseline", "must be positive"});
}

TEST_F(CforbRunBadInput, TimesShorterThanFrames) {
  CopyHead(data_ + "/kitti/sequences/06/times.txt", seq_ + "/times.txt", kFrames - 1);
  ExpectFatal(Run(), {seq_ + "/times.txt", "3 timestamps", "4 frames"});
}

TEST_F(CforbRunBadInput, GroundTruthWrongRowCount) {
  CopyHead(data_ + "/kitti/poses/06.txt", root_ + "/poses/06.txt", kFrames - 1);
  ExpectFatal(Run(), {root_ + "/poses/06.txt", "3 poses"});
}

TEST_F(CforbRunBadInput, GroundTruthMalformedRow) {
  EditLines(root_ + "/poses/06.txt", [](int number, std::string* line) {
    if (number == 2) *line = ReplaceToken(*line, 11, "");
    return true;
  });
  ExpectFatal(Run(), {root_ + "/poses/06.txt:2", "expected 12 numbers, found 11"});
}

TEST_F(CforbRunBadInput, GroundTruthNaN) {
  EditLines(root_ + "/poses/06.txt", [](int number, std::string* line) {
    if (number == 3) *line = ReplaceToken(*line, 3, "nan");
    return true;
  });
  ExpectFatal(Run(), {root_ + "/poses/06.txt:3", "nan"});
}

TEST_F(CforbRunBadInput, UnknownSolver) { ExpectFatal(Run({"--solver=foo"}), {"--solver", "foo"}); }

TEST_F(CforbRunBadInput, NegativeWindow) { ExpectFatal(Run({"--window=-1"}), {"--window", "-1"}); }

TEST_F(CforbRunBadInput, ZeroJobs) { ExpectFatal(Run({"--jobs=0"}), {"--jobs", "0"}); }

TEST_F(CforbRunBadInput, UnknownDataset) { ExpectFatal(Run({"--dataset=foo"}), {"--dataset", "foo"}); }

TEST_F(CforbRunBadInput, UnknownFlag) { ExpectFatal(Run({"--no_such_flag=1"}), {"no_such_flag"}); }

TEST_F(CforbRunBadInput, UnwritableOutputFolder) {
  // Tests run as root, where chmod stops nothing; a folder below a regular file can never be created.
  const std::string file = dir_ + "/plain_file";
  WriteFile(file, "x");
  const std::string out = file + "/sub";
  const ToolRun run = RunTool("cforb_run",
                              {"--dataset=kitti", "--root=" + root_, "--sequences=06", "--out=" + out,
                               "--plots=false", "--eval_lengths=1,2", "--eval_step=1"},
                              dir_);
  ExpectFatal(run, {out});
}

// The colour pair reads P2/P3 and image_2/image_3 (kitti_color clip of sequence 00).
TEST_F(CforbRunBadInput, ColourCalibLacksP3) {
  const std::string root = dir_ + "/kitti_color";
  CopyKittiClip(data_, "kitti_color", "00", kFrames, root, "image_2", "image_3");
  EditLines(root + "/sequences/00/calib.txt", [](int, std::string* line) { return line->rfind("P3:", 0) != 0; });
  const ToolRun run = RunTool("cforb_run",
                              {"--dataset=kitti", "--root=" + root, "--sequences=00", "--camera=color",
                               "--out=" + out_, "--plots=false", "--eval_lengths=1,2", "--eval_step=1"},
                              dir_);
  ExpectFatal(run, {root + "/sequences/00/calib.txt", "P3"});
}

// ---------------------------------------------------------------------------------------------------------------
// cforb_eval on 20 rows of the KITTI 06 ground truth (the estimate starts as an exact copy).

class CforbEvalBadInput : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_FALSE(ToolsDir().empty()) << "CFORB_TOOLS_DIR not set";
    CFORB_DATA_ROOT_OR_SKIP(data);
    dir_ = MakeTempDir("bad_input_eval");
    gt_ = dir_ + "/gt.txt";
    est_ = dir_ + "/est.txt";
    CopyHead(data + "/kitti/poses/06.txt", gt_, 20);
    CopyHead(data + "/kitti/poses/06.txt", est_, 20);
  }

  ToolRun Eval(std::vector<std::string> extra = {}) const {
    std::vector<std::string> args = {"--gt=" + gt_, "--est=" + est_, "--lengths=1,2,5", "--step=1"};
    args.insert(args.end(), extra.begin(), extra.end());
    return RunTool("cforb_eval", args, dir_);
  }

  std::string dir_, gt_, est_;
};

TEST_F(CforbEvalBadInput, IntactPairEvaluates) {
  const ToolRun run = Eval({"--json"});
  EXPECT_EQ(run.exit_code, 0) << run.err;
  EXPECT_TRUE(LinesWith(run, "error").empty()) << run.err;
  EXPECT_TRUE(Contains(run.out, "t_err_percent")) << run.out;
}

TEST_F(CforbEvalBadInput, MissingGroundTruthFile) {
  fs::remove(gt_);
  ExpectFatal(Eval(), {gt_, "cannot open"});
}

TEST_F(CforbEvalBadInput, PoseCountMismatch) {
  EditLines(est_, [](int number, std::string*) { return number != 20; });
  ExpectFatal(Eval(), {est_, "19 poses", "20"});
}

TEST_F(CforbEvalBadInput, MalformedGroundTruthRow) {
  EditLines(gt_, [](int number, std::string* line) {
    if (number == 5) *line = ReplaceToken(*line, 11, "");
    return true;
  });
  ExpectFatal(Eval(), {gt_ + ":5", "expected 12 numbers, found 11"});
}

TEST_F(CforbEvalBadInput, NaNInEstimate) {
  EditLines(est_, [](int number, std::string* line) {
    if (number == 7) *line = ReplaceToken(*line, 7, "nan");
    return true;
  });
  ExpectFatal(Eval(), {est_ + ":7", "nan"});
}

TEST_F(CforbEvalBadInput, NotARotationInEstimate) {
  EditLines(est_, [](int number, std::string* line) {
    if (number == 3) *line = ReplaceToken(*line, 0, "2.0");
    return true;
  });
  ExpectFatal(Eval(), {est_ + ":3", "not a rotation"});
}

TEST_F(CforbEvalBadInput, EmptyEstimate) {
  WriteFile(est_, "");
  ExpectFatal(Eval(), {est_, "no poses"});
}

TEST_F(CforbEvalBadInput, NonNumericLengths) { ExpectFatal(Eval({"--lengths=5,abc"}), {"lengths", "5,abc"}); }

TEST_F(CforbEvalBadInput, NegativeLength) { ExpectFatal(Eval({"--lengths=-5"}), {"lengths", "-5"}); }

TEST_F(CforbEvalBadInput, ZeroStep) { ExpectFatal(Eval({"--step=0"}), {"--step", "0"}); }

TEST_F(CforbEvalBadInput, UnknownFlag) { ExpectFatal(Eval({"--no_such_flag=1"}), {"no_such_flag"}); }

TEST_F(CforbEvalBadInput, UnwritablePlotFolder) {
  WriteFile(dir_ + "/plain_file", "x");
  ExpectFatal(Eval({"--plot_dir=" + dir_ + "/plain_file/plots"}), {dir_ + "/plain_file/plots"});
}

TEST_F(CforbEvalBadInput, FolderModeMissingSequenceFile) {
  fs::create_directories(dir_ + "/gt_dir");
  fs::create_directories(dir_ + "/est_dir");
  fs::copy_file(gt_, dir_ + "/gt_dir/06.txt");
  fs::copy_file(est_, dir_ + "/est_dir/06.txt");
  const ToolRun run = RunTool("cforb_eval",
                              {"--gt_dir=" + dir_ + "/gt_dir", "--est_dir=" + dir_ + "/est_dir", "--sequences=06,07",
                               "--lengths=1,2", "--step=1"},
                              dir_);
  ExpectFatal(run, {dir_ + "/gt_dir/07.txt", "cannot open"});
}

// ---------------------------------------------------------------------------------------------------------------
// cforb_synth: its flags and its output folder (the world itself has its own tests in tests/synth).

class CforbSynthBadInput : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_FALSE(ToolsDir().empty()) << "CFORB_TOOLS_DIR not set";
    dir_ = MakeTempDir("bad_input_synth");
  }

  ToolRun Synth(std::vector<std::string> extra) const {
    std::vector<std::string> args = {"--out=" + dir_ + "/world", "--frames=2"};
    args.insert(args.end(), extra.begin(), extra.end());
    return RunTool("cforb_synth", args, dir_);
  }

  std::string dir_;
};

TEST_F(CforbSynthBadInput, IntactFlagsWriteTheLayout) {
  const ToolRun run = Synth({"--preset=indoor"});
  EXPECT_EQ(run.exit_code, 0) << run.err;
  EXPECT_TRUE(fs::exists(dir_ + "/world/sequences/00/image_0/000001.png"));
  EXPECT_EQ(ReadLines(dir_ + "/world/poses/00.txt").size(), 2u);
}

TEST_F(CforbSynthBadInput, UnknownPreset) { ExpectFatal(Synth({"--preset=foo"}), {"preset", "foo"}); }

TEST_F(CforbSynthBadInput, ZeroFrames) { ExpectFatal(Synth({"--frames=0"}), {"frames", "0"}); }

TEST_F(CforbSynthBadInput, NegativeNoise) { ExpectFatal(Synth({"--noise=-1"}), {"noise"}); }

TEST_F(CforbSynthBadInput, ExposureChangeOutOfRange) {
  ExpectFatal(Synth({"--exposure_change=2"}), {"exposure_change"});
}

TEST_F(CforbSynthBadInput, ZeroFrameStep) { ExpectFatal(Synth({"--frame_step=0"}), {"frame_step", "0"}); }

TEST_F(CforbSynthBadInput, MalformedFrameRange) {
  ExpectFatal(Synth({"--black_frames=5"}), {"--black_frames", "BEGIN:END", "'5'"});
}

TEST_F(CforbSynthBadInput, UnknownLayout) { ExpectFatal(Synth({"--layout=foo"}), {"--layout", "foo"}); }

TEST_F(CforbSynthBadInput, MissingOut) {
  ExpectFatal(RunTool("cforb_synth", {"--frames=2"}, dir_), {"--out"});
}

TEST_F(CforbSynthBadInput, UnknownFlag) { ExpectFatal(Synth({"--no_such_flag=1"}), {"no_such_flag"}); }

TEST_F(CforbSynthBadInput, UnwritableOutputFolder) {
  WriteFile(dir_ + "/plain_file", "x");
  const ToolRun run = RunTool("cforb_synth", {"--out=" + dir_ + "/plain_file/world", "--frames=2"}, dir_);
  ExpectFatal(run, {dir_ + "/plain_file/world"});
}

}  // namespace
}  // namespace cforb::testing
