#include "cforb/features/worker.h"

#include <stdexcept>
#include <utility>

namespace cforb {

BackgroundWorker::BackgroundWorker() : thread_([this] { Loop(); }) {}

BackgroundWorker::~BackgroundWorker() {
  {
    std::unique_lock<std::mutex> lock(mutex_);
    done_.wait(lock, [this] { return !busy_; });
    stop_ = true;
  }
  wake_.notify_one();
  thread_.join();
}

void BackgroundWorker::Start(std::function<void()> job) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (busy_) throw std::logic_error("BackgroundWorker::Start: the previous job was not waited for");
    job_ = std::move(job);
    busy_ = true;
    error_ = nullptr;
  }
  wake_.notify_one();
}

void BackgroundWorker::Wait() {
  std::exception_ptr error;
  {
    std::unique_lock<std::mutex> lock(mutex_);
    done_.wait(lock, [this] { return !busy_; });
    std::swap(error, error_);
  }
  if (error) std::rethrow_exception(error);
}

void BackgroundWorker::Loop() {
  std::unique_lock<std::mutex> lock(mutex_);
  while (true) {
    wake_.wait(lock, [this] { return stop_ || (busy_ && job_); });
    if (stop_) return;
    std::function<void()> job = std::move(job_);
    job_ = nullptr;
    lock.unlock();
    std::exception_ptr error;
    try {
      job();
    } catch (...) {
      error = std::current_exception();
    }
    lock.lock();
    error_ = error;
    busy_ = false;
    done_.notify_all();
  }
}

void SplitInTwo(BackgroundWorker* worker, int n, int min_per_half, const std::function<void(int, int)>& fn) {
  if (worker == nullptr || n < 2 * min_per_half) {
    fn(0, n);
    return;
  }
  const int mid = n / 2;
  worker->Start([&fn, mid, n] { fn(mid, n); });
  try {
    fn(0, mid);
  } catch (...) {
    worker->Wait();  // the upper half must not outlive fn's captures
    throw;
  }
  worker->Wait();
}

}  // namespace cforb
