#include "core/sim/report.h"

#include <algorithm>
#include <cmath>

#include "core/common/angles.h"
#include "core/common/percentiles.h"
#include "core/geometry/camera_view.h"

namespace vantage {

const char* ContactKindName(ContactKind kind) {
  switch (kind) {
    case ContactKind::kPerson:
      return "person";
    case ContactKind::kBox:
      return "box";
    case ContactKind::kWall:
      return "wall";
  }
  return "wall";
}

ContactKind ContactKindOf(WorldObject object) {
  switch (object) {
    case WorldObject::kMovingBox:
      return ContactKind::kPerson;
    case WorldObject::kStaticBox:
      return ContactKind::kBox;
    default:
      return ContactKind::kWall;
  }
}

const char* SimOutcomeName(SimOutcome outcome) {
  switch (outcome) {
    case SimOutcome::kCompleted:
      return "completed";
    case SimOutcome::kCompletedWithSkips:
      return "completed_with_skips";
    case SimOutcome::kCollision:
      return "collision";
    case SimOutcome::kTimeOut:
      return "time_out";
  }
  return "completed";
}

SimOutcome ClassifySimOutcome(int collisions, bool timed_out, int viewpoints_skipped) {
  if (collisions > 0) return SimOutcome::kCollision;
  if (timed_out) return SimOutcome::kTimeOut;
  if (viewpoints_skipped > 0) return SimOutcome::kCompletedWithSkips;
  return SimOutcome::kCompleted;
}

bool CollisionMonitor::Update(const World& world, double t_s, const Eigen::Vector3d& p_W) {
  // One query per layer (each layer is searched once, as in a single query over all of them),
  // combined in World::Distance's order so that the nearest object is the one it would name.
  WorldDistance d{std::numeric_limits<double>::infinity(), WorldObject::kNone, -1};
  for (const unsigned layer :
       {kLayerReferenceMap, kLayerStaticBoxes, kLayerMovingBoxes, kLayerFloorCeiling}) {
    if ((layers_ & layer) == 0) continue;
    const WorldDistance part = world.Distance(p_W, t_s, layer);
    if (part.object == WorldObject::kNone) continue;
    const double clearance_m = part.distance_m - body_radius_m_;
    double& by_kind = layer == kLayerMovingBoxes   ? by_kind_.person_m
                      : layer == kLayerStaticBoxes ? by_kind_.box_m
                                                   : by_kind_.wall_m;
    by_kind = std::min(by_kind, clearance_m);
    if (part.distance_m < d.distance_m) d = part;
  }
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
  const std::vector<double> q = NearestRankPercentiles(std::move(values_ms), {0.5, 0.9, 0.99, 1.0});
  p.p50_ms = q[0];
  p.p90_ms = q[1];
  p.p99_ms = q[2];
  p.max_ms = q[3];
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
  for (const CollisionEvent& c : record.collisions) {
    switch (ContactKindOf(c.object)) {
      case ContactKind::kPerson:
        ++r.collisions_person;
        break;
      case ContactKind::kBox:
        ++r.collisions_box;
        break;
      case ContactKind::kWall:
        ++r.collisions_wall;
        break;
    }
  }
  r.min_clearance_m = record.min_clearance_m;
  r.min_clearance_by_kind = record.min_clearance_by_kind;
  r.timed_out = record.timed_out;
  if (record.states.size() >= 2) {
    r.flight_time_s = record.states.back().t_s - record.states.front().t_s;
    for (size_t i = 1; i < record.states.size(); ++i) {
      r.path_length_m += (record.states[i].p_W - record.states[i - 1].p_W).norm();
    }
  } else if (record.flight_time_s > 0.0) {
    r.flight_time_s = record.flight_time_s;
    r.path_length_m = record.path_length_m;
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
  r.skipped = record.skipped;
  r.outcome = ClassifySimOutcome(r.collisions, r.timed_out, r.viewpoints_skipped);
  r.give_ways = record.give_ways;
  r.give_way_s = record.give_way_s;
  r.planner_timing = ComputePercentiles(record.planner_cycle_ms);
  r.real_time_factor = record.wall_time_s > 0.0 ? r.flight_time_s / record.wall_time_s : 0.0;
  return r;
}

}  // namespace vantage
