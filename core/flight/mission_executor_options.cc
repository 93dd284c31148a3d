// The mission executor, part: the names of its phases and outcomes, and its options' checks.
#include "core/flight/mission_executor.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <map>
#include <queue>
#include <utility>

#include "core/common/angles.h"
#include "core/common/enum_names.h"
#include "core/common/percentiles.h"
#include "core/geometry/camera_view.h"

namespace vantage {

const char* ExecutorPhaseName(ExecutorPhase phase) {
  switch (phase) {
    case ExecutorPhase::kIdle:
      return "idle";
    case ExecutorPhase::kTakeoff:
      return "takeoff";
    case ExecutorPhase::kTransit:
      return "transit";
    case ExecutorPhase::kAlignYaw:
      return "align_yaw";
    case ExecutorPhase::kCapture:
      return "capture";
    case ExecutorPhase::kReturnHome:
      return "return_home";
    case ExecutorPhase::kLand:
      return "land";
    case ExecutorPhase::kDone:
      return "done";
  }
  return "unknown";
}

const char* ViewpointOutcomeName(ViewpointOutcome outcome) {
  switch (outcome) {
    case ViewpointOutcome::kPending:
      return "pending";
    case ViewpointOutcome::kVisited:
      return "visited";
    case ViewpointOutcome::kAdapted:
      return "adapted";
    case ViewpointOutcome::kRelocated:
      return "relocated";
    case ViewpointOutcome::kSkipped:
      return "skipped";
  }
  return "unknown";
}

namespace {
constexpr char kViewpointLinePrefix[] = "vantage: viewpoint ";
// The outcomes a status line can carry (a pending record has none).
constexpr ViewpointOutcome kReportedOutcomes[] = {
    ViewpointOutcome::kVisited, ViewpointOutcome::kAdapted, ViewpointOutcome::kRelocated,
    ViewpointOutcome::kSkipped};
}  // namespace

std::string ViewpointStatusLine(const ViewpointRecord& record) {
  if (record.outcome == ViewpointOutcome::kPending) return "";
  std::string line = kViewpointLinePrefix + std::to_string(record.id.value()) + " " +
                     ViewpointOutcomeName(record.outcome);
  if (!record.reason.empty()) line += ": " + record.reason;
  return line;
}

bool ParseViewpointStatusLine(const std::string& line, ViewpointRecord* record) {
  // "<prefix><id> <outcome>[: <reason>]"
  const std::string prefix = kViewpointLinePrefix;
  if (line.compare(0, prefix.size(), prefix) != 0) return false;
  const char* const end = line.data() + line.size();
  int id = 0;
  const auto [after_id, error] = std::from_chars(line.data() + prefix.size(), end, id);
  if (error != std::errc() || id < 0 || after_id == end || *after_id != ' ') return false;
  const size_t word_at = static_cast<size_t>(after_id - line.data()) + 1;
  const size_t colon = line.find(':', word_at);
  ViewpointOutcome outcome = ViewpointOutcome::kPending;
  if (!ParseByName(
          line.substr(word_at, colon == std::string::npos ? std::string::npos : colon - word_at),
          kReportedOutcomes, ViewpointOutcomeName, &outcome)) {
    return false;
  }
  std::string reason;
  if (colon != std::string::npos) {
    if (line.compare(colon, 2, ": ") != 0) return false;
    reason = line.substr(colon + 2);
  }
  record->id = ViewpointId(id);
  record->outcome = outcome;
  record->reason = reason;
  return true;
}

Status MissionExecutorOptions::Validate() const {
  auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  auto non_negative = [](double v) { return std::isfinite(v) && v >= 0.0; };
  if (!positive(goal_tolerance_m)) return Status::InvalidArgument("goal_tolerance_m must be > 0");
  if (!positive(stop_speed_mps)) return Status::InvalidArgument("stop_speed_mps must be > 0");
  if (!positive(yaw_tolerance_rad) || yaw_tolerance_rad >= kPi) {
    return Status::InvalidArgument("yaw_tolerance_rad must be in (0, pi)");
  }
  if (!non_negative(capture_hold_s)) return Status::InvalidArgument("capture_hold_s must be >= 0");
  if (!positive(mpc_rate_hz)) return Status::InvalidArgument("mpc_rate_hz must be > 0");
  if (!positive(check_rate_hz)) return Status::InvalidArgument("check_rate_hz must be > 0");
  if (!positive(log_rate_hz)) return Status::InvalidArgument("log_rate_hz must be > 0");
  if (!non_negative(takeoff_extra_height_m)) {
    return Status::InvalidArgument("takeoff_extra_height_m must be >= 0");
  }
  if (!non_negative(relocate_radius_m)) {
    return Status::InvalidArgument("relocate_radius_m must be >= 0");
  }
  if (!positive(relocate_step_m)) return Status::InvalidArgument("relocate_step_m must be > 0");
  if (!positive(astar_resolution_m)) {
    return Status::InvalidArgument("astar_resolution_m must be > 0");
  }
  if (astar_max_expansions < 1) return Status::InvalidArgument("astar_max_expansions must be >= 1");
  if (max_plan_failures < 1) return Status::InvalidArgument("max_plan_failures must be >= 1");
  if (!(std::isfinite(leg_timeout_factor) && leg_timeout_factor >= 1.0)) {
    return Status::InvalidArgument("leg_timeout_factor must be >= 1");
  }
  if (!non_negative(leg_timeout_extra_s)) {
    return Status::InvalidArgument("leg_timeout_extra_s must be >= 0");
  }
  if (!positive(state_timeout_s)) return Status::InvalidArgument("state_timeout_s must be > 0");
  if (!positive(scan_timeout_s)) return Status::InvalidArgument("scan_timeout_s must be > 0");
  if (!positive(state_jump_m)) return Status::InvalidArgument("state_jump_m must be > 0");
  if (!(positive(scan_explained_m) && scan_explained_m <= 2.0)) {
    return Status::InvalidArgument("scan_explained_m must be in (0, 2] m");
  }
  if (!(non_negative(scan_consistency_ratio) && scan_consistency_ratio < 1.0)) {
    return Status::InvalidArgument("scan_consistency_ratio must be in [0, 1) (0 disables)");
  }
  if (!(positive(scan_max_refusal_s) && scan_max_refusal_s <= 60.0)) {
    return Status::InvalidArgument("scan_max_refusal_s must be in (0, 60] s");
  }
  if (!(non_negative(state_jump_settle_s) && state_jump_settle_s <= 60.0)) {
    return Status::InvalidArgument("state_jump_settle_s must be in [0, 60] s");
  }
  if (!non_negative(watchdog_s)) {
    return Status::InvalidArgument("watchdog_s must be >= 0 (0 disables the watchdog)");
  }
  if (!(std::isfinite(limit_tolerance) && limit_tolerance >= 1.0)) {
    return Status::InvalidArgument("limit_tolerance must be >= 1");
  }
  if (!non_negative(land_height_m)) return Status::InvalidArgument("land_height_m must be >= 0");
  if (!(plan_start_accel_fraction > 0.0 && plan_start_accel_fraction <= 1.0)) {
    return Status::InvalidArgument("plan_start_accel_fraction must be in (0, 1]");
  }
  if (!positive(reference_slow_error_m)) {
    return Status::InvalidArgument("reference_slow_error_m must be > 0");
  }
  if (!(std::isfinite(reference_stop_error_m) && reference_stop_error_m > reference_slow_error_m)) {
    return Status::InvalidArgument("reference_stop_error_m must be > reference_slow_error_m");
  }
  Status s = bspline.Validate();
  if (!s.ok()) return Status::InvalidArgument("bspline." + s.message());
  s = replan.Validate();
  if (!s.ok()) return Status::InvalidArgument("replan." + s.message());
  s = mpc.Validate();
  if (!s.ok()) return Status::InvalidArgument("mpc." + s.message());
  s = view_angle.Validate();
  if (!s.ok()) return Status::InvalidArgument("view_angle." + s.message());
  s = give_way.Validate();
  if (!s.ok()) return Status::InvalidArgument("give_way." + s.message());
  s = tracks.Validate();
  if (!s.ok()) return Status::InvalidArgument("tracks." + s.message());
  return Status::Ok();
}

}  // namespace vantage
