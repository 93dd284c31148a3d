#include "core/sim/report.h"

#include <algorithm>
#include <cmath>

#include "core/geometry/camera_view.h"

namespace vantage {

bool CollisionMonitor::Update(const World& world, double t_s, const Eigen::Vector3d& p_W) {
  const WorldDistance d = world.Distance(p_W, t_s, layers_);
  min_clearance_m_ = std::min(min_clearance_m_, d.distance_m - body_radius_m_);
  const bool contact = d.distance_m < body_radius_m_;
  const bool started = contact && !in_contact_;
  in_contact_ = contact;
  if (started) events_.push_back({t_s, p_W, d.object, d.index, d.distance_m});
  return started;
}

TimingPercentiles ComputePercentiles(std::vector<double> values_ms) {
  TimingPercentiles p;
  p.count = static_cast<int>(values_ms.size());
  if (values_ms.empty()) return p;
  std::sort(values_ms.begin(), values_ms.end());
  auto rank = [&](double q) {
    const size_t n = values_ms.size();
    size_t k = static_cast<size_t>(std::ceil(q / 100.0 * n));
    k = std::clamp<size_t>(k, 1, n);
    return values_ms[k - 1];
  };
  p.p50_ms = rank(50.0);
  p.p90_ms = rank(90.0);
  p.p99_ms = rank(99.0);
  p.max_ms = values_ms.back();
  return p;
}

SimReport MakeSimReport(const SimRecord& record, const CoverageResult& coverage) {
  SimReport r;
  r.coverage = coverage.coverage;
  r.coverage_target_samples = coverage.target_samples;
  r.coverage_excluded_samples = coverage.excluded_samples;
  r.coverage_covered_samples = coverage.covered_samples;
  r.zbuffer_coverage = coverage.zbuffer_coverage;
  r.collisions = static_cast<int>(record.collisions.size());
  r.min_clearance_m = record.min_clearance_m;
  if (record.states.size() >= 2) {
    r.flight_time_s = record.states.back().t_s - record.states.front().t_s;
    for (size_t i = 1; i < record.states.size(); ++i) {
      r.path_length_m += (record.states[i].p_W - record.states[i - 1].p_W).norm();
    }
  } else if (record.frames.size() >= 2) {
    r.flight_time_s = record.frames.back().t_s - record.frames.front().t_s;
  }
  if (record.frames.size() >= 2) {
    double sum = 0.0;
    for (size_t i = 1; i < record.frames.size(); ++i) {
      sum += std::abs(WrapAngle(record.frames[i].yaw_rad - record.frames[i - 1].yaw_rad));
    }
    r.mean_abs_yaw_change_rad = sum / static_cast<double>(record.frames.size() - 1);
  }
  r.viewpoints_visited = static_cast<int>(record.viewpoints_visited.size());
  r.viewpoints_blocked = static_cast<int>(record.viewpoints_blocked.size());
  r.viewpoints_skipped = static_cast<int>(record.viewpoints_skipped.size());
  r.give_ways = record.give_ways;
  r.give_way_s = record.give_way_s;
  r.planner_timing = ComputePercentiles(record.planner_cycle_ms);
  r.real_time_factor = record.wall_time_s > 0.0 ? r.flight_time_s / record.wall_time_s : 0.0;
  return r;
}

}  // namespace vantage
