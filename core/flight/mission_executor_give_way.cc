// The mission executor, part: giving way to people (the conflict check, refuges, waiting and
// the leg reservation).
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
using executor_internal::kGiveWayReleaseRetryS;
using executor_internal::kHomeWaitFactor;
using executor_internal::NextTick;
using executor_internal::NowMs;

std::vector<DynamicObstacleTrack> MissionExecutor::TracksAt(double t_s) const {
  return tracks_.At(t_s, map_.get(), false);
}

std::vector<PersonTrail> MissionExecutor::TrailsAt(double t_s) const {
  std::vector<PersonTrail> trails;
  if (!options_.give_way.trails || options_.give_way.trail_range_m <= 0.0) return trails;
  const std::vector<DynamicObstacleTrack> now = tracks_.At(t_s, map_.get(), false);
  size_t i = 0;
  for (const auto& [id, m] : tracks_.tracks()) {  // At() lists them in the same order.
    if (i >= now.size()) break;
    trails.push_back({now[i++], m.trail_W});
  }
  return trails;
}

bool MissionExecutor::GoalOffTrails(double t_s) const {
  const GiveWayOptions& o = options_.give_way;
  if (!o.enabled || !o.trails || o.trail_range_m <= 0.0 || !goal_.viewpoint.is_valid() ||
      tracks_.size() == 0) {
    return true;
  }
  return DistanceToNearbyTrails(TrailsAt(t_s), goal_.p_W, o.trail_range_m) >= o.trail_distance_m;
}

double MissionExecutor::StoppingDistance(const VehicleState& state) const {
  const double v = state.v_W.head<2>().norm();
  return std::isfinite(v) ? v * v / (2.0 * mission_.limits.max_accel_mps2) : 0.0;
}

bool MissionExecutor::PlanRefuge(double t_s, const VehicleState& state, const RefugeSearch& refuge,
                                 std::string* failure) {
  KinematicState end;
  end.p_W = refuge.p_W;
  UniformBSpline trajectory;
  const double t0 = NowMs();
  const BsplinePlanSummary s =
      bspline_->Plan(PlanStart(state), end, refuge.path_W, *map_, &trajectory);
  const double ms = NowMs() - t0;
  bspline_ms_.push_back(ms);
  if (log_ != nullptr) log_->WriteTiming(t_s, "bspline", ms);
  if (!s.collision_free || trajectory.empty() || s.status.code() == StatusCode::kInvalidArgument) {
    if (failure != nullptr) *failure = "static planner: " + s.status.ToString();
    return false;
  }
  Adopt(t_s, trajectory, goal_.viewpoint, "give way");
  return true;
}

double MissionExecutor::EndGiveWay(double t_s) {
  giving_way_ = false;
  const double waited = t_s - give_way_start_s_;
  summary_.give_way_s += waited;
  leg_deadline_s_ += waited;
  leg_give_way_s_ += waited;
  return waited;
}

bool MissionExecutor::WayOnIsClear(double t_s, const VehicleState& state,
                                   const std::vector<DynamicObstacleTrack>& tracks) {
  UniformBSpline resume;
  std::string failure;
  if (!PlanTrajectory(t_s, state, goal_, &resume, &failure)) return true;  // Replanned later.
  return LegIsClear(resume, tracks) && GoalOffTrails(t_s);
}

bool MissionExecutor::LegIsClear(const UniformBSpline& leg,
                                 const std::vector<DynamicObstacleTrack>& tracks) const {
  if (leg.empty()) return true;
  const double cruise_stop_m = 0.5 * mission_.limits.max_speed_mps * mission_.limits.max_speed_mps /
                               mission_.limits.max_accel_mps2;
  const GiveWayConflict c = FindGiveWayConflict(
      options_.give_way,
      [&](double tau) { return leg.Position(std::clamp(tau, 0.0, leg.duration_s())); }, tracks,
      map_.get(), options_.give_way.resume_horizon_s, cruise_stop_m);
  return !c.conflict;
}

void MissionExecutor::BeginWait(double t_s, const Eigen::Vector3d& p_W, double release_s,
                                const std::string& detail) {
  giving_way_ = true;
  give_way_track_id_ = -1;
  give_way_start_s_ = t_s;
  give_way_refuge_W_ = p_W;
  next_give_way_release_s_ = release_s;
  Event(t_s, FlightEventType::kGiveWay, goal_.viewpoint, detail);
}

bool MissionExecutor::ReserveLeg(double t_s, const VehicleState& state) {
  const GiveWayOptions& o = options_.give_way;
  if (!o.enabled || trajectory_.empty() || escaping_) return true;
  // Look before entering: from the open into a narrow place, stop at its entry first.
  if (people_seen_ && o.peek_s > 0.0 &&
      map_->Distance(state.p_W, nullptr) >= o.narrow_clearance_m) {
    const double horizon = std::min(o.peek_horizon_s, trajectory_.duration_s());
    double best_t = -1.0;
    double best_d = std::numeric_limits<double>::infinity();
    bool inside = false;
    for (double tau = 0.0; tau <= horizon; tau += 0.1) {
      const double d = map_->Distance(trajectory_.Position(tau), nullptr);
      if (d < o.narrow_clearance_m) {
        inside = true;
        if (d < best_d) {
          best_d = d;
          best_t = tau;
        } else if (d > best_d + 0.05) {
          break;  // Past the first narrowest point (a doorway's jambs), into the corridor.
        }
      } else if (inside) {
        break;  // The first narrow stretch only.
      }
    }
    if (best_t > 0.0) {
      RefugeSearch peek;
      peek.status = Status::Ok();
      peek.p_W = trajectory_.Position(best_t);
      for (double tau = 0.0; tau < best_t; tau += 0.5)
        peek.path_W.push_back(trajectory_.Position(tau));
      peek.path_W.push_back(peek.p_W);
      std::string failure;
      if (PlanRefuge(t_s, state, peek, &failure)) {
        ++summary_.peeks;
        BeginWait(t_s, peek.p_W, t_s + trajectory_.duration_s() + o.peek_s,
                  Fmt("peek: to the entry (%.2f, %.2f) to look before going on", peek.p_W.x(),
                      peek.p_W.y()));
        return false;
      }
    }
  }
  if (tracks_.size() == 0) return true;
  if (LegIsClear(trajectory_, tracks_.At(t_s, map_.get(), true))) return true;
  // Wait here, tracking the spot with the MPC, until the way is clear (CheckGiveWay).
  trajectory_ = UniformBSpline();
  ++summary_.give_ways;
  BeginWait(t_s, state.p_W, t_s + kGiveWayReleaseRetryS,
            "waiting: the way there is not clear of people over give_way.resume_horizon_s");
  return false;
}

// Giving way (docs/flight-control.md): a person whose predicted path meets the drone's gets
// the drone out of the way, to the nearest refuge off that path (else a retreat ahead of them,
// else the reachable place farthest in time from contact); the leg resumes once they have
// gone by and the whole way on is clear, and the viewpoint is skipped (to be tried again at
// the end) when that takes longer than give_way.max_wait_s.
const char* MissionExecutor::OnRouteReason() const {
  return revisiting_ ? "blocked by people: on the route of a person who stayed about"
                     : "deferred: on the route of a person about";
}

void MissionExecutor::CheckGiveWay(double t_s, const VehicleState& state,
                                   const std::vector<DynamicObstacleTrack>& tracks) {
  const GiveWayOptions& o = options_.give_way;
  const bool holding = phase_ == ExecutorPhase::kAlignYaw || phase_ == ExecutorPhase::kCapture;
  auto vehicle_at = [&](double tau) -> Eigen::Vector3d {
    if (holding || trajectory_.empty()) return state.p_W;
    const double rt = std::clamp(t_s - trajectory_start_s_ + tau, 0.0, trajectory_.duration_s());
    return trajectory_.Position(rt);
  };
  if (giving_way_) {
    const DynamicObstacleTrack* track = nullptr;
    for (const DynamicObstacleTrack& t : tracks) {
      if (t.track_id == give_way_track_id_) track = &t;
    }
    const double waited = t_s - give_way_start_s_;
    std::string why;
    if (give_way_track_id_ < 0) {
      why = "the way is clear";  // Waiting at the start of a leg: WayOnIsClear decides.
    } else if (track == nullptr) {
      why = "the person's place was seen empty";
    } else {
      Eigen::Vector3d rel = state.p_W - track->center_W;
      rel.z() = 0.0;
      const bool away = rel.dot(track->velocity_W) < 0.0 ||
                        track->velocity_W.head<2>().norm() < o.min_track_speed_mps;
      if (away && DistanceToTrackColumn(*track, track->center_W, state.p_W) > o.trigger_distance_m)
        why = "the person has gone by";
    }
    // Only if the whole way on is clear of every person: the leg is planned and checked over
    // resume_horizon_s before it is taken (a narrow corridor is entered only when its
    // traversal is clear from both ends).
    if (!why.empty()) {
      if (t_s < next_give_way_release_s_ || !WayOnIsClear(t_s, state, tracks)) {
        if (t_s >= next_give_way_release_s_) next_give_way_release_s_ = t_s + kGiveWayReleaseRetryS;
        why.clear();
      }
    }
    if (!why.empty()) {
      const double w = EndGiveWay(t_s);
      Event(t_s, FlightEventType::kGiveWay, goal_.viewpoint, Fmt("resume after %.1f s: ", w) + why);
      PlanTo(t_s, state, goal_, "resume after giving way");
      ReserveLeg(t_s, state);
      return;
    }
    const double leg_waited = waited + leg_give_way_s_;
    // Skips happen at the refuge, never on the way there (the person is still coming).
    const bool at_refuge =
        trajectory_.empty() || t_s - trajectory_start_s_ >= trajectory_.duration_s();
    if (leg_waited > o.max_wait_s && at_refuge && phase_ == ExecutorPhase::kTransit &&
        goal_.viewpoint.is_valid()) {
      // The way stays blocked: skip the viewpoint with a reason (it is tried again at the end)
      // and go on from the refuge; the next leg is checked like any other.
      EndGiveWay(t_s);
      SkipViewpoint(t_s, Fmt("blocked by people: gave way for %.0f s", leg_waited), true);
      BeginNextViewpoint(t_s, state);
      return;
    }
    if (leg_waited > kHomeWaitFactor * o.max_wait_s && phase_ == ExecutorPhase::kReturnHome) {
      EndGiveWay(t_s);
      Event(t_s, FlightEventType::kFallback, ViewpointId(),
            Fmt("the way home stayed blocked by people for %.0f s: landing at the refuge",
                leg_waited));
      StartLanding(t_s, state);
      return;
    }
    // Still waiting; a refuge that has turned unsafe (the person turned, or another one
    // comes) is left for a new one. The way there is the MPC's to keep clear.
    // Hysteresis: the refuge is judged by the plain trigger distance (no stopping distance,
    // no growing uncertainty), the measure it was chosen by, so that a refuge is kept until a
    // person really comes for it.
    const Eigen::Vector3d refuge_W = give_way_refuge_W_;
    GiveWayOptions keep = o;
    keep.uncertainty_growth_mps = 0.0;
    const GiveWayConflict c = FindGiveWayConflict(
        keep, [&](double) { return refuge_W; }, tracks, map_.get(), 0.0, 0.0);
    if (!c.conflict || c.track_index < 0) return;
    const RefugeSearch refuge =
        FindRefuge(o, state.p_W, tracks, *map_, mission_.limits.clearance_m(),
                   mission_.bounds_min_W, mission_.bounds_max_W, TrailsAt(t_s));
    if (refuge.status.ok() && !refuge.already_safe && PlanRefuge(t_s, state, refuge, nullptr)) {
      give_way_track_id_ = tracks[c.track_index].track_id;
      give_way_refuge_W_ = refuge.p_W;
      if (refuge.evade) ++summary_.evasions;
      Event(t_s, FlightEventType::kGiveWay, goal_.viewpoint,
            Fmt("to a new refuge (%.2f, %.2f)", refuge.p_W.x(), refuge.p_W.y()) +
                (refuge.evade ? Fmt(" (evading: contact in %.1f s there, %.1f s here)",
                                    refuge.time_to_contact_s, refuge.start_time_to_contact_s)
                              : std::string()));
    }
    return;
  }
  const GiveWayConflict c =
      FindGiveWayConflict(o, vehicle_at, tracks, map_.get(), 0.0, StoppingDistance(state));
  if (!c.conflict) return;
  const RefugeSearch refuge =
      FindRefuge(o, state.p_W, tracks, *map_, mission_.limits.clearance_m(), mission_.bounds_min_W,
                 mission_.bounds_max_W, TrailsAt(t_s));
  if (refuge.status.ok() && refuge.already_safe) return;  // The MPC and governor hold back.
  std::string failure = refuge.status.ok() ? "" : refuge.status.message();
  if (failure.empty() && !PlanRefuge(t_s, state, refuge, &failure) && failure.empty()) {
    failure = "static planner failed";
  }
  if (!failure.empty()) {
    // Logged once per distinct reason; the MPC keeps avoiding as best it can.
    if (failure != last_give_way_failure_) {
      ++summary_.give_way_holds;
      Event(
          t_s, FlightEventType::kGiveWay, goal_.viewpoint,
          "cannot give way: " + failure + (o.hold_without_refuge ? "; holding the reference" : ""));
    }
    last_give_way_failure_ = failure;
    // Nothing reachable is farther from contact than here: brake, and let the MPC keep its
    // distance from rest.
    if (o.hold_without_refuge) give_way_hold_until_s_ = t_s + 2.0 / options_.check_rate_hz;
    return;
  }
  last_give_way_failure_.clear();
  giving_way_ = true;
  give_way_track_id_ = tracks[c.track_index].track_id;
  give_way_start_s_ = t_s;
  give_way_refuge_W_ = refuge.p_W;
  ++summary_.give_ways;
  if (refuge.evade) ++summary_.evasions;
  if (holding) SetPhase(t_s, ExecutorPhase::kTransit);
  Event(t_s, FlightEventType::kGiveWay, goal_.viewpoint,
        Fmt("track %.0f within %.2f m", give_way_track_id_, c.min_distance_m) +
            Fmt(" in %.1f s: to the refuge at (%.2f, ", c.time_s, refuge.p_W.x()) +
            Fmt("%.2f, %.2f)", refuge.p_W.y(), refuge.p_W.z()) +
            (refuge.retreat ? " (a retreat: no place off the person's way within reach)" : "") +
            (refuge.evade ? Fmt(" (evading: no refuge nor retreat; contact in %.1f s there, "
                                "%.1f s here)",
                                refuge.time_to_contact_s, refuge.start_time_to_contact_s)
                          : std::string()));
}

void MissionExecutor::GiveWayTick(double t_s, const VehicleState& state) {
  // Giving way to people, in every phase but take-off and landing.
  const bool give_way_phase =
      phase_ == ExecutorPhase::kTransit || phase_ == ExecutorPhase::kReturnHome ||
      phase_ == ExecutorPhase::kAlignYaw || phase_ == ExecutorPhase::kCapture;
  if (!give_way_phase) {
    giving_way_ = false;
  } else if (options_.give_way.enabled && t_s >= next_give_way_s_) {
    next_give_way_s_ = NextTick(next_give_way_s_, t_s, 1.0 / options_.check_rate_hz);
    // One prediction of the remembered people for both the give-way check and the
    // passive-safety measure (CheckGiveWay does not change the memory).
    const std::vector<DynamicObstacleTrack> tracks = tracks_.At(t_s, map_.get(), true);
    CheckGiveWay(t_s, state, tracks);
    if (BrakingRestViolation(options_.give_way, state.p_W, state.v_W,
                             mission_.limits.max_accel_mps2, tracks) >= 0) {
      ++summary_.passive_safety_violations;
      summary_.passive_safety_violation_s += 1.0 / options_.check_rate_hz;
    }
  }
}

}  // namespace vantage
