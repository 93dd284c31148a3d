// The mission executor, part: planning the way to a goal (the A* guide, the static planner
// and its start, escaping from inside the clearance).
#include "core/flight/mission_executor.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <map>
#include <utility>

#include "core/common/angles.h"
#include "core/common/percentiles.h"
#include "core/flight/internal/executor_parts.h"
#include "core/geometry/camera_view.h"
#include "core/geometry/grid_search.h"

namespace vantage {

using executor_internal::Fmt;
using executor_internal::kEscapeMarginM;
using executor_internal::kEscapeSpeedMps;
using executor_internal::kMaxAstarCells;
using executor_internal::kSpeedUpDropFraction;
using executor_internal::NearestFirstGrid;
using executor_internal::NowMs;

bool MissionExecutor::FindGuide(const Eigen::Vector3d& from_W, const Eigen::Vector3d& to_W,
                                std::vector<Eigen::Vector3d>* guide) const {
  guide->clear();
  const double r = options_.astar_resolution_m;
  const Eigen::Vector3d origin = mission_.bounds_min_W;
  const Eigen::Vector3d span = mission_.bounds_max_W - mission_.bounds_min_W;
  const Eigen::Vector3i dims = (span / r).array().ceil().cast<int>().max(1);
  const int64_t cells = static_cast<int64_t>(dims.x()) * dims.y() * dims.z();
  if (cells > kMaxAstarCells) return false;
  auto cell_of = [&](const Eigen::Vector3d& p) {
    Eigen::Vector3i c = ((p - origin) / r).array().floor().cast<int>();
    return c.cwiseMax(Eigen::Vector3i::Zero()).cwiseMin(dims - Eigen::Vector3i::Ones()).eval();
  };
  auto index_of = [&](const Eigen::Vector3i& c) {
    return (static_cast<int64_t>(c.z()) * dims.y() + c.y()) * dims.x() + c.x();
  };
  auto center_of = [&](const Eigen::Vector3i& c) {
    return (origin + (c.cast<double>().array() + 0.5).matrix() * r).eval();
  };
  const Eigen::Vector3i start = cell_of(from_W);
  const Eigen::Vector3i goal = cell_of(to_W);
  const Eigen::Vector3d goal_center = center_of(goal);

  for (const double threshold :
       {mission_.limits.clearance_m(), mission_.limits.drone_radius_m + 0.05}) {
    // 0 unknown, 1 free, 2 blocked.
    std::vector<uint8_t> free_state(cells, 0);
    std::vector<double> g(cells, std::numeric_limits<double>::infinity());
    std::vector<int64_t> parent(cells, -1);
    auto is_free = [&](const Eigen::Vector3i& c, int64_t idx) {
      if (free_state[idx] == 0) {
        const Eigen::Vector3d p = center_of(c);
        free_state[idx] = (map_->Distance(p, nullptr) >= threshold && InFence(p, 0.0)) ? 1 : 2;
      }
      return free_state[idx] == 1;
    };
    auto cell_at = [&](int64_t idx) {
      return Eigen::Vector3i(static_cast<int>(idx % dims.x()),
                             static_cast<int>((idx / dims.x()) % dims.y()),
                             static_cast<int>(idx / (static_cast<int64_t>(dims.x()) * dims.y())));
    };
    const int64_t start_idx = index_of(start);
    const int64_t goal_idx = index_of(goal);
    g[start_idx] = 0.0;
    int expansions = 0;
    bool found = false;
    BestFirstSearch(
        start_idx, (center_of(start) - goal_center).norm(),
        [&](double f, int64_t idx) {
          if (expansions >= options_.astar_max_expansions) return SearchStep::kStop;
          const double gc = g[idx];
          if (f > gc + (center_of(cell_at(idx)) - goal_center).norm() + 1e-6) {
            return SearchStep::kSkip;  // Stale entry.
          }
          if (idx == goal_idx) {
            found = true;
            return SearchStep::kStop;
          }
          ++expansions;
          return SearchStep::kExpand;
        },
        [&](int64_t idx, const auto& push) {
          const Eigen::Vector3i c = cell_at(idx);
          const double gc = g[idx];
          for (int dz = -1; dz <= 1; ++dz) {
            for (int dy = -1; dy <= 1; ++dy) {
              for (int dx = -1; dx <= 1; ++dx) {
                if (dx == 0 && dy == 0 && dz == 0) continue;
                const Eigen::Vector3i n = c + Eigen::Vector3i(dx, dy, dz);
                if ((n.array() < 0).any() || (n.array() >= dims.array()).any()) continue;
                const int64_t nidx = index_of(n);
                if (nidx != goal_idx && !is_free(n, nidx)) continue;
                const double step = r * std::sqrt(static_cast<double>(dx * dx + dy * dy + dz * dz));
                const double ng = gc + step;
                if (ng + 1e-9 < g[nidx]) {
                  g[nidx] = ng;
                  parent[nidx] = idx;
                  push(ng + (center_of(n) - goal_center).norm(), nidx);
                }
              }
            }
          }
        });
    if (!found) continue;
    std::vector<Eigen::Vector3d> cells_path;
    for (int64_t idx = goal_idx; idx >= 0; idx = parent[idx]) {
      cells_path.push_back(center_of(cell_at(idx)));
      if (idx == start_idx) break;
    }
    std::reverse(cells_path.begin(), cells_path.end());
    std::vector<Eigen::Vector3d> raw;
    raw.push_back(from_W);
    for (size_t i = 1; i + 1 < cells_path.size(); ++i) raw.push_back(cells_path[i]);
    raw.push_back(to_W);
    // Greedy shortcut: from each kept point, jump to the farthest point still in view.
    auto segment_clear = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
      const double need = std::min(threshold, map_->Distance(a, nullptr));
      const double len = (b - a).norm();
      const int n = std::max(1, static_cast<int>(std::ceil(len / (0.5 * r))));
      for (int k = 1; k <= n; ++k) {
        const Eigen::Vector3d p = a + (b - a) * (static_cast<double>(k) / n);
        if (map_->Distance(p, nullptr) < std::min(need, threshold) && k < n) return false;
      }
      return true;
    };
    guide->push_back(raw.front());
    size_t i = 0;
    while (i + 1 < raw.size()) {
      size_t j = raw.size() - 1;
      while (j > i + 1 && !segment_clear(raw[i], raw[j])) --j;
      guide->push_back(raw[j]);
      i = j;
    }
    return true;
  }
  return false;
}

KinematicState MissionExecutor::PlanStart(const VehicleState& state) const {
  KinematicState start;
  start.p_W = state.p_W;
  start.v_W = state.v_W;
  const double speed = start.v_W.norm();
  if (speed > mission_.limits.max_speed_mps) start.v_W *= mission_.limits.max_speed_mps / speed;
  if (have_setpoint_ && last_setpoint_.a_W.allFinite()) {
    // The MPC bounds each axis; the spline's limit is on the norm, so scale the norm down (a
    // start above the limit made the time scaling run away: durations of 1e26 s), and leave
    // the spline room to bend (plan_start_accel_fraction).
    start.a_W = last_setpoint_.a_W;
    const double accel = start.a_W.norm();
    const double accel_cap = options_.plan_start_accel_fraction * mission_.limits.max_accel_mps2;
    if (accel > accel_cap) start.a_W *= accel_cap / accel;
    // Near the speed limit, the part that speeds the drone up takes the spline over the limit
    // at its very start, which no time scaling can mend (the start is fixed): dropped.
    const double start_speed = start.v_W.norm();
    if (start_speed >= kSpeedUpDropFraction * mission_.limits.max_speed_mps) {
      const Eigen::Vector3d heading = start.v_W / start_speed;
      const double along = start.a_W.dot(heading);
      if (along > 0.0) start.a_W -= along * heading;
    }
  }
  return start;
}

bool MissionExecutor::PlanTrajectory(double t_s, const VehicleState& state, const Goal& goal,
                                     UniformBSpline* out, std::string* failure_out) {
  const KinematicState start = PlanStart(state);
  KinematicState end;
  end.p_W = goal.p_W;
  const bool straight = phase_ == ExecutorPhase::kTakeoff || phase_ == ExecutorPhase::kLand;
  UniformBSpline trajectory;
  std::string failure;
  const double t0 = NowMs();
  if (straight) {
    // Take-off and landing are vertical moves near the floor: a straight, time-scaled spline
    // (the static cost would push away from the floor the vehicle starts on or lands on).
    trajectory = bspline_->InitialSpline(start, end, {});
    TimeReparametrizationOptions topt;
    topt.max_speed_mps = mission_.limits.max_speed_mps;
    topt.max_accel_mps2 = mission_.limits.max_accel_mps2;
    const TimeReparametrizationSummary ts = ReparametrizeTime(start, end, topt, &trajectory);
    if (trajectory.empty()) failure = "straight spline: " + ts.status.ToString();
  } else if (injected_planner_failures_ > 0) {
    --injected_planner_failures_;
    failure = "static planner: injected solver failure";
  } else {
    std::vector<Eigen::Vector3d> guide;
    if (!FindGuide(state.p_W, goal.p_W, &guide)) {
      failure =
          Fmt("unreachable: no collision-free A* path within the geofence (clearance %.2f m at the "
              "start, %.2f m at the goal)",
              map_->Distance(state.p_W, nullptr), map_->Distance(goal.p_W, nullptr));
    } else {
      const BsplinePlanSummary s = bspline_->Plan(start, end, guide, *map_, &trajectory);
      if (!s.collision_free || trajectory.empty() ||
          s.status.code() == StatusCode::kInvalidArgument) {
        failure = "static planner: " + s.status.ToString();
      }
    }
  }
  const double ms = NowMs() - t0;
  if (!straight) {
    bspline_ms_.push_back(ms);
    if (log_ != nullptr) log_->WriteTiming(t_s, "bspline", ms);
  }
  *out = failure.empty() ? trajectory : UniformBSpline();
  *failure_out = failure;
  return failure.empty();
}

void MissionExecutor::Adopt(double t_s, const UniformBSpline& trajectory, ViewpointId viewpoint,
                            const std::string& why) {
  trajectory_ = trajectory;
  trajectory_start_s_ = t_s;
  governor_time_s_ = t_s;
  ++summary_.replans;
  Event(t_s, FlightEventType::kReplan, viewpoint,
        why + Fmt(", duration %.3f s", trajectory_.duration_s()));
}

bool MissionExecutor::FindEscape(const Eigen::Vector3d& p_W, Eigen::Vector3d* free_W) const {
  // Nearest point on a grid within relocate_radius_m with the full clearance, reached in a
  // straight line that never comes closer to an obstacle than the start.
  const double d0 = map_->Distance(p_W, nullptr);
  const auto candidates =
      NearestFirstGrid(p_W, options_.relocate_radius_m, options_.relocate_step_m);
  const double need = mission_.limits.clearance_m();
  for (const auto& [dist, c] : candidates) {
    if (!InFence(c, mission_.limits.drone_radius_m) || map_->Distance(c, nullptr) < need) continue;
    const int samples = std::max(1, static_cast<int>(std::ceil(dist / 0.05)));
    bool clear = true;
    for (int k = 1; k < samples && clear; ++k) {
      const Eigen::Vector3d p = p_W + (c - p_W) * (static_cast<double>(k) / samples);
      clear = map_->Distance(p, nullptr) >= d0 - 0.02;
    }
    if (clear) {
      *free_W = c;
      return true;
    }
  }
  return false;
}

bool MissionExecutor::PlanTo(double t_s, const VehicleState& state, const Goal& goal,
                             const char* why) {
  escaping_ = false;
  const bool straight = phase_ == ExecutorPhase::kTakeoff || phase_ == ExecutorPhase::kLand;
  const double d0 = map_->Distance(state.p_W, nullptr);
  Eigen::Vector3d free_W;
  if (!straight && d0 < options_.bspline.collision_distance_m + kEscapeMarginM &&
      FindEscape(state.p_W, &free_W)) {
    // Inside the collision distance (squeezed there by the MPC, or by a wall the map learnt
    // late) no optimized spline is collision-free from its first point, and every leg would
    // fail in turn: get out first, in a straight line, then plan the leg.
    const KinematicState start = PlanStart(state);
    KinematicState end;
    end.p_W = free_W;
    UniformBSpline escape = bspline_->InitialSpline(start, end, {});
    TimeReparametrizationOptions topt;
    topt.max_speed_mps = std::min(mission_.limits.max_speed_mps, kEscapeSpeedMps);
    topt.max_accel_mps2 = mission_.limits.max_accel_mps2;
    ReparametrizeTime(start, end, topt, &escape);
    if (!escape.empty()) {
      escaping_ = true;
      Adopt(t_s, escape, goal.viewpoint,
            Fmt("escape: %.3f m from an obstacle, to a pose %.3f m away first", d0,
                (free_W - state.p_W).norm()));
      return true;
    }
  }
  UniformBSpline trajectory;
  std::string failure;
  PlanTrajectory(t_s, state, goal, &trajectory, &failure);
  if (!failure.empty()) {
    ++summary_.plan_failures;
    ++consecutive_plan_failures_;
    trajectory_ = UniformBSpline();
    Event(t_s, FlightEventType::kPlanFailed, goal.viewpoint, failure);
    last_plan_failure_ = failure;
    // The next attempt waits for the next periodic check, not the next tick.
    next_check_s_ = t_s + 1.0 / options_.check_rate_hz;
    return false;
  }
  consecutive_plan_failures_ = 0;
  Adopt(t_s, trajectory, goal.viewpoint, why);
  return true;
}

}  // namespace vantage
