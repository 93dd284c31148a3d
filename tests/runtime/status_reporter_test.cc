// StatusReporter: the viewpoints' outcomes as status lines for the ground station.
#include "runtime/status_reporter.h"

#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "formats/mavlink.h"

namespace vantage {
namespace {

struct Sent {
  std::vector<uint8_t> severities;
  std::vector<std::string> lines;
  StatusReporter::Send sink() {
    return [this](uint8_t severity, const std::string& line) {
      severities.push_back(severity);
      lines.push_back(line);
    };
  }
};

TEST(StatusReporterTest, TellsEachOutcomeOnceAndAgainWhenItChanges) {
  Sent sent;
  StatusReporter reporter(sent.sink());
  std::vector<ViewpointRecord> records(3);
  for (int i = 0; i < 3; ++i) records[i].id = ViewpointId(10 + i);
  reporter.Update(records);
  EXPECT_EQ(reporter.lines(), 0);  // All pending.
  records[0].outcome = ViewpointOutcome::kVisited;
  reporter.Update(records);
  reporter.Update(records);  // Nothing new.
  records[1].outcome = ViewpointOutcome::kSkipped;
  records[1].reason = "blocked by people: gave way for 30 s";
  reporter.Update(records);
  // The revisit round: put back to pending, then captured after all.
  records[1].outcome = ViewpointOutcome::kPending;
  records[1].reason.clear();
  reporter.Update(records);
  records[1].outcome = ViewpointOutcome::kRelocated;
  records[1].reason = "position 0.20 m from an obstacle";
  reporter.Update(records);
  MissionExecutorSummary summary;
  summary.viewpoints_total = 3;
  summary.viewpoints_visited = 2;
  reporter.Finish(summary, false);
  EXPECT_EQ(reporter.lines(), 4);
  EXPECT_EQ(sent.lines, (std::vector<std::string>{
                            "vantage: viewpoint 10 visited",
                            "vantage: viewpoint 11 skipped: blocked by people: gave way for 30 s",
                            "vantage: viewpoint 11 relocated: position 0.20 m from an obstacle",
                            "vantage: stopped: 2/3 viewpoints visited, 0 skipped"}));
  EXPECT_EQ(sent.severities,
            (std::vector<uint8_t>{mavlink::kMavSeverityInfo, mavlink::kMavSeverityWarning,
                                  mavlink::kMavSeverityInfo, mavlink::kMavSeverityWarning}));
  // Every viewpoint line reads back as the record it came from.
  ViewpointRecord back;
  ASSERT_TRUE(ParseViewpointStatusLine(sent.lines[2], &back));
  EXPECT_EQ(back.id, ViewpointId(11));
  EXPECT_EQ(back.outcome, ViewpointOutcome::kRelocated);
  EXPECT_EQ(back.reason, "position 0.20 m from an obstacle");
}

TEST(StatusReporterTest, SaysTheMissionIsDone) {
  Sent sent;
  StatusReporter reporter(sent.sink());
  MissionExecutorSummary summary;
  summary.viewpoints_total = 14;
  summary.viewpoints_visited = 12;
  summary.viewpoints_skipped = 2;
  reporter.Finish(summary, true);
  EXPECT_EQ(sent.lines,
            std::vector<std::string>{"vantage: mission done: 12/14 viewpoints visited, 2 skipped"});
  EXPECT_EQ(sent.severities, std::vector<uint8_t>{mavlink::kMavSeverityNotice});
}

}  // namespace
}  // namespace vantage
