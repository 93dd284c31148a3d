#include "core/sim/world_generator.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <deque>
#include <limits>
#include <memory>
#include <random>

#include "core/common/angles.h"
#include "core/sim/internal/world_generator_parts.h"

namespace vantage {

using worldgen_internal::BoxWallDistance;
using worldgen_internal::CheckPath;
using worldgen_internal::CheckReachability;
using worldgen_internal::ClearanceField;
using worldgen_internal::Draft;
using worldgen_internal::Draw;
using worldgen_internal::DrawHall;
using worldgen_internal::DrawOffice;
using worldgen_internal::DrawTunnel;
using worldgen_internal::Fmt;
using worldgen_internal::kBoxWallGap;
using worldgen_internal::kInf;
using worldgen_internal::kPersonMargin;
using worldgen_internal::PathCheck;
using worldgen_internal::Reachability;
using worldgen_internal::Rect;
using worldgen_internal::RectOf;
using worldgen_internal::SubSeed;

const char* WorldKindName(WorldKind kind) {
  switch (kind) {
    case WorldKind::kOffice:
      return "office";
    case WorldKind::kTunnel:
      return "tunnel";
    case WorldKind::kHall:
      return "hall";
  }
  return "office";
}

std::optional<WorldKind> WorldKindFromName(const std::string& name) {
  for (WorldKind k : {WorldKind::kOffice, WorldKind::kTunnel, WorldKind::kHall}) {
    if (name == WorldKindName(k)) return k;
  }
  return std::nullopt;
}

Status WorldGeneratorOptions::Validate() const {
  if (boxes && (*boxes < 0 || *boxes > 8)) {
    return Status::InvalidArgument("boxes must be between 0 and 8, got " + std::to_string(*boxes));
  }
  if (people && (*people < 0 || *people > 10)) {
    return Status::InvalidArgument("people must be between 0 and 10, got " +
                                   std::to_string(*people));
  }
  if (size_m) {
    const double lo = kind == WorldKind::kOffice ? 15.0 : kind == WorldKind::kTunnel ? 15.0 : 12.0;
    const double hi = kind == WorldKind::kOffice ? 40.0 : kind == WorldKind::kTunnel ? 60.0 : 40.0;
    if (!(*size_m >= lo && *size_m <= hi)) {
      return Status::InvalidArgument("size_m of kind " + std::string(WorldKindName(kind)) +
                                     " must be between " + Fmt(lo, 0) + " and " + Fmt(hi, 0) +
                                     " m, got " + Fmt(*size_m, 3));
    }
  }
  if (!(reach_clearance_m >= drone_radius_m && reach_clearance_m <= 0.6)) {
    return Status::InvalidArgument("reach_clearance_m must be between drone_radius_m and 0.6 m");
  }
  if (max_attempts < 1 || max_attempts > 100000) {
    return Status::InvalidArgument("max_attempts must be between 1 and 100000");
  }
  auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!positive(drone_radius_m) || drone_radius_m > 1.0) {
    return Status::InvalidArgument("drone_radius_m must be in (0, 1] m");
  }
  if (!(start_wall_margin_m >= 0.0 && start_wall_margin_m <= 2.0)) {
    return Status::InvalidArgument("start_wall_margin_m must be in [0, 2] m");
  }
  if (!(start_person_margin_m >= 0.0 && start_person_margin_m <= 3.0)) {
    return Status::InvalidArgument("start_person_margin_m must be in [0, 3] m");
  }
  if (!(min_passage_m >= 2.0 * drone_radius_m && min_passage_m <= 1.5)) {
    return Status::InvalidArgument(
        "min_passage_m must be between twice drone_radius_m and 1.5 m (narrowest corridor is 1.6 "
        "m)");
  }
  if (!positive(path_step_m) || path_step_m > 0.05) {
    return Status::InvalidArgument("path_step_m must be in (0, 0.05] m");
  }
  if (!positive(grid_cell_m) || grid_cell_m > 0.2) {
    return Status::InvalidArgument("grid_cell_m must be in (0, 0.2] m");
  }
  return Status::Ok();
}

WorldSanity CheckGeneratedWorld(const GeneratedWorld& world, const WorldGeneratorOptions& o) {
  WorldSanity sanity;
  const FloorPlan& plan = world.plan;
  const Scenario& s = world.scenario;
  std::vector<Rect> boxes;
  for (const OrientedBox& b : s.static_obstacles) boxes.push_back(RectOf(b));
  const ClearanceField field(plan, boxes, 2.0);
  const Eigen::Vector2d start = s.start_W.head<2>();
  auto fail = [&sanity](const std::string& what) {
    if (sanity.failure.empty()) sanity.failure = what;
  };
  sanity.start_wall_clearance_m = field.At(start);
  if (sanity.start_wall_clearance_m < o.drone_radius_m + o.start_wall_margin_m) {
    fail("the start is " + Fmt(sanity.start_wall_clearance_m, 3) + " m from a wall or box");
  }
  sanity.box_wall_clearance_m = kInf;
  for (size_t i = 0; i < boxes.size(); ++i) {
    sanity.box_wall_clearance_m =
        std::min(sanity.box_wall_clearance_m, BoxWallDistance(plan, boxes[i]));
  }
  if (sanity.box_wall_clearance_m < kBoxWallGap) fail("a box touches or cuts a wall");
  sanity.person_clearance_m = kInf;
  sanity.start_person_clearance_m = kInf;
  for (const MovingBox& m : s.dynamic_obstacles) {
    const PathCheck c = CheckPath(m, field, start, o.path_step_m);
    sanity.person_clearance_m = std::min(sanity.person_clearance_m, c.clearance_m);
    sanity.start_person_clearance_m = std::min(sanity.start_person_clearance_m, c.start_m);
  }
  if (sanity.person_clearance_m < kPersonMargin) fail("a person's path runs into a wall or box");
  if (sanity.start_person_clearance_m < o.drone_radius_m + o.start_person_margin_m) {
    fail("a person passes " + Fmt(sanity.start_person_clearance_m, 3) + " m from the start");
  }
  const Reachability r = CheckReachability(plan, boxes, start, o);
  sanity.regions = static_cast<int>(plan.regions.size());
  sanity.unreachable_regions = r.unreachable_regions;
  sanity.cut_off_area_m2 = r.cut_off_area_m2;
  if (!r.failure.empty()) fail(r.failure);
  return sanity;
}

Scenario StaticScenario(const Scenario& scenario) {
  Scenario s = scenario;
  s.name += "-static";
  s.static_obstacles.clear();
  s.dynamic_obstacles.clear();
  return s;
}

Status GenerateWorld(const WorldGeneratorOptions& options, GeneratedWorld* world) {
  if (Status st = options.Validate(); !st.ok()) return st;
  std::string last_failure;
  std::vector<std::string> refused;
  for (int attempt = 0; attempt < options.max_attempts; ++attempt) {
    Draw draw(SubSeed(options.kind, options.seed, attempt));
    Draft d;
    bool ok = false;
    switch (options.kind) {
      case WorldKind::kOffice:
        ok = DrawOffice(draw, options, &d);
        break;
      case WorldKind::kTunnel:
        ok = DrawTunnel(draw, options, &d);
        break;
      case WorldKind::kHall:
        ok = DrawHall(draw, options, &d);
        break;
    }
    if (!ok) {
      last_failure = d.failure;
      refused.push_back(last_failure);
      continue;
    }
    GeneratedWorld w;
    w.kind = options.kind;
    w.seed = options.seed;
    w.attempts = attempt + 1;
    w.mesh = std::move(d.mesh);
    w.plan = std::move(d.plan);
    Scenario& s = w.scenario;
    s.name = std::string(WorldKindName(options.kind)) + "-" + std::to_string(options.seed);
    s.reference_map = "map.ply";
    s.start_W = d.start_W;
    s.static_obstacles = d.boxes;
    s.dynamic_obstacles = d.people;
    s.ceiling_mode = CeilingMode::kHeight;
    s.ceiling_z_m = d.ceiling_m;
    s.seed = options.seed;
    const WorldSanity sanity = CheckGeneratedWorld(w, options);
    if (!sanity.failure.empty()) {
      last_failure = sanity.failure;
      refused.push_back(last_failure);
      continue;
    }
    w.refused_draws = refused;
    w.min_W = w.mesh.vertices_W.front();
    w.max_W = w.mesh.vertices_W.front();
    for (const Eigen::Vector3d& v : w.mesh.vertices_W) {
      w.min_W = w.min_W.cwiseMin(v);
      w.max_W = w.max_W.cwiseMax(v);
    }
    w.parameters.push_back({"kind", WorldKindName(options.kind)});
    w.parameters.push_back({"seed", std::to_string(options.seed)});
    w.parameters.push_back({"attempts", std::to_string(w.attempts)});
    for (WorldParameter& p : d.parameters) w.parameters.push_back(std::move(p));
    w.parameters.push_back({"boxes", std::to_string(s.static_obstacles.size())});
    w.parameters.push_back({"people", std::to_string(s.dynamic_obstacles.size())});
    w.mesh_comments = std::move(d.comments);
    w.mesh_comments.push_back("case " + s.name + " (draw " + std::to_string(w.attempts) +
                              "); units metres, ENU, z up, floor z = 0; made by vantage "
                              "scenario generate");
    *world = std::move(w);
    return Status::Ok();
  }
  return Status::Infeasible("no sane " + std::string(WorldKindName(options.kind)) + " for seed " +
                            std::to_string(options.seed) + " in " +
                            std::to_string(options.max_attempts) +
                            " draws; the last failed: " + last_failure);
}
}  // namespace vantage
