// The persistent worker thread of frame pipelining: tasks run one after the other in submission order on
// one thread that is not the caller's, a task's exception reaches its future, and destruction runs what is
// still queued; and the loops it shares with the main thread (WorkShare).
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "common/work_share.hpp"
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

// WorkShare: a loop run by its owner and shared with a helper thread waiting in help(); every iteration
// runs once, on either thread, and the helper returns when the owner's task ends.
TEST(WorkShare, EveryIterationRunsOnceOnEitherThread) {
  sp::WorkShare share;
  share.begin();
  std::vector<std::thread::id> ran_on(100);
  std::vector<int> runs(100, 0);
  std::thread owner([&] {
    for (int loop = 0; loop < 2; ++loop)
      share.run(50, [&](int i) {
        const std::size_t slot = std::size_t(50 * loop + i);
        ++runs[slot];  // each slot is written by one iteration only
        ran_on[slot] = std::this_thread::get_id();
        std::this_thread::sleep_for(std::chrono::milliseconds(1));  // long enough for both threads to take some
      });
    share.end();
  });
  share.help();  // returns after end()
  owner.join();
  std::size_t by_helper = 0;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    EXPECT_EQ(runs[i], 1) << "iteration " << i;
    by_helper += ran_on[i] == std::this_thread::get_id() ? 1 : 0;
  }
  EXPECT_GT(by_helper, 0u) << "the helper took no iteration";
  EXPECT_LT(by_helper, runs.size()) << "the owner took no iteration";
}

TEST(WorkShare, AHelpersExceptionReachesTheOwnerAndTheLoopStillEnds) {
  sp::WorkShare share;
  share.begin();
  std::atomic<int> ran{0};
  std::string caught;
  std::thread owner([&] {
    try {
      share.run(50, [&](int i) {
        ++ran;
        std::this_thread::sleep_for(std::chrono::microseconds(100));
        if (i == 17) throw std::runtime_error("ring 17 failed");
      });
    } catch (const std::runtime_error& e) {
      caught = e.what();
    }
    share.end();
  });
  share.help();
  owner.join();
  EXPECT_EQ(caught, "ring 17 failed");
  EXPECT_EQ(ran.load(), 50);  // the other iterations still ran: the loop never waits for a lost one
}

TEST(WorkShare, WithoutAHelperTheOwnerRunsItAllAndHelpReturnsWhenNothingBegan) {
  sp::WorkShare share;
  share.help();  // no task began: returns at once
  int sum = 0;
  share.run(10, [&](int i) { sum += i; });
  EXPECT_EQ(sum, 45);
  share.begin();
  share.end();
  share.help();  // ended before the helper came: returns at once
}
