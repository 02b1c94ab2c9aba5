#include "tools/result_writers.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <sstream>

#include "cforb/eval/plots.h"
#include "cforb/eval/report.h"
#include "cforb/io/error.h"
#include "cforb/io/tsukuba.h"

namespace fs = std::filesystem;

namespace cforb::tools {
namespace {

KittiMetricOptions MetricOptions(const RunConfig& config) {
  KittiMetricOptions options;
  if (!config.eval_lengths.empty()) options.lengths = config.eval_lengths;
  options.step = config.eval_step;
  // The per-speed bins need the frame period: the sequence's own for Tsukuba (30 fps real, 10 Hz synthetic).
  if (config.dataset == "tsukuba") options.frame_period_s = 1.0 / TsukubaFrameRate(config.root, config.tsukuba_fps);
  return options;
}

EvalNumbers Numbers(const KittiEvaluation& evaluation) {
  EvalNumbers numbers;
  numbers.segments = evaluation.segments;
  numbers.valid = evaluation.segments > 0;
  numbers.t_err_percent = evaluation.t_err_percent;
  numbers.r_err_deg_per_m = evaluation.r_err_deg_per_m;
  if (!numbers.valid) numbers.note = "no segment of the evaluation lengths fits the ground-truth path";
  return numbers;
}

}  // namespace

const char* const kFramesCsvHeader =
    "frame,timestamp,keypoints_left,keypoints_right,stereo_matches,circular_matches,inliers,lost,window_refined,"
    "ms_load,ms_detect,ms_describe,ms_stereo,ms_circular,ms_frontend,ms_solver,ms_window,ms_offset,ms_total,"
    "disparity_offset_px,lost_reason";

std::string FramesCsvRow(const OdometryStats& s, double ms_load) {
  std::string reason = s.lost_reason;
  std::replace(reason.begin(), reason.end(), ',', ';');
  std::replace(reason.begin(), reason.end(), '"', '\'');
  std::ostringstream row;
  row << s.frame << ',' << Fixed(s.timestamp, 6) << ',' << s.frontend.keypoints_left << ','
      << s.frontend.keypoints_right << ',' << s.frontend.stereo_matches << ',' << s.frontend.circular_matches << ','
      << s.inliers << ',' << (s.lost ? 1 : 0) << ',' << (s.window_refined ? 1 : 0) << ',' << Fixed(ms_load, 3)
      << ',' << Fixed(s.frontend.ms_detect, 3) << ',' << Fixed(s.frontend.ms_describe, 3) << ','
      << Fixed(s.frontend.ms_stereo, 3) << ',' << Fixed(s.frontend.ms_circular, 3) << ','
      << Fixed(s.ms.frontend, 3) << ',' << Fixed(s.ms.solver, 3) << ',' << Fixed(s.ms.window, 3) << ','
      << Fixed(s.ms.offset, 3) << ',' << Fixed(s.ms.total, 3) << ',' << Fixed(s.disparity_offset_px, 4) << ','
      << reason;
  return row.str();
}

namespace {

// Writes all of `text` to `fd`; false with errno set when the kernel refuses part of it.
bool WriteAll(int fd, const std::string& text) {
  size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      if (n == 0) errno = ENOSPC;
      return false;
    }
    done += static_cast<size_t>(n);
  }
  return true;
}

}  // namespace

RowFile::RowFile(const std::string& path) : path_(path) {
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) ThrowInputError(path, 0, std::string("cannot write: ") + std::strerror(errno));
}

RowFile::~RowFile() {
  if (fd_ >= 0) ::close(fd_);
}

void RowFile::Write(const std::string& line) {
  if (fd_ < 0) ThrowInputError(path_, 0, "write after close");
  const std::string row = line + '\n';
  if (!WriteAll(fd_, row)) {
    const int error = errno;
    // A short write leaves part of a row: cut it off so the file still ends on a whole row. Best effort: the
    // write's own error is the one reported.
    if (::ftruncate(fd_, bytes_) == 0) ::lseek(fd_, bytes_, SEEK_SET);
    ThrowInputError(path_, 0, std::string("write failed: ") + std::strerror(error));
  }
  bytes_ += static_cast<long long>(row.size());
}

void RowFile::Close() {
  if (fd_ < 0) return;
  const int result = ::close(fd_);
  fd_ = -1;
  if (result != 0) ThrowInputError(path_, 0, std::string("write failed: ") + std::strerror(errno));
}

void WriteTextFile(const std::string& path, const std::string& text) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) ThrowInputError(path, 0, std::string("cannot write: ") + std::strerror(errno));
  const bool written = WriteAll(fd, text);
  int error = errno;
  const bool closed = ::close(fd) == 0;
  if (written && !closed) error = errno;
  if (!written || !closed) ThrowInputError(path, 0, std::string("cannot write: ") + std::strerror(error));
}

EvalNumbers EvaluateAndReport(const RunConfig& config, const std::string& name, const Trajectory& est,
                              const Trajectory& gt, const std::string& out_dir,
                              std::optional<SequenceEvaluation>* evaluation) {
  EvalNumbers numbers;
  if (est.size() != gt.size()) {
    numbers.note = "not evaluated: " + std::to_string(est.size()) + " poses against " + std::to_string(gt.size()) +
                   " ground-truth poses";
    return numbers;
  }
  const SequenceEvaluation sequence = EvaluateSequence(name, gt, est, MetricOptions(config));
  const KittiEvaluation pooled = PoolEvaluations({sequence});
  WriteTextFile(out_dir + "/" + name + "_eval.json", FormatEvaluationJson(pooled) + "\n");
  WriteTextFile(out_dir + "/" + name + "_eval.txt", FormatEvaluationTable(pooled));
  numbers = Numbers(pooled);
  if (config.plots) {
    const PlotResult plots = WriteEvaluationPlots(pooled, out_dir + "/plots");
    if (!plots.plotted) std::fprintf(stderr, "warning: %s\n", plots.message.c_str());
  }
  if (evaluation != nullptr) *evaluation = sequence;
  return numbers;
}

EvalNumbers PooledEval(const RunConfig& config, const std::vector<SequenceResult>& results,
                       const std::string& out_dir) {
  std::vector<SequenceEvaluation> sequences;
  for (const SequenceResult& r : results) {
    if (r.evaluation) sequences.push_back(*r.evaluation);
  }
  if (sequences.empty()) return EvalNumbers{false, 0.0, 0.0, 0, "no ground truth"};
  const KittiEvaluation pooled = PoolEvaluations(sequences);
  if (sequences.size() > 1) {
    WriteTextFile(out_dir + "/all_eval.json", FormatEvaluationJson(pooled) + "\n");
    WriteTextFile(out_dir + "/all_eval.txt", FormatEvaluationTable(pooled));
    if (config.plots) {
      const PlotResult plots = WriteEvaluationPlots(pooled, out_dir + "/plots");
      if (!plots.plotted) std::fprintf(stderr, "warning: %s\n", plots.message.c_str());
    }
  }
  return Numbers(pooled);
}

void EnsureWritableDir(const std::string& dir) {
  std::error_code error;
  if (fs::exists(dir, error) && !fs::is_directory(dir, error)) {
    ThrowInputError(dir, 0, "the output folder is a file, not a folder");
  }
  fs::create_directories(dir, error);
  if (error || !fs::is_directory(dir)) {
    ThrowInputError(dir, 0, "cannot create the output folder: " + (error ? error.message() : "not a folder"));
  }
  const std::string probe = (fs::path(dir) / ".cforb_write_test").string();
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) ThrowInputError(dir, 0, std::string("output folder is not writable: ") + std::strerror(errno));
  const bool written = WriteAll(fd, "x");
  const int write_error = errno;
  ::close(fd);
  fs::remove(probe, error);
  if (!written) ThrowInputError(dir, 0, std::string("output folder is not writable: ") + std::strerror(write_error));
}

long ResidentKb() {
  std::ifstream status("/proc/self/status");
  for (std::string line; std::getline(status, line);) {
    if (line.rfind("VmRSS:", 0) == 0) return std::strtol(line.c_str() + 6, nullptr, 10);
  }
  return 0;
}

double Median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  const size_t mid = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + mid, values.end());
  double median = values[mid];
  if (values.size() % 2 == 0) median = 0.5 * (median + *std::max_element(values.begin(), values.begin() + mid));
  return median;
}

std::string Fixed(double value, int digits) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.*f", digits, value);
  return buffer;
}

}  // namespace cforb::tools
