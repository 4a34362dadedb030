#pragma once
// Loops of independent iterations that the thread running them shares with one helper thread that would
// otherwise wait. Frame pipelining: the main thread, once it has mapped its scan, helps with the next scan's
// work on the worker thread (the rings of its feature extraction) instead of waiting for it to end. Which
// thread runs an iteration never changes a result: each writes only its own slot.
#include <condition_variable>
#include <exception>
#include <functional>
#include <mutex>
#include <utility>

namespace sp {

class WorkShare {
 public:
  // Helper side, before the task is handed to its owner: help() waits for the task's loops until end().
  void begin();
  // Owner side, when the task has no more loops (also on failure: the helper must not wait for ever).
  void end();
  // Owner side: body(i) for every i in [0, n), each once, on this thread and on the helper's while it is in
  // help(); returns once all have run and rethrows the first exception of either thread.
  void run(int n, const std::function<void(int)>& body);
  // Helper side: runs iterations of the owner's loops as they come, until end(); at once without begin().
  void help();

 private:
  void take_iterations(std::unique_lock<std::mutex>& lock);
  bool has_unclaimed() const { return body_ != nullptr && next_ < n_; }

  std::mutex mutex_;
  std::condition_variable changed_;
  bool open_ = false;
  const std::function<void(int)>* body_ = nullptr;  // the loop being run, or none
  int n_ = 0, next_ = 0, finished_ = 0;
  std::exception_ptr failure_;
};

}  // namespace sp
