#pragma once

// What vantage-fly tells the operator's ground station while it flies (docs/onboard.md,
// "Status lines"): each viewpoint's outcome as it becomes known, and the mission's end, as
// MAVLink STATUSTEXT lines through the vehicle adapter (MavlinkVehicle::QueueStatusText).

#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "core/flight/mission_executor.h"

namespace vantage {

/// Watches the executor's viewpoint records and queues a status line
/// (ViewpointStatusLine) on the adapter for every record whose outcome or reason changed
/// since the last line: a capture (visited, adapted or relocated) as info, a skip as a warning.
/// A viewpoint skipped and then captured on the revisit round gets both lines.
class StatusReporter {
 public:
  /// `send(severity, line)` takes each line (MAV_SEVERITY: 4 warning, 5 notice, 6 info).
  using Send = std::function<void(uint8_t severity, const std::string& line)>;
  explicit StatusReporter(Send send) : send_(std::move(send)) {}

  /// Call after each tick with MissionExecutor::viewpoint_records().
  void Update(const std::vector<ViewpointRecord>& records);

  /// The mission's end: "vantage: mission done: 12/14 viewpoints visited, 2 skipped" (notice),
  /// or "vantage: stopped: ..." when it did not finish.
  void Finish(const MissionExecutorSummary& summary, bool mission_done);

  /// Lines queued so far.
  int lines() const { return lines_; }

 private:
  void Queue(uint8_t severity, const std::string& line);

  Send send_;
  std::vector<ViewpointOutcome> outcomes_;
  std::vector<std::string> reasons_;
  int lines_ = 0;
};

}  // namespace vantage
