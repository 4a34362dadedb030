// The persistent worker thread of frame pipelining: tasks run one after the other in submission order on
// one thread that is not the caller's, a task's exception reaches its future, and destruction runs what is
// still queued.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <thread>
#include <vector>

#include "common/worker.hpp"

TEST(Worker, RunsTasksInOrderOnOneOtherThread) {
  std::vector<int> order;
  std::vector<std::thread::id> threads;
  std::vector<std::future<void>> done;
  {
    sp::Worker worker;
    for (int i = 0; i < 50; ++i)
      done.push_back(worker.submit([&, i] {
        order.push_back(i);  // only the worker writes: no lock needed if the tasks never overlap
        threads.push_back(std::this_thread::get_id());
      }));
    done.back().get();
    ASSERT_EQ(order.size(), 50u);
    for (int i = 0; i < 50; ++i) EXPECT_EQ(order[std::size_t(i)], i);
    for (const std::thread::id& id : threads) {
      EXPECT_EQ(id, threads.front());
      EXPECT_NE(id, std::this_thread::get_id());
    }
  }
}

TEST(Worker, AnExceptionReachesItsFutureAndLaterTasksStillRun) {
  sp::Worker worker;
  std::future<void> failing = worker.submit([] { throw std::runtime_error("scan 7 is corrupt"); });
  int ran = 0;
  std::future<void> after = worker.submit([&] { ++ran; });
  try {
    failing.get();
    FAIL() << "the exception was lost";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "scan 7 is corrupt");
  }
  after.get();
  EXPECT_EQ(ran, 1);
}

TEST(Worker, DestructionRunsWhatIsQueued) {
  std::atomic<int> ran{0};
  {
    sp::Worker worker;
    worker.submit([&] {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      ++ran;
    });
    for (int i = 0; i < 9; ++i) worker.submit([&] { ++ran; });
  }  // the first task still sleeps here; the destructor waits for all ten
  EXPECT_EQ(ran.load(), 10);
}
