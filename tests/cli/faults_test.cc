// Runs that the machine breaks (issue 14, docs/reliability.md), through the real cforb_run on a real KITTI 06 clip:
//   - SIGKILL mid-sequence keeps every row written, each file ends on a whole row, no completion marker; a rerun
//     redoes the partial sequence and a third run keeps the complete one (the resumable mode of issue 12);
//   - SIGINT / SIGTERM stop after the frame in hand: rows on disk, one "stopped by" line, exit 128 + signal;
//   - a full file system (a 16 kB tmpfs made by the test) gives one error line naming the file with the errno text,
//     exit 1, and the rows before it kept whole;
//   - a read-only or file-not-folder --out gives one line; read-only input data runs.
// The clips are symlinks into the shared data (nothing copied). Mounting needs root (CAP_SYS_ADMIN); where the
// kernel refuses the mount those tests skip and say so.
#include <fcntl.h>
#include <signal.h>
#include <sys/mount.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "tests/testing/cli_runner.h"
#include "tests/testing/test_data.h"

namespace cforb::testing {
namespace {

namespace fs = std::filesystem;

constexpr int kClipFrames = 30;  // of the 51 of the shared 06 clip: long enough to be killed mid-way

// DST/sequences/06 whose frame j is source frame left[j] (image_0) and right[j] (image_1) of the shared clip
// (symlinked; `swap` exchanges the folders), with times.txt and poses/06.txt taken row for row from `truth` (the
// frames the recording really had at those times).
std::string LinkClip(const std::string& data, const std::vector<int>& left, const std::vector<int>& right,
                     const std::vector<int>& truth, const std::string& dst, bool swap = false) {
  const fs::path src = fs::path(data) / "kitti" / "sequences" / "06";
  const fs::path seq = fs::path(dst) / "sequences" / "06";
  const auto times = ReadLines((src / "times.txt").string());
  const auto poses = ReadLines((fs::path(data) / "kitti" / "poses" / "06.txt").string());
  const std::string sides[2] = {swap ? "image_1" : "image_0", swap ? "image_0" : "image_1"};
  for (int side = 0; side < 2; ++side) {
    const std::vector<int>& frames = side == 0 ? left : right;
    fs::create_directories(seq / (side == 0 ? "image_0" : "image_1"));
    for (size_t j = 0; j < frames.size(); ++j) {
      fs::create_symlink(fs::absolute(src / sides[side] / KittiFrameName(frames[j])),
                         seq / (side == 0 ? "image_0" : "image_1") / KittiFrameName(j));
    }
  }
  std::string times_out, poses_out;
  for (int i : truth) {
    times_out += times.at(i) + "\n";
    poses_out += poses.at(i) + "\n";
  }
  fs::copy_file(src / "calib.txt", seq / "calib.txt");
  WriteFile((seq / "times.txt").string(), times_out);
  fs::create_directories(fs::path(dst) / "poses");
  WriteFile((fs::path(dst) / "poses" / "06.txt").string(), poses_out);
  return dst;
}

std::string LinkClip(const std::string& data, const std::vector<int>& frames, const std::string& dst) {
  return LinkClip(data, frames, frames, frames, dst);
}

std::vector<int> Range(int begin, int end, int step = 1) {
  std::vector<int> frames;
  for (int i = begin; i < end; i += step) frames.push_back(i);
  return frames;
}

std::vector<std::string> RunArgs(const std::string& root, const std::string& out) {
  return {"--dataset=kitti", "--root=" + root,        "--sequences=06",  "--out=" + out,
          "--plots=false",   "--eval_lengths=5,10,20", "--eval_step=1"};
}

// cforb_run started in the background; stdout/stderr go to files in `scratch`.
class BackgroundRun {
 public:
  BackgroundRun(const std::vector<std::string>& args, const std::string& scratch)
      : err_path_(scratch + "/background.stderr") {
    const std::string tool = ToolsDir() + "/cforb_run";
    const std::string out_path = scratch + "/background.stdout";
    pid_ = ::fork();
    if (pid_ == 0) {
      const int out = ::open(out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      const int err = ::open(err_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      ::dup2(out, STDOUT_FILENO);
      ::dup2(err, STDERR_FILENO);
      std::vector<char*> argv = {const_cast<char*>(tool.c_str())};
      for (const std::string& arg : args) argv.push_back(const_cast<char*>(arg.c_str()));
      argv.push_back(nullptr);
      ::execv(tool.c_str(), argv.data());
      ::_exit(127);
    }
  }
  ~BackgroundRun() {
    if (pid_ > 0 && !reaped_) {
      ::kill(pid_, SIGKILL);
      Wait();
    }
  }
  bool started() const { return pid_ > 0; }
  void Signal(int signal) { ::kill(pid_, signal); }
  // 128 + N when killed by signal N, as a shell reports it.
  int Wait() {
    int status = 0;
    while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
    }
    reaped_ = true;
    if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  std::string Err() const { return ReadWholeFile(err_path_); }

 private:
  std::string err_path_;
  pid_t pid_ = -1;
  bool reaped_ = false;
};

int CountLines(const std::string& path) { return static_cast<int>(ReadLines(path).size()); }

// Waits until `path` holds at least `lines` lines; false after 60 s.
bool WaitForLines(const std::string& path, int lines) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (std::chrono::steady_clock::now() < deadline) {
    if (fs::exists(path) && CountLines(path) >= lines) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

// The file is empty or ends with '\n', and every line has `fields` fields separated by `separator` (' ' collapses).
void ExpectWholeRows(const std::string& path, int fields, char separator) {
  const std::string text = ReadWholeFile(path);
  ASSERT_TRUE(text.empty() || text.back() == '\n') << path << " ends on a torn row";
  for (const std::string& line : ReadLines(path)) {
    int count = 0;
    if (separator == ' ') {
      std::istringstream in(line);
      for (std::string token; in >> token; ++count) {
        EXPECT_TRUE(std::isfinite(std::strtod(token.c_str(), nullptr))) << path << ": " << line;
      }
    } else {
      count = 1 + static_cast<int>(std::count(line.begin(), line.end(), separator));
    }
    EXPECT_EQ(count, fields) << path << ": " << line;
  }
}

// The three row files of 06 in `out`: whole rows, and the number of frames each holds.
struct RowCounts {
  int kitti = 0, tum = 0, csv = 0;
};
RowCounts ExpectWholeRowFiles(const std::string& out) {
  ExpectWholeRows(out + "/06.txt", 12, ' ');
  ExpectWholeRows(out + "/06_tum.txt", 8, ' ');
  const auto csv = ReadLines(out + "/06_frames.csv");
  const int columns = csv.empty() ? 0 : 1 + static_cast<int>(std::count(csv[0].begin(), csv[0].end(), ','));
  ExpectWholeRows(out + "/06_frames.csv", columns, ',');
  return {CountLines(out + "/06.txt"), CountLines(out + "/06_tum.txt"), CountLines(out + "/06_frames.csv") - 1};
}

class FaultsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_FALSE(ToolsDir().empty()) << "CFORB_TOOLS_DIR not set";
    const std::string data = DataRoot();
    if (data.empty()) {
      if (DataRequired()) FAIL() << "CFORB_REQUIRE_DATA=1 but CFORB_DATA_DIR does not name the shared data";
      GTEST_SKIP() << "CFORB_DATA_DIR not set or missing: real-data test skipped";
    }
    data_ = data;
    dir_ = MakeTempDir("faults");
  }

  std::string data_, dir_;
};

TEST_F(FaultsTest, SigkillKeepsWholeRowsAndTheRerunCompletes) {
  const std::string root = LinkClip(data_, Range(0, kClipFrames), dir_ + "/kitti");
  const std::string out = dir_ + "/out";
  std::vector<std::string> partial;
  {
    BackgroundRun run(RunArgs(root, out), dir_);
    ASSERT_TRUE(run.started());
    ASSERT_TRUE(WaitForLines(out + "/06_frames.csv", 11)) << run.Err();
    run.Signal(SIGKILL);
    EXPECT_EQ(run.Wait(), 128 + SIGKILL);
    const RowCounts rows = ExpectWholeRowFiles(out);
    // Killed between the three writes of a frame at most: they differ by one row at most.
    EXPECT_GE(rows.csv, 10);
    EXPECT_LT(rows.csv, kClipFrames);
    EXPECT_LE(rows.csv, rows.tum);
    EXPECT_LE(rows.tum, rows.kitti);
    EXPECT_LE(rows.kitti, rows.csv + 1);
    EXPECT_FALSE(fs::exists(out + "/06.done")) << "a killed sequence must not look complete";
    partial = ReadLines(out + "/06.txt");
  }

  // The rerun sees no marker and redoes 06 from frame 0; the rows the killed run kept were already right.
  const ToolRun rerun = RunTool("cforb_run", RunArgs(root, out), dir_);
  ASSERT_EQ(rerun.exit_code, 0) << rerun.err;
  EXPECT_FALSE(Contains(rerun.err, "not rerun")) << rerun.err;
  const RowCounts rows = ExpectWholeRowFiles(out);
  EXPECT_EQ(rows.kitti, kClipFrames);
  EXPECT_EQ(rows.tum, kClipFrames);
  EXPECT_EQ(rows.csv, kClipFrames);
  ASSERT_TRUE(fs::exists(out + "/06.done"));
  const auto complete = ReadLines(out + "/06.txt");
  for (size_t i = 0; i < partial.size(); ++i) EXPECT_EQ(partial[i], complete[i]) << "row " << i;

  // A third run keeps the complete sequence (rows untouched) and reports the same evaluation.
  const std::string rows_before = ReadWholeFile(out + "/06.txt");
  const std::string summary_before = ReadWholeFile(out + "/summary.json");
  const ToolRun again = RunTool("cforb_run", RunArgs(root, out), dir_);
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_TRUE(Contains(again.err, "06: complete in")) << again.err;
  EXPECT_EQ(ReadWholeFile(out + "/06.txt"), rows_before);
  // summary.json holds the median ms/frame, which the kept rows supply: identical too.
  EXPECT_EQ(ReadWholeFile(out + "/summary.json"), summary_before);
}

TEST_F(FaultsTest, OverwriteAndChangedSettingsRedoACompleteSequence) {
  const std::string root = LinkClip(data_, Range(0, 4), dir_ + "/kitti");
  const std::string out = dir_ + "/out";
  ASSERT_EQ(RunTool("cforb_run", RunArgs(root, out), dir_).exit_code, 0);
  ASSERT_TRUE(fs::exists(out + "/06.done"));
  for (const std::string& extra : {"--overwrite", "--orb_features=1500", "--max_frames=3"}) {
    std::vector<std::string> args = RunArgs(root, out);
    args.push_back(extra);
    const ToolRun run = RunTool("cforb_run", args, dir_);
    ASSERT_EQ(run.exit_code, 0) << extra << ": " << run.err;
    EXPECT_FALSE(Contains(run.err, "not rerun")) << extra << ": " << run.err;
    const RowCounts rows = ExpectWholeRowFiles(out);
    EXPECT_EQ(rows.kitti, extra == "--max_frames=3" ? 3 : 4) << extra;
  }
  // A complete set with one row missing (a hand-edited or half-copied folder) is redone too.
  const auto lines = ReadLines(out + "/06.txt");
  std::string shorter;
  for (size_t i = 0; i + 1 < lines.size(); ++i) shorter += lines[i] + "\n";
  WriteFile(out + "/06.txt", shorter);
  std::vector<std::string> args = RunArgs(root, out);
  args.push_back("--max_frames=3");
  const ToolRun run = RunTool("cforb_run", args, dir_);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_FALSE(Contains(run.err, "not rerun")) << run.err;
  EXPECT_EQ(CountLines(out + "/06.txt"), 3);
}

class StopSignalTest : public FaultsTest, public ::testing::WithParamInterface<int> {};

TEST_P(StopSignalTest, StopsAfterTheFrameInHandWithOneLine) {
  const int signal = GetParam();
  const std::string root = LinkClip(data_, Range(0, kClipFrames), dir_ + "/kitti");
  const std::string out = dir_ + "/out";
  BackgroundRun run(RunArgs(root, out), dir_);
  ASSERT_TRUE(run.started());
  ASSERT_TRUE(WaitForLines(out + "/06_frames.csv", 11)) << run.Err();
  run.Signal(signal);
  EXPECT_EQ(run.Wait(), 128 + signal);
  const RowCounts rows = ExpectWholeRowFiles(out);
  EXPECT_EQ(rows.kitti, rows.csv);
  EXPECT_EQ(rows.tum, rows.csv);
  EXPECT_LT(rows.csv, kClipFrames);
  EXPECT_FALSE(fs::exists(out + "/06.done"));
  const std::string name = signal == SIGINT ? "SIGINT" : "SIGTERM";
  std::vector<std::string> stops;
  for (const std::string& line : ToolRun{0, "", run.Err()}.ErrLines()) {
    if (Contains(line, "stopped")) stops.push_back(line);
  }
  ASSERT_EQ(stops.size(), 1u) << run.Err();
  EXPECT_TRUE(Contains(stops[0], "stopped by " + name + ": 06 stopped after " + std::to_string(rows.csv) + " of " +
                                     std::to_string(kClipFrames) + " frames"))
      << stops[0];
  EXPECT_FALSE(Contains(run.Err(), "error")) << run.Err();
}

INSTANTIATE_TEST_SUITE_P(IntAndTerm, StopSignalTest, ::testing::Values(SIGINT, SIGTERM));

// A tmpfs mounted on a fresh folder for one test, unmounted at the end.
class TmpfsMount {
 public:
  TmpfsMount(const std::string& dir, const std::string& size, unsigned long flags = 0) : dir_(dir) {
    fs::create_directories(dir);
    mounted_ = ::mount("tmpfs", dir.c_str(), "tmpfs", flags, ("size=" + size).c_str()) == 0;
    if (!mounted_) error_ = std::strerror(errno);
  }
  ~TmpfsMount() {
    if (mounted_) ::umount2(dir_.c_str(), MNT_DETACH);
  }
  bool mounted() const { return mounted_; }
  const std::string& error() const { return error_; }
  bool Remount(unsigned long flags) {
    return ::mount("tmpfs", dir_.c_str(), "tmpfs", MS_REMOUNT | flags, nullptr) == 0;
  }

 private:
  std::string dir_;
  bool mounted_ = false;
  std::string error_;
};

#define MOUNT_OR_SKIP(mount)                                                                          \
  if (!(mount).mounted()) {                                                                           \
    GTEST_SKIP() << "cannot mount a tmpfs here (" << (mount).error()                                  \
                 << "; needs root / CAP_SYS_ADMIN): file-system fault test skipped";                  \
  }

// The single line of stderr that starts with "error:".
std::string OnlyErrorLine(const ToolRun& run) {
  std::vector<std::string> errors;
  for (const std::string& line : run.ErrLines()) {
    if (Contains(line, "error")) errors.push_back(line);
  }
  EXPECT_EQ(errors.size(), 1u) << run.err;
  EXPECT_FALSE(Contains(run.err, "terminate called")) << run.err;
  return errors.empty() ? "" : errors[0];
}

TEST_F(FaultsTest, FullDiskGivesOneLineWithErrnoAndKeepsWholeRows) {
  const std::string root = LinkClip(data_, Range(0, 51), dir_ + "/kitti");
  // 16 kB: a page for each of the three row files and one more, full after about 25 frames.
  TmpfsMount disk(dir_ + "/disk", "16k");
  MOUNT_OR_SKIP(disk);
  const std::string out = dir_ + "/disk/out";
  const ToolRun run = RunTool("cforb_run", RunArgs(root, out), dir_);
  EXPECT_EQ(run.exit_code, 1) << run.err;
  const std::string error = OnlyErrorLine(run);
  EXPECT_TRUE(Contains(error, "error: " + out + "/06")) << error;
  EXPECT_TRUE(Contains(error, std::strerror(ENOSPC))) << error;
  EXPECT_FALSE(Contains(run.out, "| 06 |")) << "no summary after a failed write:\n" << run.out;
  const RowCounts rows = ExpectWholeRowFiles(out);
  EXPECT_GT(rows.csv, 10);
  EXPECT_LT(rows.csv, 51);
  EXPECT_FALSE(fs::exists(out + "/06.done"));
}

TEST_F(FaultsTest, ReadOnlyOrFileOutputGivesOneLine) {
  const std::string root = LinkClip(data_, Range(0, 3), dir_ + "/kitti");
  TmpfsMount readonly(dir_ + "/ro", "64k", MS_RDONLY);
  MOUNT_OR_SKIP(readonly);
  const std::string erofs = std::strerror(EROFS);
  struct Case {
    std::string out, expected;
  };
  WriteFile(dir_ + "/a_file", "x\n");
  const std::vector<Case> cases = {
      {dir_ + "/ro", dir_ + "/ro: output folder is not writable: " + erofs},
      {dir_ + "/ro/sub", dir_ + "/ro/sub: cannot create the output folder: " + erofs},
      {dir_ + "/a_file", dir_ + "/a_file: the output folder is a file, not a folder"},
      {dir_ + "/a_file/sub", dir_ + "/a_file/sub: cannot create the output folder"},
  };
  for (const Case& c : cases) {
    const ToolRun run = RunTool("cforb_run", RunArgs(root, c.out), dir_);
    EXPECT_EQ(run.exit_code, 1) << c.out << ": " << run.err;
    const std::string error = OnlyErrorLine(run);
    EXPECT_TRUE(Contains(error, "error: " + c.expected)) << error;
  }
}

TEST_F(FaultsTest, ReadOnlyDataRunsAndAReadOnlySyntheticCacheGivesOneLine) {
  TmpfsMount data(dir_ + "/data", "8m");
  MOUNT_OR_SKIP(data);
  const std::string root = LinkClip(data_, Range(0, 4), dir_ + "/data/kitti");
  ASSERT_TRUE(data.Remount(MS_RDONLY)) << std::strerror(errno);
  const ToolRun run = RunTool("cforb_run", RunArgs(root, dir_ + "/out"), dir_);
  EXPECT_EQ(run.exit_code, 0) << run.err;
  EXPECT_EQ(CountLines(dir_ + "/out/06.txt"), 4);

  // The synthetic dataset renders into its cache: a read-only, empty cache cannot take the render.
  const ToolRun synth = RunTool("cforb_run", {"--synth_frames=5", "--root=" + dir_ + "/data/cache",
                                              "--out=" + dir_ + "/synth_out", "--plots=false"},
                                dir_);
  EXPECT_EQ(synth.exit_code, 1) << synth.err;
  const std::string error = OnlyErrorLine(synth);
  EXPECT_TRUE(Contains(error, "error: " + dir_ + "/data/cache: cannot create the synthetic cache folder: " +
                                  std::strerror(EROFS)))
      << error;
}

// Real frames the recording broke (issue 14 item 5). t_err on segments of 5, 10, 20 m; the same first 41 frames at
// the full rate give 0.796 % (measured; docs/reliability.md).
double SequenceTErr(const std::string& out) {
  const std::string json = ReadWholeFile(out + "/summary.json");
  const size_t at = json.find("\"t_err_percent\": ");
  return at == std::string::npos ? -1.0 : std::strtod(json.c_str() + at + 17, nullptr);
}

std::vector<int> LostFrames(const std::string& out) {
  std::vector<int> lost;
  const auto lines = ReadLines(out + "/06_frames.csv");
  for (size_t i = 1; i < lines.size(); ++i) {
    std::vector<std::string> cells;
    std::stringstream row(lines[i]);
    for (std::string cell; std::getline(row, cell, ',');) cells.push_back(cell);
    if (cells.size() > 7 && cells[7] == "1") lost.push_back(static_cast<int>(i) - 1);
  }
  return lost;
}

TEST_F(FaultsTest, EveryOtherFrameDroppedIsSurvived) {
  const std::string root = LinkClip(data_, Range(0, 41, 2), dir_ + "/kitti");  // 10 Hz recording read at 5 Hz
  const ToolRun run = RunTool("cforb_run", RunArgs(root, dir_ + "/out"), dir_);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_TRUE(LostFrames(dir_ + "/out").empty());
  EXPECT_GT(SequenceTErr(dir_ + "/out"), 0.0);
  EXPECT_LT(SequenceTErr(dir_ + "/out"), 2.0);  // measured 1.368 %
}

TEST_F(FaultsTest, GapOfFiveFramesIsDetectedAndSurvived) {
  std::vector<int> frames = Range(0, 21);
  for (int i : Range(26, 36)) frames.push_back(i);  // 21..25 missing: times.txt jumps by 0.624 s
  const std::string root = LinkClip(data_, frames, dir_ + "/kitti");
  const ToolRun run = RunTool("cforb_run", RunArgs(root, dir_ + "/out"), dir_);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_TRUE(Contains(run.err, "warning: 06 frame 21 comes 0.624 s after frame 20 (6.0 frame periods): 5 frames "
                                "dropped"))
      << run.err;
  // Without telling the odometry about the gap, frame 21 was lost ("implausible translation 7.04 m") and t_err
  // was 24.1 %; with it, measured 0.915 %.
  EXPECT_TRUE(LostFrames(dir_ + "/out").empty());
  EXPECT_EQ(CountLines(dir_ + "/out/06.txt"), 31);
  EXPECT_LT(SequenceTErr(dir_ + "/out"), 1.5);
}

class StuckCameraTest : public FaultsTest, public ::testing::WithParamInterface<bool> {};

TEST_P(StuckCameraTest, RepeatedImagesAreMarkedLost) {
  const bool left_stuck = GetParam();
  std::vector<int> stuck = Range(0, 20);
  for (int i = 11; i <= 13; ++i) stuck[i] = 10;  // the driver repeats frame 10 three times
  const std::vector<int> moving = Range(0, 20);
  const std::string root = LinkClip(data_, left_stuck ? stuck : moving, left_stuck ? moving : stuck, moving,
                                    dir_ + "/kitti");
  const ToolRun run = RunTool("cforb_run", RunArgs(root, dir_ + "/out"), dir_);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_EQ(LostFrames(dir_ + "/out"), (std::vector<int>{11, 12, 13}));
  const std::string reason = std::string("stuck camera: ") + (left_stuck ? "left" : "right") +
                             " image identical to the previous frame's";
  EXPECT_TRUE(Contains(run.err, "warning: 06 frame 11 marked lost: " + reason)) << run.err;
  EXPECT_TRUE(Contains(ReadLines(dir_ + "/out/06_frames.csv").at(12), reason));
  EXPECT_LT(SequenceTErr(dir_ + "/out"), 2.0);
}

INSTANTIATE_TEST_SUITE_P(LeftAndRight, StuckCameraTest, ::testing::Values(true, false));

TEST_F(FaultsTest, SwappedCamerasStopWithOneLine) {
  const std::string root = LinkClip(data_, Range(0, 3), Range(0, 3), Range(0, 3), dir_ + "/kitti", /*swap=*/true);
  const ToolRun run = RunTool("cforb_run", RunArgs(root, dir_ + "/out"), dir_);
  EXPECT_EQ(run.exit_code, 1) << run.err;
  const std::string error = OnlyErrorLine(run);
  // Measured on frame 0: 295 stereo matches as given, 1040 with the images exchanged (325 / 1043 before FREAK's
  // integer boxes).
  EXPECT_TRUE(Contains(error, "error: sequence 06 frame 0: left and right images look swapped (negative "
                              "disparities: 295 stereo matches as given, 1040 with left and right exchanged)"))
      << error;
}

}  // namespace
}  // namespace cforb::testing
