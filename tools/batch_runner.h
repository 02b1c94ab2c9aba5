#pragma once
// Running StereoOdometry over the configured sequences, several at a time, writing every frame's rows as it
// finishes and evaluating each sequence that has ground truth.
#include <atomic>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "cforb/io/stereo_sequence.h"
#include "tools/result_writers.h"
#include "tools/run_config.h"

namespace cforb::tools {

// What a run does besides the odometry: resuming, resource samples, stopping on a signal.
struct BatchOptions {
  // Keep sequences whose outputs in OUT are already complete: OUT/NN.done holds this run's frame count and
  // `config_text`, and NN.txt, NN_tum.txt and NN_frames.csv all hold every row. Those are read back and only
  // re-evaluated. Any other sequence is redone from its first frame. Off: every sequence is redone.
  bool resume = false;
  // The settings the rows depend on ("flag=value" lines), recorded in the marker: a marker written under other
  // settings does not count as complete.
  std::string config_text;
  // > 0: every this many frames (and at the last) a row of OUT/NN_resources.csv: frame, resident memory of the
  // process (kB; the whole process, so shared by sequences run with --jobs > 1), ms_total of that frame and the
  // median ms_total of the frames since the previous row, and the process CPU seconds so far.
  int resource_every = 0;
  // Polled after every frame: non-zero (a signal number) stops all sequences there, their rows kept.
  const std::atomic<int>* stop_signal = nullptr;
};

// RunSequences stopped by `stop_signal`; the message says where every unfinished sequence stopped.
class RunInterrupted : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Name of the completion marker of sequence `name` in OUT (written once all its rows are on disk).
std::string DoneMarkerName(const std::string& name);

// Runs the sequences on `config.jobs` threads (one sequence per thread at a time; every sequence's output only
// depends on its own frames, so the pose files are identical for any job count). Writes, per sequence NN, into
// `out_dir`: NN.txt, NN_tum.txt, NN_frames.csv (rows flushed as frames finish) and, with ground truth,
// NN_eval.json, NN_eval.txt and plots/. Returns results in the order of `sequences`.
std::vector<SequenceResult> RunSequences(const RunConfig& config,
                                         const std::vector<std::unique_ptr<StereoSequence>>& sequences,
                                         const std::string& out_dir, const BatchOptions& options = {});

}  // namespace cforb::tools
