#include "core/common/worker_thread.h"

#include <system_error>
#include <utility>

namespace vantage {

WorkerThread::~WorkerThread() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  changed_.notify_all();
  if (thread_.joinable()) thread_.join();
}

bool WorkerThread::Start(std::function<void()> job) {
  std::unique_lock<std::mutex> lock(mutex_);
  if (failed_) return false;
  if (!thread_.joinable()) {
    try {
      thread_ = std::thread(&WorkerThread::Loop, this);
    } catch (const std::system_error&) {
      failed_ = true;
      return false;
    }
  }
  job_ = std::move(job);
  busy_ = true;
  lock.unlock();
  changed_.notify_all();
  return true;
}

void WorkerThread::Wait() {
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait(lock, [this] { return !busy_; });
}

void WorkerThread::Loop() {
  std::unique_lock<std::mutex> lock(mutex_);
  while (true) {
    changed_.wait(lock, [this] { return stop_ || busy_; });
    if (!busy_) return;  // Stopped with no job waiting.
    std::function<void()> job = std::move(job_);
    job_ = nullptr;
    lock.unlock();
    job();
    lock.lock();
    busy_ = false;
    changed_.notify_all();
  }
}

}  // namespace vantage
