#pragma once

#include <cstdint>
#include <string>

namespace vantage {

/// Receives progress of long-running steps. The planner and simulator report through it;
/// the CLI decides how it looks (an updating line on a terminal, plain lines otherwise,
/// nothing with --quiet). Implementations must be cheap: Update() may be called often.
class ProgressSink {
 public:
  virtual ~ProgressSink() = default;
  /// A new stage starts; `total` is the number of work items, or 0 when unknown.
  virtual void BeginStage(const std::string& stage, int64_t total) = 0;
  /// `done` of the stage's `total` items are finished.
  virtual void Update(int64_t done) = 0;
  /// The current stage is finished; `summary` is a short human-readable result.
  virtual void EndStage(const std::string& summary) = 0;
  /// A warning the user should read even when nothing else is shown.
  virtual void Warn(const std::string& message) = 0;
  /// Whether the user asked to stop (Ctrl-C). Long loops that can stop cleanly (the
  /// simulator's) poll it and return early with what they have, marked as interrupted.
  virtual bool StopRequested() const { return false; }
};

/// Discards everything except warnings, which it also discards. Used by tests and --quiet.
class NullProgress final : public ProgressSink {
 public:
  void BeginStage(const std::string&, int64_t) override {}
  void Update(int64_t) override {}
  void EndStage(const std::string&) override {}
  void Warn(const std::string&) override {}
};

}  // namespace vantage
