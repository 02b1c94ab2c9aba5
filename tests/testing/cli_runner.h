#pragma once
// Running the real command-line tools from tests: exit code, stdout and stderr of one invocation, plus the helpers
// the bad-input and determinism tests share to build small KITTI-layout datasets in temp folders. Every tool test
// (tests/cli, tests/eval, tests/synth) runs its tool through RunTool, so a change to how tools are run is made once.
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace cforb::testing {

struct ToolRun {
  int exit_code = -1;  // 124 when `timeout` killed it; 128+N for signal N
  std::string out;
  std::string err;
  std::vector<std::string> ErrLines() const {
    std::vector<std::string> lines;
    std::istringstream in(err);
    for (std::string line; std::getline(in, line);) {
      if (!line.empty()) lines.push_back(line);
    }
    return lines;
  }
};

inline bool Contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// A tool that cannot run: exit 1 and exactly one stderr line, "error: ..." naming `names` (the flag or the file).
// `context` says which case failed.
inline void ExpectOneErrorLine(const ToolRun& run, const std::string& names, const std::string& context) {
  EXPECT_EQ(run.exit_code, 1) << context << "\n" << run.err;
  const std::vector<std::string> lines = run.ErrLines();
  ASSERT_EQ(lines.size(), 1u) << context << ":\n" << run.err;
  EXPECT_EQ(lines[0].rfind("error: ", 0), 0u) << lines[0];
  EXPECT_TRUE(Contains(lines[0], names)) << names << " not in: " << lines[0];
}

inline std::string ReadWholeFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

inline std::string ToolsDir() {
  const char* dir = std::getenv("CFORB_TOOLS_DIR");
  return dir == nullptr ? "" : dir;
}

inline std::string ShellQuote(const std::string& arg) {
  std::string quoted = "'";
  for (char c : arg) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}

// Runs CFORB_TOOLS_DIR/<tool> with `args` (no shell expansion), stdout/stderr captured via files in `scratch`.
// A hung tool is killed after `timeout_s` so a regression shows as exit 124, not as a stuck CI job.
inline ToolRun RunTool(const std::string& tool, const std::vector<std::string>& args, const std::string& scratch,
                       int timeout_s = 240) {
  const std::string out_path = scratch + "/" + tool + ".stdout";
  const std::string err_path = scratch + "/" + tool + ".stderr";
  std::string command = "timeout " + std::to_string(timeout_s) + " " + ShellQuote(ToolsDir() + "/" + tool);
  for (const auto& arg : args) command += " " + ShellQuote(arg);
  command += " >" + ShellQuote(out_path) + " 2>" + ShellQuote(err_path) + " </dev/null";
  const int status = std::system(command.c_str());
  ToolRun run;
  if (status != -1 && WIFEXITED(status)) run.exit_code = WEXITSTATUS(status);
  run.out = ReadWholeFile(out_path);
  run.err = ReadWholeFile(err_path);
  return run;
}

inline std::vector<std::string> ReadLines(const std::string& path) {
  std::vector<std::string> lines;
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

inline void WriteFile(const std::string& path, const std::string& contents) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << contents;
}

// The first `count` lines of `src` written to `dst`.
inline void CopyHead(const std::string& src, const std::string& dst, int count) {
  std::string contents;
  const auto lines = ReadLines(src);
  for (int i = 0; i < count && i < static_cast<int>(lines.size()); ++i) contents += lines[i] + "\n";
  WriteFile(dst, contents);
}

inline std::string KittiFrameName(int i) {
  char name[16];
  std::snprintf(name, sizeof(name), "%06d.png", i);
  return name;
}

// Copies frames [0, frames) of DATA/<kitti_dir>/sequences/<seq> (image folders `left`/`right`, calib.txt,
// times.txt, poses/<seq>.txt cut to the same length) into DST/sequences/<seq>; returns DST. Real files are copied,
// not linked, because the tests then break them.
inline std::string CopyKittiClip(const std::string& data_root, const std::string& kitti_dir, const std::string& seq,
                                 int frames, const std::string& dst, const std::string& left = "image_0",
                                 const std::string& right = "image_1") {
  namespace fs = std::filesystem;
  const fs::path src = fs::path(data_root) / kitti_dir / "sequences" / seq;
  const fs::path out = fs::path(dst) / "sequences" / seq;
  for (const auto& side : {left, right}) {
    fs::create_directories(out / side);
    for (int i = 0; i < frames; ++i) fs::copy_file(src / side / KittiFrameName(i), out / side / KittiFrameName(i));
  }
  fs::copy_file(src / "calib.txt", out / "calib.txt");
  if (fs::exists(src / "times.txt")) {
    CopyHead((src / "times.txt").string(), (out / "times.txt").string(), frames);
  } else {  // the kitti_color clips come without times.txt: KITTI's 10 Hz
    std::string times;
    for (int i = 0; i < frames; ++i) times += std::to_string(0.1 * i) + "\n";
    WriteFile((out / "times.txt").string(), times);
  }
  fs::create_directories(fs::path(dst) / "poses");
  CopyHead((fs::path(data_root) / kitti_dir / "poses" / (seq + ".txt")).string(),
           (fs::path(dst) / "poses" / (seq + ".txt")).string(), frames);
  return dst;
}

}  // namespace cforb::testing
