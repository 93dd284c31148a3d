#include "core/sim/world_generator.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <set>
#include <string>
#include <utility>

#include <gtest/gtest.h>

#include "core/sim/world.h"
#include "formats/ply_writer.h"
#include "formats/scenario_json.h"

namespace vantage {
namespace {

constexpr WorldKind kKinds[] = {WorldKind::kOffice, WorldKind::kTunnel, WorldKind::kHall};

GeneratedWorld Generate(WorldKind kind, uint64_t seed, WorldGeneratorOptions o = {}) {
  o.kind = kind;
  o.seed = seed;
  GeneratedWorld w;
  const Status s = GenerateWorld(o, &w);
  EXPECT_TRUE(s.ok()) << WorldKindName(kind) << " seed " << seed << ": " << s.message();
  return w;
}

std::string Param(const GeneratedWorld& w, const std::string& name) {
  for (const WorldParameter& p : w.parameters) {
    if (p.name == name) return p.value;
  }
  ADD_FAILURE() << "no parameter " << name;
  return "";
}

// Numbers in a parameter text such as "1.6, 2.1" or "0.916 .. 1.599".
std::vector<double> Numbers(const std::string& text) {
  std::vector<double> out;
  const char* p = text.c_str();
  while (*p) {
    char* end = nullptr;
    const double v = std::strtod(p, &end);
    if (end != p) {
      out.push_back(v);
      p = end;
    } else {
      ++p;
    }
  }
  return out;
}

// The bytes the CLI writes for the mesh and the scenario.
std::string Bytes(const GeneratedWorld& w) {
  return MeshToBinaryPly(w.mesh.vertices_W, w.mesh.triangles, w.mesh_comments) +
         ScenarioToJson(w.scenario);
}

TEST(WorldGeneratorTest, SameSeedGivesTheSameBytesAndOtherSeedsDiffer) {
  for (WorldKind kind : kKinds) {
    std::set<std::string> seen;
    for (uint64_t seed = 1; seed <= 6; ++seed) {
      const std::string a = Bytes(Generate(kind, seed));
      EXPECT_EQ(a, Bytes(Generate(kind, seed))) << WorldKindName(kind) << " seed " << seed;
      EXPECT_TRUE(seen.insert(a).second) << WorldKindName(kind) << " seed " << seed << " repeats";
    }
  }
}

TEST(WorldGeneratorTest, RangesHoldOverManySeeds) {
  for (WorldKind kind : kKinds) {
    SCOPED_TRACE(WorldKindName(kind));
    std::map<std::string, int> seen;  // behaviours and features met at least once
    int min_boxes = 99, max_boxes = -1, min_people = 99, max_people = -1, max_draws = 0;
    double min_speed = 99, max_speed = 0;
    for (uint64_t seed = 1; seed <= 200; ++seed) {
      const GeneratedWorld w = Generate(kind, seed);
      const Scenario& s = w.scenario;
      SCOPED_TRACE("seed " + std::to_string(seed));
      max_draws = std::max(max_draws, w.attempts);
      const int boxes = static_cast<int>(s.static_obstacles.size());
      const int people = static_cast<int>(s.dynamic_obstacles.size());
      min_boxes = std::min(min_boxes, boxes);
      max_boxes = std::max(max_boxes, boxes);
      min_people = std::min(min_people, people);
      max_people = std::max(max_people, people);
      ASSERT_LE(boxes, 8);
      ASSERT_LE(people, 10);
      EXPECT_EQ(s.reference_map, "map.ply");
      EXPECT_EQ(s.ceiling_mode, CeilingMode::kHeight);
      EXPECT_NEAR(s.ceiling_z_m, w.max_W.z(), 1e-6);
      EXPECT_DOUBLE_EQ(s.start_W.z(), 1.0);
      for (const OrientedBox& b : s.static_obstacles) {
        EXPECT_GE(b.size_m.minCoeff(), 0.3 - 1e-9);
        EXPECT_LE(b.size_m.head<2>().maxCoeff(), 2.6);
        EXPECT_GE(b.size_m.z(), 0.4 - 1e-9);
        EXPECT_LE(b.size_m.z(), 2.0);
        EXPECT_NEAR(b.center_W.z(), 0.5 * b.size_m.z(), 1e-3);
      }
      for (const MovingBox& m : s.dynamic_obstacles) {
        EXPECT_DOUBLE_EQ(m.size_m.x(), 0.5);
        EXPECT_DOUBLE_EQ(m.size_m.y(), 0.5);
        EXPECT_GE(m.size_m.z(), 1.7);
        EXPECT_LE(m.size_m.z(), 1.9);
        EXPECT_GE(m.speed_mps, 0.3);
        EXPECT_LE(m.speed_mps, 1.5);
        min_speed = std::min(min_speed, m.speed_mps);
        max_speed = std::max(max_speed, m.speed_mps);
        EXPECT_TRUE(m.dwell_s.empty() || m.dwell_s.size() == m.waypoints_W.size());
        for (const Eigen::Vector3d& p : m.waypoints_W) EXPECT_EQ(p.z(), 0.0);
        if (MovingBoxDwells(m)) ++seen["dwells"];
        if (m.loop) ++seen["loop"];
      }
      for (const WorldParameter& p : w.parameters) {
        if (p.name.rfind("person_", 0) == 0) ++seen[p.value.substr(0, p.value.find(','))];
        if (p.name.rfind("box_", 0) == 0) ++seen["box " + p.value.substr(0, p.value.find(','))];
      }
      const Eigen::Vector3d size = w.max_W - w.min_W;
      if (kind == WorldKind::kOffice) {
        EXPECT_GE(size.x(), 15.0 - 1e-6);
        EXPECT_LE(size.x(), 40.0 + 1e-6);
        EXPECT_LE(size.x() * size.y(), 380.0 + 1.0);
        EXPECT_GE(size.z(), 2.5 - 1e-6);
        EXPECT_LE(size.z(), 3.5 + 1e-6);
        for (double c : Numbers(Param(w, "corridor_widths_m"))) {
          EXPECT_GE(c, 1.6);
          EXPECT_LE(c, 3.0);
        }
        const std::vector<double> doors = Numbers(Param(w, "door_widths_m"));
        ASSERT_EQ(doors.size(), 2u);
        EXPECT_GE(doors[0], 0.9);
        EXPECT_LE(doors[1], 1.6);
        ++seen[Param(w, "layout")];
      } else if (kind == WorldKind::kTunnel) {
        const double width = Numbers(Param(w, "width_m"))[0];
        EXPECT_GE(width, 3.0);
        EXPECT_LE(width, 10.0);
        const double length = Numbers(Param(w, "length_m"))[0];
        EXPECT_GE(length, 20.0);
        EXPECT_LE(length, 50.0);
        ++seen[Param(w, "shape") == "straight" ? "straight" : "curved"];
      } else {
        EXPECT_GE(size.x(), 15.0 - 1e-6);
        EXPECT_LE(size.x(), 35.0 + 1e-6);
        EXPECT_GE(size.y(), 10.0 - 1e-6);
        EXPECT_LE(size.y(), 25.0 + 1e-6);
        EXPECT_FALSE(w.plan.walls.size() <= 4 && w.plan.columns.empty()) << "a hall without columns";
      }
    }
    // Both ends of the count ranges and of the speeds occur.
    EXPECT_EQ(min_boxes, 0);
    EXPECT_EQ(max_boxes, 8);
    EXPECT_EQ(min_people, 0);
    EXPECT_EQ(max_people, 10);
    EXPECT_LT(min_speed, 0.4);
    EXPECT_GT(max_speed, 1.4);
    EXPECT_LE(max_draws, 64);
    EXPECT_GT(seen["dwells"], 0);
    EXPECT_GT(seen["loop"], 0);
    if (kind == WorldKind::kOffice) {
      for (const char* b : {"walks along a corridor", "walks through a door into a room",
                            "walks through a door into a room and stops in the doorway",
                            "walks across a room", "walks a loop through two rooms and the corridor",
                            "walks a loop around a room",
                            "stands in a corridor for a long while", "rooms on one side of a corridor",
                            "rooms on both sides of a corridor",
                            "two corridors with rooms on both sides and a connecting corridor",
                            "box by a room wall", "box by a corridor wall", "box in a corridor",
                            "box in a doorway", "box blocking a door (the room has another)"}) {
        EXPECT_GT(seen[b], 0) << b;
      }
    } else if (kind == WorldKind::kTunnel) {
      for (const char* b : {"straight", "curved", "walks along the tunnel", "crosses the tunnel from wall to wall",
                            "walks a loop", "box by the tunnel wall", "box standing in the tunnel"}) {
        EXPECT_GT(seen[b], 0) << b;
      }
    } else {
      for (const char* b : {"walks across the hall", "walks a loop around columns",
                            "walks along a wall", "box by a wall", "box by a column",
                            "box standing in the hall"}) {
        EXPECT_GT(seen[b], 0) << b;
      }
    }
  }
}

// Independent of the generator's own 2-D checks: the start, the boxes and every person's path
// measured against the 3-D mesh with the simulator's World.
TEST(WorldGeneratorTest, StartAndPeopleAreClearOfTheMeshAndTheBoxes) {
  for (WorldKind kind : kKinds) {
    for (uint64_t seed = 1; seed <= 40; ++seed) {
      SCOPED_TRACE(std::string(WorldKindName(kind)) + " seed " + std::to_string(seed));
      const GeneratedWorld g = Generate(kind, seed);
      const Scenario& s = g.scenario;
      WorldDescription d;
      d.vertices_W = g.mesh.vertices_W;
      d.triangles = g.mesh.triangles;
      d.static_boxes = s.static_obstacles;
      d.moving_boxes = s.dynamic_obstacles;
      d.ceiling_z_m = s.ceiling_z_m;
      World world;
      ASSERT_TRUE(World::Build(d, &world).ok());
      // The start: 0.6 m from the map and the boxes (radius 0.3 m + 0.3 m).
      EXPECT_GE(world.Distance(s.start_W, 0.0, kLayerReferenceMap | kLayerStaticBoxes).distance_m,
                0.6 - 1e-6);
      for (const OrientedBox& b : s.static_obstacles) {
        // The box's corners and centre at mid-height are not inside a wall or column: the map is
        // farther than 1 cm from the box's vertical axis.
        EXPECT_GT(world.Distance(Eigen::Vector3d(b.center_W.x(), b.center_W.y(), 0.5 * b.size_m.z()),
                                 0.0, kLayerReferenceMap)
                      .distance_m,
                  0.01);
      }
      for (const MovingBox& m : s.dynamic_obstacles) {
        // Every 3 cm along the legs (where the person is at some time): the square's inscribed
        // circle at three heights keeps clear of the mesh and the boxes, and the person's box
        // keeps 1.0 m from the start.
        double nearest_map = 1e9, nearest_start = 1e9;
        const size_t n = m.waypoints_W.size();
        const size_t legs = n < 2 ? 0 : (m.loop ? n : n - 1);
        for (size_t i = 0; i < std::max<size_t>(legs, 1); ++i) {
          const Eigen::Vector3d a = m.waypoints_W[i];
          const Eigen::Vector3d b = legs == 0 ? a : m.waypoints_W[(i + 1) % n];
          const int steps = std::max(1, static_cast<int>(std::ceil((b - a).norm() / 0.03)));
          for (int k = 0; k <= steps; ++k) {
            const Eigen::Vector3d base = a + (b - a) * (static_cast<double>(k) / steps);
            for (double z : {0.3, 1.0, 1.6}) {
              nearest_map = std::min(nearest_map, world.Distance(base + Eigen::Vector3d(0, 0, z), 0.0,
                                                                 kLayerReferenceMap | kLayerStaticBoxes)
                                                      .distance_m);
            }
            OrientedBox box;
            box.center_W = base + Eigen::Vector3d(0, 0, 0.5 * m.size_m.z());
            box.size_m = m.size_m;
            nearest_start = std::min(nearest_start, DistanceToBox(box, s.start_W));
          }
        }
        EXPECT_GE(nearest_map, 0.25 + 0.03);
        EXPECT_GE(nearest_start, 1.0 - 1e-6);
      }
    }
  }
}

TEST(WorldGeneratorTest, EveryCaseIsSaneAndFarFromTheLimits) {
  for (WorldKind kind : kKinds) {
    for (uint64_t seed = 1000; seed < 1060; ++seed) {
      const GeneratedWorld w = Generate(kind, seed);
      const WorldSanity s = CheckGeneratedWorld(w, WorldGeneratorOptions());
      SCOPED_TRACE(std::string(WorldKindName(kind)) + " seed " + std::to_string(seed));
      EXPECT_EQ(s.failure, "");
      EXPECT_EQ(s.unreachable_regions, 0);
      EXPECT_GE(s.start_wall_clearance_m, 0.6);
      EXPECT_GE(s.start_person_clearance_m, 1.0);
      EXPECT_GE(s.person_clearance_m, 0.03);
      EXPECT_GE(s.box_wall_clearance_m, 0.01);
      EXPECT_GE(s.regions, 1);
    }
  }
}

// The mesh is watertight and consistently wound: every directed edge has its reverse exactly
// once. Walls and columns are outward (positive volume); the tunnel is seen from inside.
TEST(WorldGeneratorTest, MeshIsClosedAndConsistentlyWound) {
  for (WorldKind kind : kKinds) {
    for (uint64_t seed = 1; seed <= 10; ++seed) {
      const GeneratedWorld w = Generate(kind, seed);
      std::map<std::pair<int, int>, int> edges;
      double volume6 = 0.0;
      for (const Eigen::Vector3i& t : w.mesh.triangles) {
        for (int k = 0; k < 3; ++k) ++edges[{t[k], t[(k + 1) % 3]}];
        volume6 += w.mesh.vertices_W[t[0]].dot(
            w.mesh.vertices_W[t[1]].cross(w.mesh.vertices_W[t[2]]));
      }
      int unmatched = 0;
      for (const auto& [e, n] : edges) {
        if (n != 1 || edges.count({e.second, e.first}) == 0 || edges.at({e.second, e.first}) != 1) {
          ++unmatched;
        }
      }
      EXPECT_EQ(unmatched, 0) << WorldKindName(kind) << " seed " << seed;
      if (kind == WorldKind::kTunnel) {
        EXPECT_LT(volume6, 0.0);
      } else {
        EXPECT_GT(volume6, 0.0);
      }
    }
  }
}

TEST(WorldGeneratorTest, OverridesAreHonoured) {
  WorldGeneratorOptions o;
  o.boxes = 8;
  o.people = 10;
  o.size_m = 30.0;
  for (WorldKind kind : kKinds) {
    const GeneratedWorld w = Generate(kind, 5, o);
    EXPECT_EQ(w.scenario.static_obstacles.size(), 8u);
    EXPECT_EQ(w.scenario.dynamic_obstacles.size(), 10u);
    if (kind == WorldKind::kTunnel) {
      EXPECT_DOUBLE_EQ(Numbers(Param(w, "length_m"))[0], 30.0);
    } else {
      EXPECT_NEAR(w.max_W.x() - w.min_W.x(), 30.0, 1e-6);
    }
  }
  o = WorldGeneratorOptions();
  o.boxes = 0;
  o.people = 0;
  const GeneratedWorld empty = Generate(WorldKind::kOffice, 5, o);
  EXPECT_TRUE(empty.scenario.static_obstacles.empty());
  EXPECT_TRUE(empty.scenario.dynamic_obstacles.empty());
  // The static baseline is the same world without boxes and people.
  const GeneratedWorld full = Generate(WorldKind::kHall, 5);
  const Scenario baseline = StaticScenario(full.scenario);
  EXPECT_EQ(baseline.name, full.scenario.name + "-static");
  EXPECT_TRUE(baseline.static_obstacles.empty());
  EXPECT_TRUE(baseline.dynamic_obstacles.empty());
  EXPECT_EQ(baseline.start_W, full.scenario.start_W);
  EXPECT_EQ(baseline.ceiling_z_m, full.scenario.ceiling_z_m);
}

TEST(WorldGeneratorTest, ValidateNamesTheBrokenField) {
  WorldGeneratorOptions o;
  EXPECT_TRUE(o.Validate().ok());
  o.boxes = 9;
  EXPECT_NE(o.Validate().message().find("boxes"), std::string::npos);
  o = WorldGeneratorOptions();
  o.people = -1;
  EXPECT_NE(o.Validate().message().find("people"), std::string::npos);
  o = WorldGeneratorOptions();
  o.kind = WorldKind::kOffice;
  o.size_m = 50.0;
  EXPECT_NE(o.Validate().message().find("size_m for a office must be between 15 and 40"),
            std::string::npos)
      << o.Validate().message();
  o = WorldGeneratorOptions();
  o.max_attempts = 0;
  EXPECT_NE(o.Validate().message().find("max_attempts"), std::string::npos);
  o = WorldGeneratorOptions();
  o.min_passage_m = 0.4;
  EXPECT_NE(o.Validate().message().find("min_passage_m"), std::string::npos);
  GeneratedWorld w;
  EXPECT_FALSE(GenerateWorld(o, &w).ok());
  EXPECT_EQ(WorldKindFromName("hall"), WorldKind::kHall);
  EXPECT_FALSE(WorldKindFromName("castle").has_value());
}

// The sanity checks themselves: a hand-made corridor with one room behind a door.
GeneratedWorld CorridorAndRoom() {
  GeneratedWorld w;
  FloorPlan& p = w.plan;
  auto rect = [](double x0, double y0, double x1, double y1) {
    FloorPlan::Rect r;
    r.center_W = Eigen::Vector2d(0.5 * (x0 + x1), 0.5 * (y0 + y1));
    r.half_m = Eigen::Vector2d(0.5 * (x1 - x0), 0.5 * (y1 - y0));
    return r;
  };
  // 10 x 6.2 m; corridor y 0.1..2.1, wall y 2.1..2.2 with a 1.4 m door at x 4.3..5.7, room above.
  p.walls = {rect(0, 0, 10, 0.1), rect(0, 6.1, 10, 6.2), rect(0, 0.1, 0.1, 6.1),
             rect(9.9, 0.1, 10, 6.1), rect(0.1, 2.1, 4.3, 2.2), rect(5.7, 2.1, 9.9, 2.2)};
  p.min_W = Eigen::Vector2d(0, 0);
  p.max_W = Eigen::Vector2d(10, 6.2);
  p.regions = {{"corridor", {0.1, 0.1}, {9.9, 2.1}, 1.2}, {"room", {0.1, 2.2}, {9.9, 6.1}, 0.0}};
  w.scenario.start_W = Eigen::Vector3d(1.0, 1.1, 1.0);
  return w;
}

TEST(WorldGeneratorTest, SanityChecksCatchBrokenWorlds) {
  const WorldGeneratorOptions o;
  GeneratedWorld w = CorridorAndRoom();
  EXPECT_EQ(CheckGeneratedWorld(w, o).failure, "");
  // A box filling the doorway seals the room off.
  OrientedBox door_box;
  door_box.center_W = Eigen::Vector3d(5.0, 2.6, 0.5);
  door_box.size_m = Eigen::Vector3d(1.8, 0.6, 1.0);
  w.scenario.static_obstacles = {door_box};
  WorldSanity s = CheckGeneratedWorld(w, o);
  EXPECT_EQ(s.unreachable_regions, 1);
  EXPECT_NE(s.failure.find("seals room off"), std::string::npos) << s.failure;
  // A box across the corridor leaving 1.0 m: the far end is cut off at the 1.2 m passage.
  w = CorridorAndRoom();
  OrientedBox corridor_box;
  corridor_box.center_W = Eigen::Vector3d(8.0, 0.625, 0.5);
  corridor_box.size_m = Eigen::Vector3d(0.5, 0.95, 1.0);
  w.scenario.static_obstacles = {corridor_box};
  s = CheckGeneratedWorld(w, o);
  EXPECT_NE(s.failure.find("passage narrower than 1.20 m in corridor"), std::string::npos)
      << s.failure;
  // A box through a wall.
  OrientedBox wall_box = corridor_box;
  wall_box.center_W = Eigen::Vector3d(2.0, 2.1, 0.5);
  wall_box.size_m = Eigen::Vector3d(0.5, 0.5, 1.0);
  w.scenario.static_obstacles = {wall_box};
  EXPECT_EQ(CheckGeneratedWorld(w, o).failure, "a box touches or cuts a wall");
  // The start next to a wall.
  w = CorridorAndRoom();
  w.scenario.start_W = Eigen::Vector3d(0.5, 1.1, 1.0);
  EXPECT_NE(CheckGeneratedWorld(w, o).failure.find("the start is"), std::string::npos);
  // A person walking through a wall, and one walking past the start.
  w = CorridorAndRoom();
  MovingBox person;
  person.speed_mps = 1.0;
  person.waypoints_W = {{3.0, 1.0, 0.0}, {3.0, 4.0, 0.0}};
  w.scenario.dynamic_obstacles = {person};
  EXPECT_EQ(CheckGeneratedWorld(w, o).failure, "a person's path runs into a wall or box");
  person.waypoints_W = {{5.0, 1.0, 0.0}, {5.0, 4.0, 0.0}};  // through the door: fine
  w.scenario.dynamic_obstacles = {person};
  EXPECT_EQ(CheckGeneratedWorld(w, o).failure, "");
  person.waypoints_W = {{1.5, 1.1, 0.0}, {8.0, 1.1, 0.0}};
  w.scenario.dynamic_obstacles = {person};
  EXPECT_NE(CheckGeneratedWorld(w, o).failure.find("a person passes"), std::string::npos);
}

}  // namespace
}  // namespace vantage
