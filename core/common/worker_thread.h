#pragma once

#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>

namespace vantage {

/// One helper thread that runs one job at a time. It is created by the first Start() and kept
/// until destruction, so a caller that splits work every tick (the occupancy map's ray walkers)
/// does not pay for a new thread each time. Never throws: when the thread cannot be created,
/// Start() returns false and the caller does the job itself.
class WorkerThread {
 public:
  WorkerThread() = default;
  ~WorkerThread();
  WorkerThread(const WorkerThread&) = delete;
  WorkerThread& operator=(const WorkerThread&) = delete;

  /// Hands `job` to the helper thread. False, with nothing started, when the thread cannot be
  /// created (then and on every later call). The caller must Wait() before the next Start().
  bool Start(std::function<void()> job);
  /// Blocks until the job of the last successful Start() has finished; returns at once if none
  /// is running.
  void Wait();

 private:
  void Loop();

  std::mutex mutex_;
  std::condition_variable changed_;
  std::function<void()> job_;
  bool busy_ = false;
  bool stop_ = false;
  bool failed_ = false;
  std::thread thread_;
};

}  // namespace vantage
