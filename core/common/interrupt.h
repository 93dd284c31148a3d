#pragma once

#include <stdexcept>

namespace vantage {

/// Ctrl-C (SIGINT) and SIGTERM as a request to stop, for the command-line tools: the handler
/// only records the signal; long steps poll InterruptRequested() where stopping is safe (a
/// stage boundary, a simulation tick), and the tool then removes what it had staged and exits
/// with 128 + the signal, as shells expect. A second signal at least 0.5 s after the first ends
/// the process at once (the default action); one sooner is the same request delivered twice
/// (timeout(1) signals the child, then its process group). A signal ignored at start stays
/// ignored.
void InstallInterruptHandlers();

/// Whether SIGINT or SIGTERM arrived since InstallInterruptHandlers().
bool InterruptRequested();

/// The signal that arrived, or 0.
int InterruptSignal();

/// Thrown where a tool stops on an interrupt; main() prints "interrupted" and exits with
/// 128 + InterruptSignal(), with no output written.
class Interrupted : public std::runtime_error {
 public:
  Interrupted() : std::runtime_error("interrupted") {}
};

}  // namespace vantage
