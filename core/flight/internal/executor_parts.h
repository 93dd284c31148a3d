#pragma once

// The mission executor's private constants and helpers, shared by its source files
// (mission_executor*.cc). Not part of the library's interface: nothing outside the executor
// includes this.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "core/common/percentiles.h"
#include "core/flight/mission_executor.h"

namespace vantage {
namespace executor_internal {

// A viewpoint position closer than drone radius + this to any obstacle is blocked, metres.
inline constexpr double kPositionBlockedExtraM = 0.1;
// A viewpoint moved off an obstacle stays at its new pose while the pose keeps the collision
// clearance; when it has to move again, it goes where it has this much more, metres (a voxel).
inline constexpr double kRelocateHysteresisM = 0.1;
// Spacing of the surface samples generated on the mission's segments, metres.
inline constexpr double kSurfaceSampleSpacingM = 0.25;
// Largest A* grid accepted, cells (about 17 bytes a cell).
inline constexpr int64_t kMaxAstarCells = 8000000;
// Escape: a start closer than the collision distance plus this [m] gets out first, at this
// speed [m/s] at most.
inline constexpr double kEscapeMarginM = 0.02;
inline constexpr double kEscapeSpeedMps = 0.3;
// While giving way, a clear way on is looked for at most this often, seconds.
inline constexpr double kGiveWayReleaseRetryS = 1.0;
// The way home waits this many times give_way.max_wait_s for people before landing where the
// drone is (a refuge).
inline constexpr double kHomeWaitFactor = 4.0;
// A plan that starts faster than this fraction of the speed limit starts with no acceleration
// along its velocity (PlanStart).
inline constexpr double kSpeedUpDropFraction = 0.9;
// At most this many viewpoints in a row are deferred to the end because the way there was
// not clear of people; then the drone waits for the way to the next one.
inline constexpr int kMaxDeferralsInRow = 3;

// Points on a `step_m` grid around center_W within radius_m, the centre excluded, nearest first
// (ties in a fixed order: x outermost, then y, then z). Relocation and escape search these.
inline std::vector<std::pair<double, Eigen::Vector3d>> NearestFirstGrid(
    const Eigen::Vector3d& center_W, double radius_m, double step_m) {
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
inline constexpr double kEvasionSettleS = 2.0;
// Braking after an evasion lasts while the speed is above the cruise times this.
inline constexpr double kEvasionBrakeAboveCruise = 1.05;

// The next time of a periodic task due at `next_s` and run at `t_s`: one period later, or one
// period after now when the task fell behind (a paused phase), so it never runs every tick.
inline double NextTick(double next_s, double t_s, double period_s) {
  next_s += period_s;
  return next_s <= t_s ? t_s + period_s : next_s;
}

inline double NowMs() {
  return std::chrono::duration<double, std::milli>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

inline TimingStats Percentiles(std::vector<double> ms) {
  TimingStats s;
  s.count = static_cast<int>(ms.size());
  if (ms.empty()) return s;
  const std::vector<double> q = NearestRankPercentiles(std::move(ms), {0.5, 0.99, 1.0});
  s.median_ms = q[0];
  s.p99_ms = q[1];
  s.max_ms = q[2];
  return s;
}

inline std::string Fmt(const char* format, double a, double b = 0.0, double c = 0.0) {
  char buffer[256];
  std::snprintf(buffer, sizeof(buffer), format, a, b, c);
  return buffer;
}

// Surface samples on the rectangles of the mission's segments, for the view-angle planner.
inline std::vector<SurfaceSample> SamplesFromSegments(const std::vector<Segment>& segments) {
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

inline bool FiniteTrack(const DynamicObstacleTrack& t) {
  return t.center_W.allFinite() && t.velocity_W.allFinite() && t.half_size_m.allFinite() &&
         (t.half_size_m.array() > 0.0).all();
}

}  // namespace executor_internal
}  // namespace vantage
