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
#include "core/geometry/camera_view.h"

namespace vantage {
namespace {

// A viewpoint position closer than drone radius + this to any obstacle is blocked, metres.
constexpr double kPositionBlockedExtraM = 0.1;
// A viewpoint moved off an obstacle stays at its new pose while the pose keeps the collision
// clearance; when it has to move again, it goes where it has this much more, metres (a voxel).
constexpr double kRelocateHysteresisM = 0.1;
// Spacing of the surface samples generated on the mission's segments, metres.
constexpr double kSurfaceSampleSpacingM = 0.25;
// Largest A* grid accepted, cells (about 17 bytes a cell).
constexpr int64_t kMaxAstarCells = 8000000;
// Escape: a start closer than the collision distance plus this [m] gets out first, at this
// speed [m/s] at most.
constexpr double kEscapeMarginM = 0.02;
constexpr double kEscapeSpeedMps = 0.3;
// While giving way, a clear way on is looked for at most this often, seconds.
constexpr double kGiveWayReleaseRetryS = 1.0;
// The way home waits this many times give_way.max_wait_s for people before landing where the
// drone is (a refuge).
constexpr double kHomeWaitFactor = 4.0;
// A plan that starts faster than this fraction of the speed limit starts with no acceleration
// along its velocity (PlanStart).
constexpr double kSpeedUpDropFraction = 0.9;
// At most this many viewpoints in a row are deferred to the end because the way there was
// not clear of people; then the drone waits for the way to the next one.
constexpr int kMaxDeferralsInRow = 3;

// Points on a `step_m` grid around center_W within radius_m, the centre excluded, nearest first
// (ties in a fixed order: x outermost, then y, then z). Relocation and escape search these.
std::vector<std::pair<double, Eigen::Vector3d>> NearestFirstGrid(const Eigen::Vector3d& center_W,
                                                                 double radius_m, double step_m) {
  const int n = static_cast<int>(std::floor(radius_m / step_m));
  std::vector<std::pair<double, Eigen::Vector3d>> candidates;
  for (int i = -n; i <= n; ++i) {
    for (int j = -n; j <= n; ++j) {
      for (int k = -n; k <= n; ++k) {
        const Eigen::Vector3d off(i * step_m, j * step_m, k * step_m);
        const double dist = off.norm();
        if (dist > radius_m + 1e-9 || dist == 0.0) continue;
        candidates.push_back({dist, center_W + off});
      }
    }
  }
  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  return candidates;
}

// How long after the people guard's last evasion setpoint the evasion limits still hold:
// time to brake from the evasion speed [s].
constexpr double kEvasionSettleS = 2.0;
// Braking after an evasion lasts while the speed is above the cruise times this.
constexpr double kEvasionBrakeAboveCruise = 1.05;

// The next time of a periodic task due at `next_s` and run at `t_s`: one period later, or one
// period after now when the task fell behind (a paused phase), so it never runs every tick.
double NextTick(double next_s, double t_s, double period_s) {
  next_s += period_s;
  return next_s <= t_s ? t_s + period_s : next_s;
}

double NowMs() {
  return std::chrono::duration<double, std::milli>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

TimingStats Percentiles(std::vector<double> ms) {
  TimingStats s;
  s.count = static_cast<int>(ms.size());
  if (ms.empty()) return s;
  const std::vector<double> q = NearestRankPercentiles(std::move(ms), {0.5, 0.99, 1.0});
  s.median_ms = q[0];
  s.p99_ms = q[1];
  s.max_ms = q[2];
  return s;
}

std::string Fmt(const char* format, double a, double b = 0.0, double c = 0.0) {
  char buffer[256];
  std::snprintf(buffer, sizeof(buffer), format, a, b, c);
  return buffer;
}

// Surface samples on the rectangles of the mission's segments, for the view-angle planner.
std::vector<SurfaceSample> SamplesFromSegments(const std::vector<Segment>& segments) {
  std::vector<SurfaceSample> samples;
  for (const Segment& seg : segments) {
    if (!seg.center_W.allFinite() || !seg.axes_W.allFinite() || !seg.normal_W.allFinite() ||
        seg.normal_W.norm() < 1e-9) {
      continue;
    }
    const double ex = std::max(0.0, seg.extent_m(0));
    const double ey = std::max(0.0, seg.extent_m(1));
    const int nx = std::max(1, static_cast<int>(std::ceil(ex / kSurfaceSampleSpacingM)));
    const int ny = std::max(1, static_cast<int>(std::ceil(ey / kSurfaceSampleSpacingM)));
    for (int i = 0; i < nx; ++i) {
      for (int j = 0; j < ny; ++j) {
        SurfaceSample s;
        const double u = ((i + 0.5) / nx - 0.5) * ex;
        const double w = ((j + 0.5) / ny - 0.5) * ey;
        s.p_W = seg.center_W + u * seg.axes_W.col(0) + w * seg.axes_W.col(1);
        s.n_W = seg.normal_W.normalized();
        samples.push_back(s);
      }
    }
  }
  return samples;
}

bool FiniteTrack(const DynamicObstacleTrack& t) {
  return t.center_W.allFinite() && t.velocity_W.allFinite() && t.half_size_m.allFinite() &&
         (t.half_size_m.array() > 0.0).all();
}

}  // namespace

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
    using Entry = std::pair<double, int64_t>;
    std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> open;
    const int64_t start_idx = index_of(start);
    const int64_t goal_idx = index_of(goal);
    g[start_idx] = 0.0;
    open.push({(center_of(start) - goal_center).norm(), start_idx});
    int expansions = 0;
    bool found = false;
    while (!open.empty() && expansions < options_.astar_max_expansions) {
      const auto [f, idx] = open.top();
      open.pop();
      const Eigen::Vector3i c(static_cast<int>(idx % dims.x()),
                              static_cast<int>((idx / dims.x()) % dims.y()),
                              static_cast<int>(idx / (static_cast<int64_t>(dims.x()) * dims.y())));
      const double gc = g[idx];
      if (f > gc + (center_of(c) - goal_center).norm() + 1e-6) continue;  // Stale entry.
      if (idx == goal_idx) {
        found = true;
        break;
      }
      ++expansions;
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
              open.push({ng + (center_of(n) - goal_center).norm(), nidx});
            }
          }
        }
      }
    }
    if (!found) continue;
    std::vector<Eigen::Vector3d> cells_path;
    for (int64_t idx = goal_idx; idx >= 0; idx = parent[idx]) {
      const Eigen::Vector3i c(static_cast<int>(idx % dims.x()),
                              static_cast<int>((idx / dims.x()) % dims.y()),
                              static_cast<int>(idx / (static_cast<int64_t>(dims.x()) * dims.y())));
      cells_path.push_back(center_of(c));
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

FlightSetpoint MissionExecutor::Step(double t_s, const ExecutorInputs& inputs) {
  ++summary_.steps;
  if (!std::isfinite(t_s)) t_s = last_t_s_;
  const double dt = started_ ? std::max(0.0, t_s - last_t_s_) : 0.0;
  t_s = std::max(t_s, last_t_s_);
  last_t_s_ = t_s;
  fallback_why_.clear();

  const VehicleState* in = inputs.state;
  const bool state_ok = in != nullptr && in->valid && in->p_W.allFinite() && in->v_W.allFinite() &&
                        std::isfinite(in->yaw_rad);
  if (state_ok && started_ && last_state_time_s_ >= 0.0 &&
      t_s - last_state_time_s_ <= options_.state_timeout_s) {
    // A jump of the estimate: farther from the last one than the mean velocity explains.
    const Eigen::Vector3d expected_W =
        last_state_.p_W + 0.5 * (last_state_.v_W + in->v_W) * (t_s - last_state_time_s_);
    const double jump_m = (in->p_W - expected_W).norm();
    if (jump_m > options_.state_jump_m) {
      ++summary_.state_jumps;
      Event(t_s, FlightEventType::kFallback, goal_.viewpoint,
            Fmt("state estimate jumped by %.2f m: braking, then re-planning from the new estimate",
                jump_m));
      jump_settle_until_s_ = t_s + options_.state_jump_settle_s;
      replan_after_jump_ = true;
      // The map and the estimate now disagree by the jump: what the scans look like against
      // the map from here is the new normal, not a wrong scan pose.
      scan_explained_history_.clear();
      scan_sector_history_.clear();
      mpc_->Reset();
    }
  }
  if (state_ok) {
    last_state_ = *in;
    last_state_time_s_ = t_s;
    if (state_dropout_) {
      state_dropout_ = false;
      Event(t_s, FlightEventType::kSensorRecovered, goal_.viewpoint, "state");
    }
  }
  if (!started_) {
    if (!state_ok || !status_.ok()) {
      // Unusable executor: hold where the vehicle is. No state yet: a zero-velocity setpoint at
      // the mission start (adapters must not forward setpoints before they have a state).
      FlightSetpoint sp = state_ok ? Hover(t_s, in->p_W, in->yaw_rad)
                                   : Hover(t_s, mission_.start_p_W, mission_.start_yaw_rad);
      last_setpoint_ = sp;
      return sp;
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
  }
  VehicleState state = last_state_;
  state.t_s = t_s;
  if (!state_ok && t_s - last_state_time_s_ > options_.state_timeout_s && !state_dropout_) {
    state_dropout_ = true;
    ++summary_.sensor_dropouts;
    Event(t_s, FlightEventType::kSensorDropout, goal_.viewpoint, "state");
  }

  if (state_ok) {
    summary_.min_clearance_m =
        std::min(summary_.min_clearance_m, map_->Distance(state.p_W, nullptr));
    if (have_prev_position_) summary_.path_length_m += (state.p_W - prev_position_W_).norm();
    prev_position_W_ = state.p_W;
    have_prev_position_ = true;
  }

  // Obstacle tracks: the report, plus the people perception stopped reporting, coasting until
  // their place is seen empty (core/flight/track_memory.h).
  if (inputs.obstacles != nullptr) {
    std::vector<DynamicObstacleTrack> reported;
    for (const DynamicObstacleTrack& t : inputs.obstacles->tracks) {
      if (FiniteTrack(t)) reported.push_back(t);
    }
    const double new_time_s = std::isfinite(inputs.obstacles->t_s) ? inputs.obstacles->t_s : t_s;
    const int seen_before = tracks_.seen_empty_drops();
    const int aged_before = tracks_.age_drops();
    tracks_.Update(
        new_time_s, reported, state.p_W,
        [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
          return !map_->CastRay(a, b).hit;
        },
        map_.get());
    summary_.tracks_seen_empty += tracks_.seen_empty_drops() - seen_before;
    summary_.tracks_forgotten += tracks_.age_drops() - aged_before;
    tracks_time_s_ = new_time_s;
    have_tracks_ = true;
    if (!reported.empty()) people_seen_ = true;
  }
  // No report at all for longer than a coast: perception itself is gone.
  if (have_tracks_ && t_s - tracks_time_s_ > options_.tracks.max_coast_s) tracks_.Clear();

  // LiDAR scans. A scan of which most returns are unusable (non-finite, or inside the
  // sensor's blind zone: a LiDAR reporting NaN or zero ranges) is refused whole, as if it had
  // not come; a run of them is a LiDAR dropout below.
  bool scan_usable = inputs.cloud != nullptr && inputs.cloud->T_WS.matrix().allFinite();
  const bool scan_checked = scan_usable && !inputs.cloud->points_S.empty();
  if (scan_checked) {
    const double min_sq = map_->options().min_range_m * map_->options().min_range_m;
    size_t unusable = 0;
    for (const Eigen::Vector3d& q : inputs.cloud->points_S) {
      if (!q.allFinite() || q.squaredNorm() < min_sq) ++unusable;
    }
    const size_t total = inputs.cloud->points_S.size();
    scan_usable = 2 * unusable <= total;
    if (!scan_usable) {
      ++summary_.scans_rejected;
      if (!scan_rejected_) {
        Event(t_s, FlightEventType::kFallback, goal_.viewpoint,
              Fmt("lidar scan refused: %.0f of ", static_cast<double>(unusable)) +
                  std::to_string(total) + " returns non-finite or in the blind zone");
      }
    }
  }
  std::vector<DynamicObstacleTrack> scan_tracks;
  if (scan_usable) scan_tracks = TracksAt(t_s);
  if (scan_usable && options_.scan_consistency_ratio > 0.0 && !inputs.cloud->points_S.empty()) {
    // Scan-to-map consistency: how many returns land where the map (or a track) has
    // something. Every k-th return, at most about 400, within the sensor's range.
    const std::vector<Eigen::Vector3d>& points = inputs.cloud->points_S;
    const size_t step = std::max<size_t>(1, points.size() / 400);
    const double max_sq = map_->options().max_range_m * map_->options().max_range_m;
    const double min_sq = map_->options().min_range_m * map_->options().min_range_m;
    // Per azimuth sector of the sensor: a new obstacle blocks a few sectors, a wrong pose
    // moves the returns of all of them.
    constexpr int kSectors = 12;
    std::array<int, kSectors> sector_considered{};
    std::array<int, kSectors> sector_explained{};
    size_t considered = 0;
    size_t explained = 0;
    for (size_t i = 0; i < points.size(); i += step) {
      const Eigen::Vector3d& q = points[i];
      if (!q.allFinite() || q.squaredNorm() < min_sq || q.squaredNorm() > max_sq) continue;
      const Eigen::Vector3d p_W = inputs.cloud->T_WS * q;
      // Floor and ceiling returns stay on their planes when the pose is off sideways or in
      // yaw, so they prove nothing: only returns between the geofence's floor and top, 0.25 m
      // inside, count.
      if (p_W.z() < mission_.bounds_min_W.z() + 0.25 ||
          p_W.z() > mission_.bounds_max_W.z() - 0.25) {
        continue;
      }
      ++considered;
      bool near = map_->Distance(p_W, nullptr) <= options_.scan_explained_m;
      for (size_t k = 0; !near && k < scan_tracks.size(); ++k) {
        const DynamicObstacleTrack& tr = scan_tracks[k];
        near = ((p_W - tr.center_W).cwiseAbs() - tr.half_size_m).maxCoeff() <=
               options_.scan_explained_m;
      }
      const double azimuth = std::atan2(q.y(), q.x()) + kPi;  // [0, 2 pi]
      const int sector = std::min(kSectors - 1, static_cast<int>(azimuth / (2.0 * kPi) * kSectors));
      ++sector_considered[sector];
      if (near) {
        ++explained;
        ++sector_explained[sector];
      }
    }
    int sectors_seen = 0;
    int sectors_ok = 0;
    for (int k = 0; k < kSectors; ++k) {
      if (sector_considered[k] < 5) continue;
      ++sectors_seen;
      if (2 * sector_explained[k] >= sector_considered[k]) ++sectors_ok;
    }
    if (sectors_seen >= 4 && considered >= 30) {
      // Two scores: the fraction of returns explained, and the fraction of sectors whose
      // returns are mostly explained. A new obstacle lowers the first but few sectors; a wrong
      // pose lowers both. The scan is refused when both fall below scan_consistency_ratio
      // times their medians over the last accepted scans.
      const double point_score = static_cast<double>(explained) / static_cast<double>(considered);
      const double sector_score =
          static_cast<double>(sectors_ok) / static_cast<double>(sectors_seen);
      bool consistent = true;
      double point_median = 0.0;
      double sector_median = 0.0;
      const auto median_of = [](std::vector<double> v) {
        std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
        return v[v.size() / 2];
      };
      if (scan_explained_history_.size() >= 5) {
        point_median = median_of(scan_explained_history_);
        sector_median = median_of(scan_sector_history_);
        consistent = point_score >= options_.scan_consistency_ratio * point_median ||
                     sector_score >= options_.scan_consistency_ratio * sector_median;
      }
      if (!consistent && scan_inconsistent_ &&
          t_s - scan_inconsistent_since_s_ >= options_.scan_max_refusal_s) {
        // Never blind for long: a disagreement that lasts is the world or the estimate, not
        // one bad scan. Take the scans again, from a new baseline.
        Event(t_s, FlightEventType::kFallback, goal_.viewpoint,
              Fmt("lidar scans have disagreed with the map for %.1f s: taking them again "
                  "(the estimate or the map may be off)",
                  t_s - scan_inconsistent_since_s_));
        scan_explained_history_.clear();
        scan_sector_history_.clear();
        consistent = true;
        scan_inconsistent_ = false;
      }
      if (!consistent && !scan_inconsistent_) scan_inconsistent_since_s_ = t_s;
      if (consistent && scan_inconsistent_) {
        Event(t_s, FlightEventType::kSensorRecovered, goal_.viewpoint,
              Fmt("lidar scans consistent with the map again (%.0f%% of returns, ",
                  100.0 * point_score) +
                  Fmt("%.0f%% of directions)", 100.0 * sector_score));
      }
      scan_inconsistent_ = !consistent;
      if (consistent) {
        scan_explained_history_.push_back(point_score);
        scan_sector_history_.push_back(sector_score);
        if (scan_explained_history_.size() > 20) {
          scan_explained_history_.erase(scan_explained_history_.begin());
          scan_sector_history_.erase(scan_sector_history_.begin());
        }
      } else {
        scan_usable = false;
        ++summary_.scans_rejected;
        ++summary_.scans_inconsistent;
        if (!scan_rejected_) {  // Once per run of refused scans.
          Event(t_s, FlightEventType::kFallback, goal_.viewpoint,
                Fmt("lidar scan refused: %.0f%% of its returns ", 100.0 * point_score) +
                    Fmt("and %.0f%% of its directions match the map ", 100.0 * sector_score) +
                    Fmt("(typically %.0f%% ", 100.0 * point_median) +
                    Fmt("and %.0f%%): its pose looks wrong", 100.0 * sector_median));
        }
      }
    }
  }
  if (scan_checked) scan_rejected_ = !scan_usable;
  if (scan_usable) {
    const double t0 = NowMs();
    map_->InsertScan(inputs.cloud->points_S, inputs.cloud->T_WS, scan_tracks);
    const double ms = NowMs() - t0;
    map_insert_ms_.push_back(ms);
    if (log_ != nullptr) log_->WriteTiming(t_s, "map_insert", ms);
    ++summary_.scans_inserted;
    last_scan_time_s_ = t_s;
    if (scan_dropout_) {
      scan_dropout_ = false;
      Event(t_s, FlightEventType::kSensorRecovered, goal_.viewpoint, "lidar");
    }
  } else if (last_scan_time_s_ >= 0.0 && !scan_dropout_ &&
             t_s - last_scan_time_s_ > options_.scan_timeout_s) {
    scan_dropout_ = true;
    ++summary_.sensor_dropouts;
    Event(t_s, FlightEventType::kSensorDropout, goal_.viewpoint, "lidar");
  }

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

  const bool moving_phase = phase_ == ExecutorPhase::kTakeoff ||
                            phase_ == ExecutorPhase::kTransit ||
                            phase_ == ExecutorPhase::kReturnHome || phase_ == ExecutorPhase::kLand;
  // Periodic checks: blocked goal, leg time-out, replan trigger.
  // (None while giving way: the refuge leg is neither re-planned to the goal nor timed out.)
  if (moving_phase && !giving_way_ && t_s >= next_check_s_) {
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
    if (escaping_ &&
        (trajectory_.empty() || t_s - trajectory_start_s_ >= trajectory_.duration_s() ||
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
  return Finish(t_s, state, sp, source);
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
