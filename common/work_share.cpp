#include "common/work_share.hpp"

namespace sp {

void WorkShare::begin() {
  std::lock_guard<std::mutex> lock(mutex_);
  open_ = true;
}

void WorkShare::end() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    open_ = false;
  }
  changed_.notify_all();
}

void WorkShare::take_iterations(std::unique_lock<std::mutex>& lock) {
  // Called and left locked; each iteration runs unlocked. The body stays valid: run() waits for every
  // iteration claimed before it lets the loop go.
  while (has_unclaimed()) {
    const std::function<void(int)>& body = *body_;
    const int i = next_++;
    lock.unlock();
    std::exception_ptr failed;
    try {
      body(i);
    } catch (...) {
      failed = std::current_exception();
    }
    lock.lock();
    if (failed && !failure_) failure_ = failed;
    if (++finished_ == n_) changed_.notify_all();
  }
}

void WorkShare::run(int n, const std::function<void(int)>& body) {
  if (n <= 0) return;
  std::unique_lock<std::mutex> lock(mutex_);
  body_ = &body, n_ = n, next_ = 0, finished_ = 0, failure_ = nullptr;
  changed_.notify_all();
  take_iterations(lock);
  changed_.wait(lock, [this] { return finished_ == n_; });
  body_ = nullptr;
  if (std::exception_ptr failed = std::exchange(failure_, nullptr)) std::rethrow_exception(failed);
}

void WorkShare::help() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    changed_.wait(lock, [this] { return !open_ || has_unclaimed(); });
    if (!has_unclaimed()) return;  // ended
    take_iterations(lock);
  }
}

}  // namespace sp
