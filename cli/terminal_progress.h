#pragma once

#include <chrono>
#include <cstdio>
#include <string>

#include "core/common/interrupt.h"
#include "core/common/progress.h"

namespace vantage {

/// Progress on stderr: a single updating line on a terminal, plain lines otherwise.
/// Warnings always print, unless the sink is quiet and `warnings_when_quiet` is false.
/// It also carries Ctrl-C to the long steps: BeginStage() throws Interrupted once
/// InterruptRequested() (a stage starts on the main thread with no worker alive, and before
/// any output is moved into place), and StopRequested() tells the simulator to stop.
class TerminalProgress final : public ProgressSink {
 public:
  TerminalProgress(bool quiet, FILE* stream = stderr);
  void BeginStage(const std::string& stage, int64_t total) override;
  void Update(int64_t done) override;
  void EndStage(const std::string& summary) override;
  void Warn(const std::string& message) override;
  bool StopRequested() const override { return InterruptRequested(); }

 private:
  bool quiet_;
  bool tty_;
  FILE* stream_;
  std::string stage_;
  int64_t total_ = 0;
  std::chrono::steady_clock::time_point stage_start_;
  std::chrono::steady_clock::time_point last_draw_;
};

}  // namespace vantage
