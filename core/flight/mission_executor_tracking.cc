// The mission executor, part: following the reference (the MPC and its fallbacks) and the
// setpoint guard (geofence, yaw limit, hover, brake, setpoint checks, the people guard).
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
using executor_internal::kEvasionBrakeAboveCruise;
using executor_internal::kEvasionSettleS;
using executor_internal::NextTick;
using executor_internal::NowMs;

bool MissionExecutor::InFence(const Eigen::Vector3d& p_W, double margin_m) const {
  return p_W.allFinite() && (p_W.array() >= mission_.bounds_min_W.array() + margin_m).all() &&
         (p_W.array() <= mission_.bounds_max_W.array() - margin_m).all();
}

double MissionExecutor::LimitYaw(double target_yaw_rad, double dt_s) {
  const double max_step = mission_.limits.max_yaw_rate_radps * std::max(0.0, dt_s);
  const double diff = WrapAngle(target_yaw_rad - yaw_cmd_rad_);
  const double step = std::clamp(diff, -max_step, max_step);
  yaw_cmd_rad_ = WrapAngle(yaw_cmd_rad_ + step);
  return dt_s > 0.0 ? step / dt_s : 0.0;
}

FlightSetpoint MissionExecutor::Hover(double t_s, const Eigen::Vector3d& p_W,
                                      double yaw_rad) const {
  FlightSetpoint sp;
  sp.t_s = t_s;
  Eigen::Vector3d p = p_W.allFinite() ? p_W : mission_.start_p_W;
  const bool fence_valid = mission_.bounds_min_W.allFinite() && mission_.bounds_max_W.allFinite() &&
                           (mission_.bounds_min_W.array() < mission_.bounds_max_W.array()).all();
  sp.p_W = fence_valid ? p.cwiseMax(mission_.bounds_min_W).cwiseMin(mission_.bounds_max_W) : p;
  sp.yaw_rad = std::isfinite(yaw_rad) ? WrapAngle(yaw_rad) : 0.0;
  return sp;
}

FlightSetpoint MissionExecutor::Brake(double t_s, const VehicleState& state) const {
  FlightSetpoint sp = Hover(t_s, state.p_W, yaw_cmd_rad_);
  const double speed = state.v_W.norm();
  if (!std::isfinite(speed) || speed < options_.stop_speed_mps) return sp;
  const Eigen::Vector3d dir = state.v_W / speed;
  sp.p_W = state.p_W;
  sp.v_W = dir * std::min(speed, mission_.limits.max_speed_mps);
  // Braking is the last resort: at the airframe's deceleration (the evasion's), not the
  // cruise's, so that it stops short of what it was heading for.
  sp.a_W = -dir * BrakeDecelMps2();
  return sp;
}

double MissionExecutor::BrakeDecelMps2() const {
  return EvasionAccelLimitMps2(options_.give_way, mission_.limits.max_accel_mps2);
}

bool SetpointAccelerationWithin(const FlightSetpoint& sp, double max_accel_mps2,
                                double brake_decel_mps2, double tolerance) {
  const double limit = max_accel_mps2 * tolerance;
  if (sp.a_W.cwiseAbs().maxCoeff() <= limit) return true;
  const double speed = sp.v_W.norm();
  if (!(speed > 1e-9)) return false;
  const Eigen::Vector3d dir = sp.v_W / speed;
  const double decel = std::max(0.0, -sp.a_W.dot(dir));
  return (sp.a_W + decel * dir).cwiseAbs().maxCoeff() <= limit &&
         decel <= std::max(max_accel_mps2, brake_decel_mps2) * tolerance;
}

bool MissionExecutor::CheckSetpoint(const FlightSetpoint& sp, std::string* why) const {
  const VehicleLimits& lim = mission_.limits;
  if (!sp.p_W.allFinite() || !sp.v_W.allFinite() || !sp.a_W.allFinite() ||
      !std::isfinite(sp.yaw_rad) || !std::isfinite(sp.yaw_rate_radps) || !std::isfinite(sp.t_s)) {
    *why = "non-finite setpoint";
    return false;
  }
  // The people guard's evasion (this tick's included) may use the airframe's evasion limits.
  const bool evasion = AfterEvasion(sp.t_s);
  const double max_speed =
      evasion ? EvasionSpeedLimitMps(options_.give_way, lim.max_speed_mps) : lim.max_speed_mps;
  const double max_accel =
      evasion ? EvasionAccelLimitMps2(options_.give_way, lim.max_accel_mps2) : lim.max_accel_mps2;
  if (sp.v_W.norm() > max_speed * options_.limit_tolerance) {
    *why = Fmt("setpoint speed %.3f m/s above the limit", sp.v_W.norm());
    return false;
  }
  // Braking may use the airframe's deceleration; everything else stays within the limit.
  if (!SetpointAccelerationWithin(sp, max_accel, BrakeDecelMps2(), options_.limit_tolerance)) {
    *why = Fmt("setpoint acceleration %.3f m/s^2 above the limit", sp.a_W.cwiseAbs().maxCoeff());
    return false;
  }
  if (std::abs(sp.yaw_rate_radps) > lim.max_yaw_rate_radps * (1.0 + 1e-9)) {
    *why = "setpoint yaw rate above the limit";
    return false;
  }
  if (!InFence(sp.p_W, 0.0)) {
    *why = "setpoint outside the geofence";
    return false;
  }
  return true;
}

FlightSetpoint MissionExecutor::Track(double t_s, const VehicleState& state, const char** source) {
  const int n = options_.mpc.horizon_steps;
  const double dt = options_.mpc.step_s;
  if (!trajectory_.empty()) {
    // Reference governor: delay the reference by the part of this tick that the vehicle could
    // not follow (none up to reference_slow_error_m of lag, all of it from
    // reference_stop_error_m on). Shifting the start keeps every user of the reference time
    // (replan checks, arrival) consistent.
    const double tick_s = std::max(0.0, t_s - governor_time_s_);
    governor_time_s_ = t_s;
    const double ref_t = t_s - trajectory_start_s_;
    if (tick_s > 0.0 && ref_t < trajectory_.duration_s()) {
      const double lag_m = (trajectory_.Position(ref_t) - state.p_W).norm();
      const double hold =
          t_s < give_way_hold_until_s_
              ? 1.0
              : std::clamp((lag_m - options_.reference_slow_error_m) /
                               (options_.reference_stop_error_m - options_.reference_slow_error_m),
                           0.0, 1.0);
      if (std::isfinite(hold) && hold > 0.0) {
        trajectory_start_s_ += hold * tick_s;
        summary_.reference_wait_s += hold * tick_s;
      }
    }
  }
  if (t_s >= next_mpc_s_ || !mpc_->has_plan()) {
    next_mpc_s_ = NextTick(next_mpc_s_, t_s, 1.0 / options_.mpc_rate_hz);
    std::vector<MpcReferencePoint> reference;
    if (trajectory_.empty()) {
      MpcReferencePoint hold;
      hold.p_W = giving_way_ ? give_way_refuge_W_ : goal_.p_W;
      hold.yaw_rad = yaw_cmd_rad_;
      reference.assign(n + 1, hold);
    } else {
      reference = SampleReference(trajectory_, t_s - trajectory_start_s_, n, dt, yaw_cmd_rad_);
    }
    const std::vector<DynamicObstacleTrack> tracks = TracksAt(t_s);
    KinematicState ks;
    ks.p_W = state.p_W;
    ks.v_W = state.v_W;
    // Take-off and the last clearance above the landing height fly without the map (the floor
    // is where the drone must go); the rest of a landing keeps the walls and boxes, which it may
    // pass on its way down to a landing place moved off an obstacle (StartLanding).
    const bool near_floor =
        phase_ == ExecutorPhase::kTakeoff ||
        (phase_ == ExecutorPhase::kLand &&
         state.p_W.z() < home_p_W_.z() + options_.land_height_m + mission_.limits.clearance_m());
    const double t0 = NowMs();
    const MpcSummary s = mpc_->Solve(t_s, ks, reference, near_floor ? nullptr : map_.get(), tracks);
    const double ms = NowMs() - t0;
    mpc_ms_.push_back(ms);
    if (log_ != nullptr) log_->WriteTiming(t_s, "mpc", ms);
    if (s.outcome != MpcOutcome::kSolved) {
      ++summary_.mpc_fallbacks;
      if (s.fallback_reason != last_mpc_fallback_) {
        Event(t_s, FlightEventType::kFallback, goal_.viewpoint,
              std::string("mpc ") + MpcOutcomeName(s.outcome) + ": " + s.fallback_reason);
      }
      last_mpc_fallback_ = s.fallback_reason;
    } else {
      last_mpc_fallback_.clear();
    }
    mpc_braking_ = s.outcome == MpcOutcome::kBraking;
  }
  const MpcSetpoint m = mpc_->Sample(t_s);
  FlightSetpoint sp;
  sp.t_s = t_s;
  sp.p_W = m.p_W;
  sp.v_W = m.v_W;
  sp.a_W = m.a_W;
  *source = mpc_braking_ ? "mpc_brake" : "mpc";
  return sp;
}

bool MissionExecutor::AfterEvasion(double t_s) const {
  return t_s - last_evasion_s_ <= kEvasionSettleS;
}

bool MissionExecutor::GuardFromPeople(double t_s, const VehicleState& state, FlightSetpoint* sp,
                                      const char** source) {
  const bool guarded_phase =
      phase_ == ExecutorPhase::kTransit || phase_ == ExecutorPhase::kReturnHome ||
      phase_ == ExecutorPhase::kAlignYaw || phase_ == ExecutorPhase::kCapture;
  const double dt = std::max(0.0, t_s - last_guard_check_s_);
  last_guard_check_s_ = t_s;
  if (!guarded_phase || !state.p_W.allFinite()) return false;
  const std::vector<DynamicObstacleTrack> tracks = TracksAt(t_s);
  if (tracks.empty()) return false;
  const VehicleLimits& lim = mission_.limits;
  const PeopleGuardResult g = GuardSetpointFromPeople(
      options_.give_way, state.p_W, tracks, map_.get(), lim.drone_radius_m, lim.clearance_m(),
      lim.max_speed_mps, lim.max_accel_mps2, &sp->p_W, &sp->v_W, &sp->a_W);
  if (!g.active) return false;
  if (g.evading) {
    // Short of the geofence too, as short of walls: a fence crossed means a hover.
    constexpr double kFenceMarginM = 0.05;
    CapSpeedInsideFence(state.p_W, mission_.bounds_min_W, mission_.bounds_max_W,
                        EvasionAccelLimitMps2(options_.give_way, lim.max_accel_mps2), kFenceMarginM,
                        &sp->v_W);
    sp->p_W = sp->p_W.cwiseMax(mission_.bounds_min_W).cwiseMin(mission_.bounds_max_W);
    last_evasion_s_ = t_s;
  }
  *source = "people_guard";
  summary_.people_guard_s += std::min(dt, 1.0);
  if (t_s - last_guard_active_s_ > 1.0) {
    ++summary_.people_guards;
    Event(t_s, FlightEventType::kFallback, goal_.viewpoint,
          Fmt("people guard: track %.0f", g.track_id) +
              Fmt(" at %.2f m clearance; took %.2f m/s of closing speed off the setpoint",
                  g.clearance_m, g.removed_mps));
  }
  last_guard_active_s_ = t_s;
  return g.evading;
}

FlightSetpoint MissionExecutor::Finish(double t_s, const VehicleState& state, FlightSetpoint sp,
                                       const char* source) {
  sp.t_s = t_s;
  const bool evading = GuardFromPeople(t_s, state, &sp, &source);
  // After an evasion the drone may be faster than the cruise, which the MPC and the static
  // planner cannot stop from in their own limits: it brakes at the evasion deceleration
  // until it is back to the cruise, then they take over.
  if (!evading && AfterEvasion(t_s) && state.v_W.allFinite() &&
      state.v_W.norm() > mission_.limits.max_speed_mps * kEvasionBrakeAboveCruise) {
    sp = Brake(t_s, state);
    source = "evasion_brake";
  }
  std::string why;
  if (!fallback_why_.empty()) {
    why = fallback_why_;
  } else if (!CheckSetpoint(sp, &why)) {
    // Braking first; hover at the last good position if even braking breaks a check.
    sp = Brake(t_s, state);
    source = "brake";
    std::string why_brake;
    if (!CheckSetpoint(sp, &why_brake)) {
      sp = Hover(t_s, have_setpoint_ ? last_setpoint_.p_W : state.p_W, yaw_cmd_rad_);
      source = "hover";
    }
  }
  if (!why.empty()) {
    if (why != fallback_reason_) {
      ++summary_.fallbacks;
      Event(t_s, FlightEventType::kFallback, goal_.viewpoint, why);
    }
    fallback_reason_ = why;
  } else {
    fallback_reason_.clear();
  }
  std::string final_why;
  if (!CheckSetpoint(sp, &final_why)) {
    // Only reachable with a vehicle outside the fence: hover at the clamped position.
    sp = Hover(t_s, sp.p_W, yaw_cmd_rad_);
    source = "hover";
  }
  last_setpoint_ = sp;
  have_setpoint_ = true;
  if (log_ != nullptr && t_s >= next_log_s_) {
    log_->WriteState(state);
    log_->WriteSetpoint(sp, source);
  }
  if (t_s >= next_log_s_) next_log_s_ = NextTick(next_log_s_, t_s, 1.0 / options_.log_rate_hz);
  return sp;
}

}  // namespace vantage
