// The mission executor: construction, the tick (Step) and the summary. Its other parts are
// in mission_executor_{options,sensors,tracking,planning,viewpoints,give_way}.cc.
#include "core/flight/mission_executor.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <map>
#include <queue>
#include <utility>

#include "core/common/angles.h"
#include "core/common/percentiles.h"
#include "core/flight/internal/executor_parts.h"
#include "core/geometry/camera_view.h"

namespace vantage {

using executor_internal::Fmt;
using executor_internal::NextTick;
using executor_internal::Percentiles;
using executor_internal::SamplesFromSegments;

MissionExecutor::MissionExecutor(const MissionExecutorOptions& options, const Mission& mission,
                                 std::unique_ptr<OccupancyMap> map, FlightLogWriter* log)
    : options_(options),
      mission_(mission),
      map_(std::move(map)),
      log_(log),
      tracks_(options.tracks) {
  status_ = options_.Validate();
  const VehicleLimits& lim = mission_.limits;
  if (status_.ok()) status_ = mission_.camera.Validate();
  if (status_.ok() &&
      !(lim.drone_radius_m > 0.0 && lim.safety_margin_m >= 0.0 && lim.max_speed_mps > 0.0 &&
        lim.max_accel_mps2 > 0.0 && lim.max_yaw_rate_radps > 0.0 &&
        std::isfinite(lim.clearance_m()) && std::isfinite(lim.max_speed_mps) &&
        std::isfinite(lim.max_accel_mps2) && std::isfinite(lim.max_yaw_rate_radps))) {
    status_ = Status::InvalidArgument("mission limits must be positive and finite");
  }
  if (status_.ok() && !(mission_.bounds_min_W.allFinite() && mission_.bounds_max_W.allFinite() &&
                        (mission_.bounds_min_W.array() < mission_.bounds_max_W.array()).all())) {
    status_ = Status::InvalidArgument("mission bounds (the geofence) must have min < max");
  }
  if (status_.ok()) {
    for (const Viewpoint& vp : mission_.viewpoints) {
      if (!vp.p_W.allFinite() || !std::isfinite(vp.yaw_rad)) {
        status_ = Status::InvalidArgument("viewpoint " + std::to_string(vp.id.value()) +
                                          " has a non-finite pose");
        break;
      }
    }
  }
  if (status_.ok() && (!mission_.start_p_W.allFinite() || !std::isfinite(mission_.start_yaw_rad))) {
    status_ = Status::InvalidArgument("mission start pose is not finite");
  }
  if (status_.ok() && map_ == nullptr) status_ = Status::InvalidArgument("no occupancy map");

  // The mission's limits win over the sub-component defaults.
  options_.bspline.max_speed_mps = lim.max_speed_mps;
  options_.bspline.max_accel_mps2 = lim.max_accel_mps2;
  options_.bspline.collision_distance_m = lim.drone_radius_m;
  options_.bspline.safety_distance_m =
      std::max(options_.bspline.safety_distance_m, lim.clearance_m());
  options_.mpc.max_speed_mps = lim.max_speed_mps;
  options_.mpc.max_accel_mps2 = lim.max_accel_mps2;
  options_.mpc.brake_accel_mps2 = EvasionAccelLimitMps2(options_.give_way, lim.max_accel_mps2);
  options_.mpc.collision_distance_m = lim.drone_radius_m;
  options_.mpc.static_safety_distance_m = lim.clearance_m();
  options_.replan.collision_distance_m = lim.drone_radius_m + 0.1;
  if (std::isfinite(lim.max_speed_mps) && lim.max_speed_mps > 0.0) {
    options_.give_way.refuge_speed_mps =
        std::min(options_.give_way.refuge_speed_mps, lim.max_speed_mps);
  }
  if (options_.deterministic) {
    options_.bspline.max_solver_time_s = 1e3;
    options_.mpc.max_solver_time_s = 1e3;
  }
  if (status_.ok()) {
    bspline_ = std::make_unique<BsplinePlanner>(options_.bspline);
    mpc_ = std::make_unique<MpcController>(options_.mpc);
    const std::vector<SurfaceSample> samples = SamplesFromSegments(mission_.segments);
    if (!samples.empty()) {
      auto planner =
          std::make_unique<ViewAnglePlanner>(options_.view_angle, mission_.camera, samples);
      if (planner->status().ok()) {
        planner->RegisterViewpoints(*map_, mission_.viewpoints);
        view_angle_ = std::move(planner);
      }
    }
  }
  summary_.viewpoints_total = static_cast<int>(mission_.viewpoints.size());
  for (const Viewpoint& vp : mission_.viewpoints) {
    ViewpointRecord r;
    r.id = vp.id;
    r.p_W = vp.p_W;
    r.yaw_rad = vp.yaw_rad;
    summary_.viewpoints.push_back(r);
  }
  summary_.min_clearance_m = std::numeric_limits<double>::infinity();
  if (!status_.ok()) phase_ = ExecutorPhase::kDone;
}

MissionExecutor::~MissionExecutor() = default;

void MissionExecutor::Event(double t_s, FlightEventType type, ViewpointId id,
                            const std::string& detail) {
  if (log_ != nullptr) log_->WriteEvent(t_s, type, id, detail);
}

void MissionExecutor::SetPhase(double t_s, ExecutorPhase phase) {
  phase_ = phase;
  phase_start_s_ = t_s;
  Event(t_s, FlightEventType::kPhase, goal_.viewpoint, ExecutorPhaseName(phase));
}

FlightSetpoint MissionExecutor::Step(double t_s, const ExecutorInputs& inputs) {
  ++summary_.steps;
  if (!std::isfinite(t_s)) t_s = last_t_s_;
  const double dt = started_ ? std::max(0.0, t_s - last_t_s_) : 0.0;
  t_s = std::max(t_s, last_t_s_);
  last_t_s_ = t_s;
  fallback_why_.clear();

  const bool state_ok = IntakeState(t_s, inputs);
  if (!started_) {
    FlightSetpoint hold;
    if (!Start(t_s, state_ok, inputs.state, &hold)) return hold;
  }
  VehicleState state = last_state_;
  state.t_s = t_s;
  AccountState(t_s, state_ok, state);
  IntakeTracks(t_s, inputs, state);
  IntakeScan(t_s, inputs);

  // Camera frames at the camera rate.
  if (t_s >= next_frame_s_) {
    LogCamera(t_s, state);
    const double period = 1.0 / mission_.camera.frame_rate_hz;
    while (next_frame_s_ <= t_s) next_frame_s_ += period;
  }

  if (!status_.ok()) {
    return Finish(t_s, state, Hover(t_s, state.p_W, yaw_cmd_rad_), "hover");
  }
  if (state_dropout_) {
    fallback_why_ = "state dropout: holding the last setpoint position";
    return Finish(t_s, state,
                  Hover(t_s, have_setpoint_ ? last_setpoint_.p_W : state.p_W, yaw_cmd_rad_),
                  "hover");
  }
  if (scan_dropout_ && phase_ != ExecutorPhase::kDone) {
    fallback_why_ = "lidar dropout: braking and hovering until scans return";
    FlightSetpoint sp = Brake(t_s, state);
    const double yaw_rate = LimitYaw(yaw_cmd_rad_, dt);
    sp.yaw_rad = yaw_cmd_rad_;
    sp.yaw_rate_radps = yaw_rate;
    mpc_->Reset();
    return Finish(t_s, state, sp, "brake");
  }

  if (t_s < jump_settle_until_s_ && phase_ != ExecutorPhase::kDone) {
    fallback_why_ = "state estimate jumped: braking before re-planning";
    FlightSetpoint sp = Brake(t_s, state);
    const double yaw_rate = LimitYaw(yaw_cmd_rad_, dt);
    sp.yaw_rad = yaw_cmd_rad_;
    sp.yaw_rate_radps = yaw_rate;
    return Finish(t_s, state, sp, "brake");
  }
  if (replan_after_jump_) {
    replan_after_jump_ = false;
    mpc_->Reset();
    const bool leg_phase = phase_ == ExecutorPhase::kTransit ||
                           phase_ == ExecutorPhase::kReturnHome ||
                           phase_ == ExecutorPhase::kTakeoff || phase_ == ExecutorPhase::kLand;
    if (leg_phase && !giving_way_) PlanTo(t_s, state, goal_, "state jump");
  }

  CheckWatchdog(t_s, state);
  GiveWayTick(t_s, state);

  const bool moving_phase = phase_ == ExecutorPhase::kTakeoff ||
                            phase_ == ExecutorPhase::kTransit ||
                            phase_ == ExecutorPhase::kReturnHome || phase_ == ExecutorPhase::kLand;
  if (moving_phase && !giving_way_ && t_s >= next_check_s_) PeriodicChecks(t_s, state);

  // Yaw: towards the goal's capture yaw (rate limited), held while landing.
  const double yaw_rate = LimitYaw(goal_.yaw_rad, dt);
  FlightSetpoint sp;
  const char* source = "mpc";
  if (phase_ == ExecutorPhase::kDone) {
    sp = Hover(t_s, goal_.p_W, yaw_cmd_rad_);
    source = "hover";
  } else if (moving_phase && trajectory_.empty() && !giving_way_) {
    fallback_why_ = "no trajectory: braking";
    sp = Brake(t_s, state);
    source = "brake";
  } else {
    sp = Track(t_s, state, &source);
  }
  sp.yaw_rad = yaw_cmd_rad_;
  sp.yaw_rate_radps = yaw_rate;

  AdvancePhase(t_s, state);
  return Finish(t_s, state, sp, source);
}

bool MissionExecutor::Start(double t_s, bool state_ok, const VehicleState* in,
                            FlightSetpoint* hold) {
  if (!state_ok || !status_.ok()) {
    // Unusable executor: hold where the vehicle is. No state yet: a zero-velocity setpoint at
    // the mission start (adapters must not forward setpoints before they have a state).
    FlightSetpoint sp = state_ok ? Hover(t_s, in->p_W, in->yaw_rad)
                                 : Hover(t_s, mission_.start_p_W, mission_.start_yaw_rad);
    last_setpoint_ = sp;
    *hold = sp;
    return false;
  }
  started_ = true;
  start_time_s_ = t_s;
  home_p_W_ = last_state_.p_W;
  yaw_cmd_rad_ = WrapAngle(last_state_.yaw_rad);
  next_frame_s_ = t_s;
  next_log_s_ = t_s;
  next_check_s_ = t_s;
  next_give_way_s_ = t_s;
  next_mpc_s_ = t_s;
  if (log_ != nullptr) {
    log_->WriteRecord("home", t_s,
                      {{"p", FlightLogWriter::Vector(home_p_W_, 4)},
                       {"yaw", FlightLogWriter::Number(yaw_cmd_rad_, 5)}});
  }
  const double climb_to = mission_.start_p_W.z() + options_.takeoff_extra_height_m;
  if (home_p_W_.z() < climb_to - options_.goal_tolerance_m) {
    goal_ = Goal();
    goal_.p_W = Eigen::Vector3d(home_p_W_.x(), home_p_W_.y(), climb_to);
    goal_.yaw_rad = yaw_cmd_rad_;
    SetPhase(t_s, ExecutorPhase::kTakeoff);
    PlanTo(t_s, last_state_, goal_, "take-off");
  } else {
    SetPhase(t_s, ExecutorPhase::kTakeoff);
    BeginNextViewpoint(t_s, last_state_);
  }
  return true;
}

void MissionExecutor::CheckWatchdog(double t_s, const VehicleState& state) {
  // Watchdog: no progress for watchdog_s lands the vehicle (a state nobody foresaw).
  if (options_.watchdog_s > 0.0 && phase_ != ExecutorPhase::kLand &&
      phase_ != ExecutorPhase::kDone) {
    const double goal_m = (state.p_W - goal_.p_W).norm();
    // Not visited + skipped: in the revisit round a skip and the next viewpoint's reset to
    // pending cancel out (the first soak's watchdog landed twice on such rounds).
    const int outcomes = outcome_events_;
    if (phase_ != watchdog_phase_ || outcomes != watchdog_outcomes_ ||
        goal_m < watchdog_best_m_ - 0.5) {
      watchdog_phase_ = phase_;
      watchdog_outcomes_ = outcomes;
      watchdog_best_m_ = goal_m;
      watchdog_since_s_ = t_s;
    } else if (t_s - watchdog_since_s_ > options_.watchdog_s) {
      ++summary_.watchdog_landings;
      Event(t_s, FlightEventType::kFallback, goal_.viewpoint,
            Fmt("watchdog: no progress for %.0f s (", t_s - watchdog_since_s_) +
                ExecutorPhaseName(phase_) + Fmt(", the goal %.2f m away): landing here", goal_m));
      giving_way_ = false;
      trajectory_ = UniformBSpline();
      mpc_->Reset();
      StartLanding(t_s, state);
    }
  }
}

void MissionExecutor::PeriodicChecks(double t_s, const VehicleState& state) {
  // Periodic checks: blocked goal, leg time-out, replan trigger.
  // (None while giving way: the refuge leg is neither re-planned to the goal nor timed out.)
  next_check_s_ = NextTick(next_check_s_, t_s, 1.0 / options_.check_rate_hz);
  if (phase_ == ExecutorPhase::kTransit && map_->NewOccupiedCount() != new_voxels_seen_) {
    new_voxels_seen_ = map_->NewOccupiedCount();
    Goal goal;
    std::string reason;
    if (!ResolveBlocked(t_s, state, &goal, &reason)) {
      SkipViewpoint(t_s, reason);
      BeginNextViewpoint(t_s, state);
    } else if ((goal.p_W - goal_.p_W).norm() > 1e-9 ||
               std::abs(WrapAngle(goal.yaw_rad - goal_.yaw_rad)) > 1e-9) {
      goal_ = goal;
    }
  }
  if ((phase_ == ExecutorPhase::kTransit || phase_ == ExecutorPhase::kReturnHome) &&
      t_s > leg_deadline_s_) {
    if (phase_ == ExecutorPhase::kTransit) {
      SkipViewpoint(t_s, "leg timed out");
      BeginNextViewpoint(t_s, state);
    } else {
      Event(t_s, FlightEventType::kFallback, ViewpointId(), "return home timed out: landing");
      StartLanding(t_s, state);
    }
  }
  if (escaping_ && (trajectory_.empty() || t_s - trajectory_start_s_ >= trajectory_.duration_s() ||
                    map_->Distance(state.p_W, nullptr) >= mission_.limits.clearance_m())) {
    escaping_ = false;  // Out: the next check plans the leg from here.
  }
  const bool checked =
      (phase_ == ExecutorPhase::kTransit || phase_ == ExecutorPhase::kReturnHome) && !escaping_;
  if (checked) {
    const ReplanDecision d =
        CheckReplan(trajectory_, t_s - trajectory_start_s_, goal_.p_W, *map_, options_.replan);
    if (d.replan) {
      const bool ok = PlanTo(t_s, state, goal_, ReplanReasonName(d.reason));
      if (!ok && consecutive_plan_failures_ >= options_.max_plan_failures) {
        if (phase_ == ExecutorPhase::kTransit) {
          SkipViewpoint(t_s, "no plan after " + std::to_string(consecutive_plan_failures_) +
                                 " attempts: " + last_plan_failure_);
          BeginNextViewpoint(t_s, state);
        } else {
          Event(t_s, FlightEventType::kFallback, ViewpointId(), "no route home: landing");
          StartLanding(t_s, state);
        }
      }
    }
  } else if (trajectory_.empty() && phase_ != ExecutorPhase::kDone) {
    PlanTo(t_s, state, goal_, "retry");
  }
}

void MissionExecutor::AdvancePhase(double t_s, const VehicleState& state) {
  // Progress of the state machine.
  const bool at_goal = (state.p_W - goal_.p_W).norm() < options_.goal_tolerance_m &&
                       state.v_W.norm() < options_.stop_speed_mps;
  switch (phase_) {
    case ExecutorPhase::kTakeoff:
    case ExecutorPhase::kTransit:
    case ExecutorPhase::kReturnHome:
    case ExecutorPhase::kLand:
      if (at_goal && !giving_way_ && !trajectory_.empty() &&
          t_s - trajectory_start_s_ >= 0.5 * trajectory_.duration_s()) {
        AfterGoalReached(t_s, state);
      }
      break;
    case ExecutorPhase::kAlignYaw:
      if (std::abs(WrapAngle(state.yaw_rad - goal_.yaw_rad)) < options_.yaw_tolerance_rad &&
          std::abs(WrapAngle(yaw_cmd_rad_ - goal_.yaw_rad)) < 1e-9) {
        capture_frames_ = 0;
        SetPhase(t_s, ExecutorPhase::kCapture);
        next_frame_s_ = t_s;  // First capture frame right away.
      }
      break;
    case ExecutorPhase::kCapture:
      if (t_s - phase_start_s_ >= options_.capture_hold_s && capture_frames_ > 0) {
        if (TakeExtraView(t_s)) break;
        ViewpointRecord& record = summary_.viewpoints[viewpoint_index_];
        if (record.outcome == ViewpointOutcome::kPending)
          record.outcome = ViewpointOutcome::kVisited;
        record.p_W = goal_.p_W;
        record.yaw_rad = goal_.yaw_rad;
        ++summary_.viewpoints_visited;
        ++outcome_events_;
        if (record.outcome == ViewpointOutcome::kAdapted) ++summary_.viewpoints_adapted;
        if (record.outcome == ViewpointOutcome::kRelocated) ++summary_.viewpoints_relocated;
        Event(t_s, FlightEventType::kCaptured, record.id,
              std::to_string(capture_frames_) + " frames");
        if (view_angle_ != nullptr) view_angle_->MarkViewpointDone(record.id);
        if (revisiting_) ++summary_.viewpoints_revisited;
        deferrals_in_row_ = 0;
        AdvanceViewpoint();
        BeginNextViewpoint(t_s, state);
      }
      break;
    default:
      break;
  }
}

bool MissionExecutor::ReferenceAhead(double t_s, double ahead_s, Eigen::Vector3d* p_W,
                                     Eigen::Vector3d* v_W) const {
  if (trajectory_.empty() || !std::isfinite(t_s) || !std::isfinite(ahead_s)) return false;
  const double t = std::clamp(t_s + ahead_s - trajectory_start_s_, 0.0, trajectory_.duration_s());
  *p_W = trajectory_.Position(t);
  *v_W = trajectory_.Velocity(t);
  return p_W->allFinite() && v_W->allFinite();
}

void MissionExecutor::InjectFailures(InjectedFailure what, int count) {
  count = std::max(0, count);
  if (what == InjectedFailure::kMpc) {
    mpc_->InjectFailures(count);
  } else {
    injected_planner_failures_ = count;
  }
}

MissionExecutorSummary MissionExecutor::Summary() const {
  MissionExecutorSummary s = summary_;
  s.status = status_;
  s.phase = phase_;
  s.flight_time_s = started_ ? last_t_s_ - start_time_s_ : 0.0;
  if (!std::isfinite(s.min_clearance_m)) s.min_clearance_m = 0.0;
  s.mpc_ms = Percentiles(mpc_ms_);
  s.bspline_ms = Percentiles(bspline_ms_);
  s.view_angle_ms = Percentiles(view_angle_ms_);
  s.map_insert_ms = Percentiles(map_insert_ms_);
  return s;
}

void MissionExecutor::WriteSummaryToLog(double t_s) const {
  if (log_ == nullptr) return;
  const MissionExecutorSummary s = Summary();
  using W = FlightLogWriter;
  for (const ViewpointRecord& r : s.viewpoints) {
    log_->WriteRecord("viewpoint", t_s,
                      {{"id", W::Integer(r.id.value())},
                       {"outcome", W::String(ViewpointOutcomeName(r.outcome))},
                       {"p", W::Vector(r.p_W, 4)},
                       {"yaw", W::Number(r.yaw_rad, 5)},
                       {"reason", W::String(r.reason)}});
  }
  log_->WriteRecord("summary", t_s,
                    {{"status", W::String(s.status.ToString())},
                     {"phase", W::String(ExecutorPhaseName(s.phase))},
                     {"viewpoints", W::Integer(s.viewpoints_total)},
                     {"visited", W::Integer(s.viewpoints_visited)},
                     {"blocked", W::Integer(s.viewpoints_blocked)},
                     {"adapted", W::Integer(s.viewpoints_adapted)},
                     {"relocated", W::Integer(s.viewpoints_relocated)},
                     {"skipped", W::Integer(s.viewpoints_skipped)},
                     {"replans", W::Integer(s.replans)},
                     {"plan_failures", W::Integer(s.plan_failures)},
                     {"fallbacks", W::Integer(s.fallbacks)},
                     {"mpc_fallbacks", W::Integer(s.mpc_fallbacks)},
                     {"reference_wait_s", W::Number(s.reference_wait_s, 3)},
                     {"give_ways", W::Integer(s.give_ways)},
                     {"give_way_s", W::Number(s.give_way_s, 3)},
                     {"evasions", W::Integer(s.evasions)},
                     {"give_way_holds", W::Integer(s.give_way_holds)},
                     {"blocked_by_people", W::Integer(s.viewpoints_blocked_by_people)},
                     {"revisited", W::Integer(s.viewpoints_revisited)},
                     {"tracks_seen_empty", W::Integer(s.tracks_seen_empty)},
                     {"tracks_forgotten", W::Integer(s.tracks_forgotten)},
                     {"passive_safety_violations", W::Integer(s.passive_safety_violations)},
                     {"peeks", W::Integer(s.peeks)},
                     {"people_guards", W::Integer(s.people_guards)},
                     {"people_guard_s", W::Number(s.people_guard_s, 3)},
                     {"sensor_dropouts", W::Integer(s.sensor_dropouts)},
                     {"state_jumps", W::Integer(s.state_jumps)},
                     {"watchdog_landings", W::Integer(s.watchdog_landings)},
                     {"scans_rejected", W::Integer(s.scans_rejected)},
                     {"scans_inconsistent", W::Integer(s.scans_inconsistent)},
                     {"scans", W::Integer(s.scans_inserted)},
                     {"camera_frames", W::Integer(s.camera_frames)},
                     {"min_clearance_m", W::Number(s.min_clearance_m, 4)},
                     {"path_length_m", W::Number(s.path_length_m, 4)},
                     {"flight_time_s", W::Number(s.flight_time_s, 3)}});
  auto stats = [](const TimingStats& t) {
    return "{\"count\":" + W::Integer(t.count) + ",\"median\":" + W::Number(t.median_ms, 3) +
           ",\"p99\":" + W::Number(t.p99_ms, 3) + ",\"max\":" + W::Number(t.max_ms, 3) + "}";
  };
  log_->WriteRecord("timing_summary", t_s,
                    {{"mpc_ms", stats(s.mpc_ms)},
                     {"bspline_ms", stats(s.bspline_ms)},
                     {"view_angle_ms", stats(s.view_angle_ms)},
                     {"map_insert_ms", stats(s.map_insert_ms)}});
}

}  // namespace vantage
