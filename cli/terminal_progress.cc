#include "cli/terminal_progress.h"

#include <unistd.h>

namespace vantage {

TerminalProgress::TerminalProgress(bool quiet, FILE* stream)
    : quiet_(quiet), tty_(::isatty(::fileno(stream)) != 0), stream_(stream) {}

void TerminalProgress::BeginStage(const std::string& stage, int64_t total) {
  if (InterruptRequested()) throw Interrupted();
  stage_ = stage;
  total_ = total;
  stage_start_ = last_draw_ = std::chrono::steady_clock::now();
  if (quiet_) return;
  if (tty_) {
    std::fprintf(stream_, "\r\033[K%s ...", stage.c_str());
  } else {
    std::fprintf(stream_, "%s ...\n", stage.c_str());
  }
  std::fflush(stream_);
}

void TerminalProgress::Update(int64_t done) {
  if (quiet_ || !tty_) return;
  const auto now = std::chrono::steady_clock::now();
  if (now - last_draw_ < std::chrono::milliseconds(100)) return;
  last_draw_ = now;
  if (total_ > 0) {
    std::fprintf(stream_, "\r\033[K%s %lld/%lld (%d%%)", stage_.c_str(),
                 static_cast<long long>(done), static_cast<long long>(total_),
                 static_cast<int>(100 * done / total_));
  } else {
    std::fprintf(stream_, "\r\033[K%s %lld", stage_.c_str(), static_cast<long long>(done));
  }
  std::fflush(stream_);
}

void TerminalProgress::EndStage(const std::string& summary) {
  if (quiet_) return;
  const double s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - stage_start_).count();
  std::fprintf(stream_, "%s%s: %s (%.2f s)\n", tty_ ? "\r\033[K" : "", stage_.c_str(),
               summary.empty() ? "done" : summary.c_str(), s);
  std::fflush(stream_);
}

void TerminalProgress::Warn(const std::string& message) {
  std::fprintf(stream_, "%svantage: warning: %s\n", tty_ && !quiet_ ? "\r\033[K" : "",
               message.c_str());
  std::fflush(stream_);
}

}  // namespace vantage
