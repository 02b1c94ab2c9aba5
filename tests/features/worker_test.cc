// BackgroundWorker and SplitInTwo (cforb/features/worker.h): every index visited once, jobs in sequence on one
// persistent thread, exceptions carried back to the caller.
#include "cforb/features/worker.h"

#include <atomic>
#include <future>
#include <stdexcept>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

namespace cforb {
namespace {

TEST(BackgroundWorker, RunsJobsInSequenceOnOneThread) {
  BackgroundWorker worker;
  std::vector<std::thread::id> ids;
  int sum = 0;
  for (int k = 1; k <= 100; ++k) {
    worker.Start([&, k] {
      ids.push_back(std::this_thread::get_id());
      sum += k;
    });
    worker.Wait();
  }
  EXPECT_EQ(sum, 5050);
  ASSERT_EQ(ids.size(), 100u);
  for (const std::thread::id& id : ids) EXPECT_EQ(id, ids[0]);
  EXPECT_NE(ids[0], std::this_thread::get_id());
}

TEST(BackgroundWorker, WaitRethrowsAndTheWorkerStaysUsable) {
  BackgroundWorker worker;
  worker.Start([] { throw std::runtime_error("job failed"); });
  EXPECT_THROW(worker.Wait(), std::runtime_error);
  int ran = 0;
  worker.Start([&] { ran = 1; });
  worker.Wait();
  EXPECT_EQ(ran, 1);
  // A job that cannot finish before the second Start(), so that the refusal does not depend on timing.
  std::promise<void> release;
  std::shared_future<void> released = release.get_future().share();
  worker.Start([released] { released.wait(); });
  EXPECT_THROW(worker.Start([] {}), std::logic_error);  // the previous job was not waited for
  release.set_value();
  worker.Wait();
}

TEST(SplitInTwo, CoversEveryIndexOnce) {
  BackgroundWorker worker;
  for (int n : {0, 1, 127, 128, 1001}) {
    std::vector<std::atomic<int>> visits(n);
    std::atomic<int> calls{0};
    SplitInTwo(&worker, n, 64, [&](int begin, int end) {
      ++calls;
      for (int i = begin; i < end; ++i) ++visits[i];
    });
    for (int i = 0; i < n; ++i) EXPECT_EQ(visits[i].load(), 1) << n << " " << i;
    EXPECT_EQ(calls.load(), n >= 128 ? 2 : 1) << n;  // below 2 x 64 items the caller does it alone
  }
  int serial_calls = 0;
  SplitInTwo(nullptr, 1000, 64, [&](int begin, int end) {
    ++serial_calls;
    EXPECT_EQ(begin, 0);
    EXPECT_EQ(end, 1000);
  });
  EXPECT_EQ(serial_calls, 1);
}

}  // namespace
}  // namespace cforb
