#pragma once
// One persistent thread that runs tasks in the order they are submitted. Frame pipelining hands it each
// scan's own work: a thread started per frame (std::async) also started its own OpenMP team every frame.
#include <condition_variable>
#include <deque>
#include <functional>
#include <future>
#include <mutex>
#include <thread>

namespace sp {

class Worker {
 public:
  Worker();
  ~Worker();  // runs what is queued, then joins
  Worker(const Worker&) = delete;
  Worker& operator=(const Worker&) = delete;

  // Queues the task; the future is ready when it has run (an exception it throws is stored there).
  std::future<void> submit(std::function<void()> task);

 private:
  void loop();

  std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<std::packaged_task<void()>> queue_;
  bool stop_ = false;
  std::thread thread_;  // last: started once the members it reads exist
};

}  // namespace sp
