#pragma once
// One persistent background thread for the frontend's two-way parallel steps. Starting a std::thread per frame
// (as the left/right extraction did) costs a clone, a fresh stack and a join each frame; this thread waits on a
// condition variable between jobs instead.
#include <condition_variable>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>

namespace cforb {

class BackgroundWorker {
 public:
  BackgroundWorker();
  ~BackgroundWorker();  // waits for a running job, then stops the thread
  BackgroundWorker(const BackgroundWorker&) = delete;
  BackgroundWorker& operator=(const BackgroundWorker&) = delete;

  // Starts `job` on the worker thread; at most one job at a time (Wait() before the next Start()).
  void Start(std::function<void()> job);
  // Blocks until the started job has finished; rethrows what it threw.
  void Wait();

 private:
  void Loop();

  std::mutex mutex_;
  std::condition_variable wake_;
  std::condition_variable done_;
  std::function<void()> job_;
  bool busy_ = false;
  bool stop_ = false;
  std::exception_ptr error_;
  std::thread thread_;
};

// Calls fn(begin, end) on [0, n) split in two halves, the upper one on `worker` and the lower one on the caller,
// or fn(0, n) on the caller when worker is null or n < 2 * min_per_half.
void SplitInTwo(BackgroundWorker* worker, int n, int min_per_half, const std::function<void(int, int)>& fn);

}  // namespace cforb
