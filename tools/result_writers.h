#pragma once
// What one run of a sequence produced (the estimate, per-frame stats, the evaluation) and the files it is written
// to: the per-frame rows (NN.txt, NN_tum.txt, NN_frames.csv) and the evaluation reports (NN_eval.*, all_eval.*,
// plots/).
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include "cforb/eval/kitti_metric.h"
#include "cforb/io/trajectory_io.h"
#include "cforb/odometry/stereo_odometry.h"
#include "tools/run_config.h"

namespace cforb::tools {

struct EvalNumbers {
  bool valid = false;
  double t_err_percent = 0.0;
  double r_err_deg_per_m = 0.0;
  int segments = 0;
  std::string note;  // why it is not valid
};

struct SequenceResult {
  std::string name;
  Trajectory world_from_cam;
  std::vector<OdometryStats> stats;
  std::optional<Trajectory> ground_truth;
  EvalNumbers eval;
  std::optional<SequenceEvaluation> evaluation;  // with ground truth; pooled across sequences by PooledEval
  int lost_frames = 0;
  double median_ms_total = 0.0;  // Track() wall time, images already loaded
};

// A result file written one row at a time, each row by one write(2) of the whole line: a run killed at any point
// (even SIGKILL) leaves every finished row and no torn last line. A failed write (a full disk) is cut back to the
// last whole row and throws InputError "FILE: write failed: <errno text>", so the rows before it stay.
class RowFile {
 public:
  explicit RowFile(const std::string& path);
  ~RowFile();
  RowFile(const RowFile&) = delete;
  RowFile& operator=(const RowFile&) = delete;
  void Write(const std::string& line);
  // Closes the file; throws InputError when the kernel reports a late write error.
  void Close();

 private:
  std::string path_;
  int fd_ = -1;
  long long bytes_ = 0;  // length of the whole rows written so far
};

// NN_frames.csv: its header and one row per frame (`ms_load`: the time to read the frame's images).
extern const char* const kFramesCsvHeader;
std::string FramesCsvRow(const OdometryStats& stats, double ms_load);

// Evaluates one sequence with the config's lengths/step; writes OUT/NN_eval.json, OUT/NN_eval.txt and, with
// config.plots, OUT/plots/NN_*.png. A pose-count mismatch or a failed plot becomes `note`, not an exception.
EvalNumbers EvaluateAndReport(const RunConfig& config, const std::string& name, const Trajectory& est,
                              const Trajectory& gt, const std::string& out_dir,
                              std::optional<SequenceEvaluation>* evaluation = nullptr);
// Pooled evaluation of several sequences (segments of all of them averaged together, as the devkit does).
// With config.plots and more than one evaluated sequence, also writes OUT/plots/all_*.png.
EvalNumbers PooledEval(const RunConfig& config, const std::vector<SequenceResult>& results,
                       const std::string& out_dir);

// Writes `text` to `path`. Throws InputError "FILE: cannot write: <errno text>" when it cannot be written.
void WriteTextFile(const std::string& path, const std::string& text);
// Creates `dir` (and parents) and checks a file can be written there. Throws InputError naming it.
void EnsureWritableDir(const std::string& dir);
double Median(std::vector<double> values);
// Resident set size of this process, kB (VmRSS of /proc/self/status; 0 where that cannot be read).
long ResidentKb();
// "12.34" style fixed formatting.
std::string Fixed(double value, int digits);

}  // namespace cforb::tools
