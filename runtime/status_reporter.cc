#include "runtime/status_reporter.h"

#include <cstdio>

#include "formats/mavlink.h"

namespace vantage {

void StatusReporter::Queue(uint8_t severity, const std::string& line) {
  if (send_) send_(severity, line);
  ++lines_;
}

void StatusReporter::Update(const std::vector<ViewpointRecord>& records) {
  if (outcomes_.size() != records.size()) {
    outcomes_.assign(records.size(), ViewpointOutcome::kPending);
    reasons_.assign(records.size(), std::string());
  }
  for (size_t i = 0; i < records.size(); ++i) {
    const ViewpointRecord& r = records[i];
    if (r.outcome == outcomes_[i] && r.reason == reasons_[i]) continue;
    outcomes_[i] = r.outcome;
    reasons_[i] = r.reason;
    if (r.outcome == ViewpointOutcome::kPending) continue;  // Put back for the revisit round.
    Queue(r.outcome == ViewpointOutcome::kSkipped ? mavlink::kMavSeverityWarning
                                                  : mavlink::kMavSeverityInfo,
          ViewpointStatusLine(r));
  }
}

void StatusReporter::Finish(const MissionExecutorSummary& summary, bool mission_done) {
  char line[160];
  std::snprintf(line, sizeof(line), "vantage: %s: %d/%d viewpoints visited, %d skipped",
                mission_done ? "mission done" : "stopped", summary.viewpoints_visited,
                summary.viewpoints_total, summary.viewpoints_skipped);
  Queue(mission_done ? mavlink::kMavSeverityNotice : mavlink::kMavSeverityWarning, line);
}

}  // namespace vantage
