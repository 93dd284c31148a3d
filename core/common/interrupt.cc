#include "core/common/interrupt.h"

#include <csignal>

namespace vantage {
namespace {

volatile std::sig_atomic_t g_signal = 0;

extern "C" void OnInterrupt(int signal) {
  g_signal = signal;
  // The next one is not caught: a user who presses Ctrl-C twice means it.
  std::signal(signal, SIG_DFL);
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
