// The mission executor, part: the viewpoints in turn (blocked viewpoints and Alg. 2, skipping,
// revisits, landing, the camera record).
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
using executor_internal::kMaxDeferralsInRow;
using executor_internal::kPositionBlockedExtraM;
using executor_internal::kRelocateHysteresisM;
using executor_internal::NearestFirstGrid;
using executor_internal::NowMs;

bool MissionExecutor::ResolveBlocked(double t_s, const VehicleState& state, Goal* goal,
                                     std::string* reason) {
  const int index = viewpoint_index_;
  const Viewpoint& vp = mission_.viewpoints[index];
  ViewpointRecord& record = summary_.viewpoints[index];
  const VehicleLimits& lim = mission_.limits;
  goal->p_W = vp.p_W;
  goal->yaw_rad = vp.yaw_rad;
  goal->viewpoint = vp.id;

  const double d = map_->Distance(vp.p_W, nullptr);
  bool position_blocked =
      map_->IsOccupied(vp.p_W) || d < lim.drone_radius_m + kPositionBlockedExtraM;
  bool sight_cut = false;
  std::string why = position_blocked ? Fmt("position %.3f m from an obstacle", d) : "";
  if (view_angle_ != nullptr && map_->NewOccupiedCount() > 0) {
    const std::vector<BlockedViewpoint> blocked = view_angle_->UpdateBlockedViewpoints(*map_, {vp});
    for (const BlockedViewpoint& b : blocked) {
      if (b.reason == BlockReason::kInsideObstacle && !position_blocked) {
        position_blocked = true;
        why = "position in or near newly occupied space";
      } else if (b.reason == BlockReason::kLineOfSightCut) {
        sight_cut = true;
        if (why.empty()) {
          why = "line of sight cut to " + std::to_string(b.occluded_cells) + " of " +
                std::to_string(b.nominal_cells) + " surface cells";
        }
      }
    }
  }
  if (!position_blocked && !sight_cut) return true;
  if (record.reason.empty()) {
    ++summary_.viewpoints_blocked;
    record.reason = why;
    Event(t_s, FlightEventType::kBlocked, vp.id, why);
  }

  if (position_blocked) {
    // `margin_m`: extra clearance asked of a new pose beyond the collision clearance.
    auto free_pose = [&](const Eigen::Vector3d& p, double margin_m) {
      return InFence(p, lim.drone_radius_m) &&
             map_->Distance(p, nullptr) >= lim.clearance_m() + margin_m &&
             !map_->NewOccupiedWithin(p, options_.view_angle.blocked_clearance_m);
    };
    bool found = false;
    // Hysteresis: a pose this viewpoint was already moved to is kept while it stays free and
    // reachable. When it does not, the next pose is, where one exists, kRelocateHysteresisM
    // clearer than the full clearance. Re-choosing the nearest pose that just passed at every
    // check let each scan of the obstacle (seen from a new side, its shadow growing) move the
    // goal by a few centimetres, and the drone chased the goal until the leg timed out. The
    // first choice keeps no margin: the nearest free pose sees most of what the viewpoint was
    // for (asking the margin there too cost coverage on the development worlds).
    const bool relocated_before = record.outcome == ViewpointOutcome::kRelocated &&
                                  goal_.viewpoint == vp.id && (goal_.p_W - vp.p_W).norm() > 1e-9;
    if (relocated_before && free_pose(goal_.p_W, 0.0)) {
      std::vector<Eigen::Vector3d> guide;
      if (FindGuide(state.p_W, goal_.p_W, &guide)) {
        goal->p_W = goal_.p_W;
        found = true;
      }
    }
    // Nearest free pose: candidates on a grid around the viewpoint, nearest first (ties in a
    // fixed order), with full clearance (+ `margin_m`), inside the fence and reachable by A*
    // (at most 5 A* attempts). Only built when the kept pose will not do.
    std::vector<std::pair<double, Eigen::Vector3d>> candidates;
    if (!found) {
      candidates = NearestFirstGrid(vp.p_W, options_.relocate_radius_m, options_.relocate_step_m);
    }
    auto relocate = [&](double margin_m) {
      int astar_tries = 0;
      for (const auto& [dist, p] : candidates) {
        if (!free_pose(p, margin_m)) continue;
        if (astar_tries++ >= 5) return false;
        std::vector<Eigen::Vector3d> guide;
        if (!FindGuide(state.p_W, p, &guide)) continue;
        goal->p_W = p;
        const bool same = goal_.viewpoint == vp.id && (goal_.p_W - p).norm() < 1e-9;
        if (!same)
          Event(t_s, FlightEventType::kRelocated, vp.id,
                Fmt("moved %.3f m to a free pose (clearance %.3f m)", dist,
                    map_->Distance(p, nullptr)));
        return true;
      }
      return false;
    };
    if (!found && relocated_before) found = relocate(kRelocateHysteresisM);
    if (!found) found = relocate(0.0);
    if (!found) {
      *reason = "blocked (" + why + ") and no reachable free pose within " +
                Fmt("%.2f m", options_.relocate_radius_m);
      return false;
    }
    record.outcome = ViewpointOutcome::kRelocated;
  }
  // The capture yaw stays the nominal one: the view-angle planner adds a view after the
  // nominal capture instead (TakeExtraView).
  return true;
}

bool MissionExecutor::TakeExtraView(double t_s) {
  if (view_angle_ == nullptr || extra_view_of_ == viewpoint_index_) return false;
  ViewpointRecord& record = summary_.viewpoints[viewpoint_index_];
  if (record.reason.empty()) return false;  // Only at blocked viewpoints (Alg. 2).
  extra_view_of_ = viewpoint_index_;
  const double t0 = NowMs();
  const ViewAngleSummary s =
      view_angle_->SelectExtraYaw(*map_, goal_.p_W, goal_.yaw_rad, record.id);
  const double ms = NowMs() - t0;
  view_angle_ms_.push_back(ms);
  if (log_ != nullptr) log_->WriteTiming(t_s, "view_angle", ms);
  if (!s.status.ok() || !std::isfinite(s.yaw_rad) ||
      std::abs(WrapAngle(s.yaw_rad - goal_.yaw_rad)) < options_.yaw_tolerance_rad) {
    return false;
  }
  if (record.outcome != ViewpointOutcome::kRelocated) record.outcome = ViewpointOutcome::kAdapted;
  Event(t_s, FlightEventType::kViewAngleAdapted, record.id,
        Fmt("yaw %.5f rad: one more view after the nominal capture (adds %.3f, the nominal view "
            "%.3f)",
            s.yaw_rad, s.score, s.incumbent_score));
  goal_.yaw_rad = s.yaw_rad;
  SetPhase(t_s, ExecutorPhase::kAlignYaw);
  return true;
}

void MissionExecutor::SkipViewpoint(double t_s, const std::string& reason, bool blocked_by_people) {
  ViewpointRecord& record = summary_.viewpoints[viewpoint_index_];
  record.outcome = ViewpointOutcome::kSkipped;
  record.reason = reason;
  ++summary_.viewpoints_skipped;
  if (view_angle_ != nullptr) view_angle_->MarkViewpointDone(record.id);
  ++outcome_events_;
  Event(t_s, FlightEventType::kSkipped, record.id, reason);
  if (blocked_by_people) {
    ++summary_.viewpoints_blocked_by_people;
    if (!revisiting_ && options_.revisit_blocked) revisit_.push_back(viewpoint_index_);
  }
  AdvanceViewpoint();
}

void MissionExecutor::AdvanceViewpoint() {
  const int count = static_cast<int>(mission_.viewpoints.size());
  if (!revisiting_) {
    ++viewpoint_index_;
    return;
  }
  ++revisit_pos_;
  viewpoint_index_ = revisit_pos_ < revisit_.size() ? revisit_[revisit_pos_] : count;
  if (viewpoint_index_ < count) PrepareRevisit();
}

void MissionExecutor::PrepareRevisit() {
  ViewpointRecord& record = summary_.viewpoints[viewpoint_index_];
  if (record.outcome == ViewpointOutcome::kSkipped) --summary_.viewpoints_skipped;
  record.outcome = ViewpointOutcome::kPending;
  record.reason.clear();
}

bool MissionExecutor::StartRevisit(double t_s) {
  if (revisiting_ || revisit_.empty() || !options_.revisit_blocked) return false;
  revisiting_ = true;
  revisit_pos_ = 0;
  viewpoint_index_ = revisit_[0];
  PrepareRevisit();
  Event(t_s, FlightEventType::kGiveWay, ViewpointId(),
        Fmt("trying again the %.0f viewpoints that people blocked",
            static_cast<double>(revisit_.size())));
  return true;
}

void MissionExecutor::BeginNextViewpoint(double t_s, const VehicleState& state) {
  const int count = static_cast<int>(mission_.viewpoints.size());
  trajectory_ = UniformBSpline();
  consecutive_plan_failures_ = 0;
  while (viewpoint_index_ < count) {
    const Viewpoint& vp = mission_.viewpoints[viewpoint_index_];
    if (!InFence(vp.p_W, 0.0)) {
      Event(t_s, FlightEventType::kGeofence, vp.id, "viewpoint outside the geofence");
      SkipViewpoint(t_s, "outside the geofence");
      continue;
    }
    Goal goal;
    std::string reason;
    if (!ResolveBlocked(t_s, state, &goal, &reason)) {
      SkipViewpoint(t_s, reason);
      continue;
    }
    goal_ = goal;
    if (!GoalOffTrails(t_s)) {
      // On the route of a person who is about: waiting does not help while they walk it, so
      // the viewpoint is put off to the end at once (and, on the second round, given up).
      SkipViewpoint(t_s, OnRouteReason(), true);
      continue;
    }
    new_voxels_seen_ = map_->NewOccupiedCount();
    SetPhase(t_s, ExecutorPhase::kTransit);
    leg_start_s_ = t_s;
    leg_give_way_s_ = 0.0;
    leg_deadline_s_ = t_s + options_.leg_timeout_extra_s +
                      options_.leg_timeout_factor * (goal_.p_W - state.p_W).norm() /
                          mission_.limits.max_speed_mps;
    PlanTo(t_s, state, goal_, "new goal");
    if (!ReserveLeg(t_s, state)) {
      // Not clear of people: a few viewpoints in a row may be deferred to the end (the next
      // ones may lead elsewhere, into a room); then the drone waits for the way.
      if (!revisiting_ && options_.revisit_blocked && deferrals_in_row_ < kMaxDeferralsInRow) {
        giving_way_ = false;
        ++deferrals_in_row_;
        SkipViewpoint(t_s, "deferred: the way there was not clear of people", true);
        continue;
      }
    }
    return;
  }
  if (StartRevisit(t_s)) {
    BeginNextViewpoint(t_s, state);
    return;
  }
  goal_ = Goal();
  if (mission_.return_to_start) {
    goal_.p_W = mission_.start_p_W;
    goal_.yaw_rad = mission_.start_yaw_rad;
    SetPhase(t_s, ExecutorPhase::kReturnHome);
    leg_give_way_s_ = 0.0;
    leg_deadline_s_ = t_s + options_.leg_timeout_extra_s +
                      options_.leg_timeout_factor * (goal_.p_W - state.p_W).norm() /
                          mission_.limits.max_speed_mps;
    PlanTo(t_s, state, goal_, "return home");
    ReserveLeg(t_s, state);
    return;
  }
  StartLanding(t_s, state);
}

void MissionExecutor::StartLanding(double t_s, const VehicleState& state) {
  if (!options_.land_at_end) {
    goal_ = Goal();
    goal_.p_W = state.p_W;
    goal_.yaw_rad = yaw_cmd_rad_;
    SetPhase(t_s, ExecutorPhase::kDone);
    Event(t_s, FlightEventType::kMissionDone, ViewpointId(), "hovering");
    return;
  }
  goal_ = Goal();
  const double land_z = home_p_W_.z() + options_.land_height_m;
  goal_.p_W = Eigen::Vector3d(state.p_W.x(), state.p_W.y(), land_z);
  goal_.p_W = goal_.p_W.cwiseMax(mission_.bounds_min_W).cwiseMin(mission_.bounds_max_W);
  // The column below must be clear down to the landing height: the mission's clearance down
  // to that much above it, the drone's radius below (where the floor itself may be that close).
  // The last viewpoint may stand above an unforeseen box. Else land at the nearest place whose
  // column is clear (rings of 0.2 m up to 3 m, a fixed order); the static planner finds the
  // way there.
  const VehicleLimits& lim = mission_.limits;
  const double low_z = land_z + lim.clearance_m();
  // The map's distances are between voxel centres: a surface inside an occupied voxel can be
  // up to half the voxel's diagonal nearer than the distance reads. The mission's clearance
  // covers that; the bare radius near the ground does not, so it gets the half diagonal.
  const double low_need_m =
      lim.drone_radius_m + 0.5 * std::sqrt(3.0) * map_->options().resolution_m;
  auto column_clear = [&](const Eigen::Vector2d& xy) {
    const double top = std::max(state.p_W.z(), land_z);
    for (double z = top; z >= land_z - 1e-9; z -= 0.1) {
      const Eigen::Vector3d p(xy.x(), xy.y(), z);
      const double need = z >= low_z ? lim.clearance_m() : low_need_m;
      if (!InFence(p, 0.0) || map_->Distance(p, nullptr) < need) return false;
    }
    return true;
  };
  const Eigen::Vector2d here = goal_.p_W.head<2>();
  if (!column_clear(here)) {
    constexpr int kAngles = 16;
    bool found = false;
    for (int ring = 1; ring <= 15 && !found; ++ring) {
      for (int k = 0; k < kAngles && !found; ++k) {
        const double a = 2.0 * kPi * k / kAngles;
        const Eigen::Vector2d xy = here + 0.2 * ring * Eigen::Vector2d(std::cos(a), std::sin(a));
        if (!column_clear(xy)) continue;
        found = true;
        goal_.p_W.head<2>() = xy;
        Event(t_s, FlightEventType::kFallback, ViewpointId(),
              Fmt("landing at (%.2f, ", xy.x()) +
                  Fmt("%.2f): the column below the drone is not clear", xy.y()));
      }
    }
    if (!found) {
      Event(t_s, FlightEventType::kFallback, ViewpointId(),
            "no clear landing column within 3 m: landing where the drone is");
    }
  }
  goal_.yaw_rad = yaw_cmd_rad_;
  SetPhase(t_s, ExecutorPhase::kLand);
  PlanTo(t_s, state, goal_, "landing");
}

void MissionExecutor::AfterGoalReached(double t_s, const VehicleState& state) {
  switch (phase_) {
    case ExecutorPhase::kTakeoff:
      BeginNextViewpoint(t_s, state);
      break;
    case ExecutorPhase::kTransit:
      Event(t_s, FlightEventType::kReached, goal_.viewpoint,
            Fmt("at %.3f m from the goal", (state.p_W - goal_.p_W).norm()));
      SetPhase(t_s, ExecutorPhase::kAlignYaw);
      break;
    case ExecutorPhase::kReturnHome:
      StartLanding(t_s, state);
      break;
    case ExecutorPhase::kLand:
      SetPhase(t_s, ExecutorPhase::kDone);
      Event(t_s, FlightEventType::kMissionDone, ViewpointId(), "landed");
      break;
    default:
      break;
  }
}

void MissionExecutor::LogCamera(double t_s, const VehicleState& state) {
  const bool capturing = phase_ == ExecutorPhase::kCapture;
  const ViewpointId id = capturing ? goal_.viewpoint : ViewpointId();
  ++summary_.camera_frames;
  if (capturing) ++capture_frames_;
  if (log_ != nullptr) {
    log_->WriteCamera(t_s, state.p_W, state.yaw_rad, mission_.camera.pitch_rad, id, capturing);
  }
  // Every frame counts, in transit too: the report's coverage counts every frame as well.
  if (view_angle_ != nullptr) view_angle_->MarkScanned(*map_, state.p_W, state.yaw_rad);
}

}  // namespace vantage
