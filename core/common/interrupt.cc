#include "core/common/interrupt.h"

#include <time.h>

#include <csignal>

namespace vantage {
namespace {

volatile std::sig_atomic_t g_signal = 0;
// When the first signal arrived, in milliseconds of CLOCK_MONOTONIC (clock_gettime is
// async-signal-safe).
volatile std::sig_atomic_t g_first_ms = 0;

// A second signal within this time of the first is the same request delivered twice (timeout(1)
// signals the child and then its whole process group); a later one means "now" [ms].
constexpr long kRepeatMs = 500;

long NowMs() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<long>(ts.tv_sec % 1000000) * 1000 + ts.tv_nsec / 1000000;
}

extern "C" void OnInterrupt(int signal) {
  if (g_signal == 0) {
    g_signal = signal;
    g_first_ms = static_cast<std::sig_atomic_t>(NowMs());
    return;
  }
  if (NowMs() - g_first_ms >= kRepeatMs) {
    // Asked again: the user means it. The default action ends the process.
    std::signal(signal, SIG_DFL);
    std::raise(signal);
  }
}

}  // namespace

void InstallInterruptHandlers() {
  for (const int signal : {SIGINT, SIGTERM}) {
    // A signal the process was started with ignored (a background job of a shell without job
    // control ignores SIGINT) stays ignored, as POSIX tools do.
    if (std::signal(signal, OnInterrupt) == SIG_IGN) std::signal(signal, SIG_IGN);
  }
}

bool InterruptRequested() { return g_signal != 0; }

int InterruptSignal() { return static_cast<int>(g_signal); }

}  // namespace vantage
