#include "core/sim/world.h"

#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "core/common/angles.h"
#include "tests/sim/test_worlds.h"

namespace vantage {
namespace {

TEST(WorldTest, RayHitsRoomWallsFloorAndCeiling) {
  World world;
  ASSERT_TRUE(World::Build(testing::Room(), &world).ok());
  const Eigen::Vector3d p(2.0, 3.0, 1.0);
  auto hit = world.CastRay(p, Eigen::Vector3d::UnitX(), 50.0, 0.0);
  ASSERT_TRUE(hit.has_value());
  EXPECT_NEAR(hit->distance_m, 8.0, 1e-9);
  EXPECT_EQ(hit->object, WorldObject::kReferenceMap);
  hit = world.CastRay(p, -Eigen::Vector3d::UnitZ(), 50.0, 0.0);
  ASSERT_TRUE(hit.has_value());
  EXPECT_EQ(hit->object, WorldObject::kFloor);
  EXPECT_NEAR(hit->distance_m, 1.0, 1e-9);
  // Default ceiling: the top of the map (3 m). The wall tops are at 3 m too; either is right,
  // so check the distance only.
  hit = world.CastRay(p, Eigen::Vector3d::UnitZ(), 50.0, 0.0);
  ASSERT_TRUE(hit.has_value());
  EXPECT_NEAR(hit->distance_m, 2.0, 1e-9);
  // Out of range: nothing.
  EXPECT_FALSE(world.CastRay(p, Eigen::Vector3d::UnitX(), 7.5, 0.0).has_value());
  // Direction need not be unit length.
  hit = world.CastRay(p, Eigen::Vector3d(0.0, -5.0, 0.0), 50.0, 0.0);
  ASSERT_TRUE(hit.has_value());
  EXPECT_NEAR(hit->distance_m, 3.0, 1e-9);
}

// Fault injection adds a door or a person to a copy of a built world; the original is untouched
// and the copy answers as if the box had been in its description.
TEST(WorldTest, BoxesAddedToACopyActAsBuiltOnes) {
  World world;
  ASSERT_TRUE(World::Build(testing::Room(), &world).ok());
  World copy = world;
  OrientedBox door;
  door.center_W = Eigen::Vector3d(5.0, 3.0, 1.0);
  door.size_m = Eigen::Vector3d(0.2, 3.0, 2.0);
  ASSERT_TRUE(copy.AddStaticBox(door).ok());
  MovingBox person;
  person.waypoints_W = {Eigen::Vector3d(2.0, 1.0, 0.0), Eigen::Vector3d(2.0, 5.0, 0.0)};
  person.speed_mps = 1.0;
  person.dwell_s = {10.0, 0.0};
  ASSERT_TRUE(copy.AddMovingBox(person).ok());
  EXPECT_EQ(copy.static_boxes().size(), world.static_boxes().size() + 1);
  EXPECT_EQ(copy.moving_boxes().size(), world.moving_boxes().size() + 1);

  const Eigen::Vector3d p(2.0, 3.0, 1.0);
  const auto through_door = copy.CastRay(p, Eigen::Vector3d::UnitX(), 50.0, 0.0);
  ASSERT_TRUE(through_door.has_value());
  EXPECT_EQ(through_door->object, WorldObject::kStaticBox);
  EXPECT_NEAR(through_door->distance_m, 2.9, 1e-9);
  EXPECT_EQ(world.CastRay(p, Eigen::Vector3d::UnitX(), 50.0, 0.0)->object,
            WorldObject::kReferenceMap);
  // The person stands at (2, 1) until t = 10 s, then walks: at t = 12 s it is at (2, 3).
  EXPECT_LT(copy.Distance(Eigen::Vector3d(2.0, 1.0, 1.0), 5.0).distance_m, 1e-9);
  EXPECT_LT(copy.Distance(p, 12.0).distance_m, 1e-9);
  EXPECT_GT(copy.Distance(p, 5.0, kLayerMovingBoxes).distance_m, 1.0);

  OrientedBox broken = door;
  broken.size_m.x() = -1.0;
  EXPECT_FALSE(copy.AddStaticBox(broken).ok());
  MovingBox nowhere;
  EXPECT_FALSE(copy.AddMovingBox(nowhere).ok());
  EXPECT_EQ(copy.static_boxes().size(), world.static_boxes().size() + 1);
}

TEST(WorldTest, OpenSkyAndExplicitCeiling) {
  WorldDescription d = testing::Room();
  d.open_sky = true;
  World world;
  ASSERT_TRUE(World::Build(d, &world).ok());
  EXPECT_FALSE(world.ceiling_z_m().has_value());
  EXPECT_FALSE(world.CastRay({2, 3, 1}, Eigen::Vector3d::UnitZ(), 50.0, 0.0).has_value());
  d.open_sky = false;
  d.ceiling_z_m = 2.5;
  ASSERT_TRUE(World::Build(d, &world).ok());
  const auto hit = world.CastRay({2, 3, 1}, Eigen::Vector3d::UnitZ(), 50.0, 0.0);
  ASSERT_TRUE(hit.has_value());
  EXPECT_EQ(hit->object, WorldObject::kCeiling);
  EXPECT_NEAR(hit->distance_m, 1.5, 1e-9);
}

TEST(WorldTest, StaticYawedBoxRayAndDistance) {
  WorldDescription d = testing::Room();
  OrientedBox box;
  box.center_W = {5.0, 3.0, 0.75};
  box.size_m = {2.0, 1.0, 1.5};
  box.yaw_rad = kPi / 2;  // Now 1 m along x, 2 m along y.
  d.static_boxes.push_back(box);
  World world;
  ASSERT_TRUE(World::Build(d, &world).ok());
  const auto hit = world.CastRay({2.0, 3.0, 1.0}, Eigen::Vector3d::UnitX(), 50.0, 0.0);
  ASSERT_TRUE(hit.has_value());
  EXPECT_EQ(hit->object, WorldObject::kStaticBox);
  EXPECT_EQ(hit->index, 0);
  EXPECT_NEAR(hit->distance_m, 2.5, 1e-9);
  // Above the box the ray passes to the east wall.
  const auto over = world.CastRay({2.0, 3.0, 2.0}, Eigen::Vector3d::UnitX(), 50.0, 0.0);
  ASSERT_TRUE(over.has_value());
  EXPECT_EQ(over->object, WorldObject::kReferenceMap);
  EXPECT_NEAR(over->distance_m, 8.0, 1e-9);
  // Distance: 0.5 m west of the box's west face, 1.0 above the floor, 2.5 from the west wall.
  const WorldDistance dist = world.Distance({4.0, 3.0, 1.0}, 0.0);
  EXPECT_EQ(dist.object, WorldObject::kStaticBox);
  EXPECT_NEAR(dist.distance_m, 0.5, 1e-9);
  // Inside the box the distance is 0.
  EXPECT_NEAR(world.Distance({5.0, 3.0, 0.5}, 0.0).distance_m, 0.0, 1e-12);
  // The reference layers alone do not see the box.
  const WorldDistance ref = world.Distance({4.0, 3.0, 1.0}, 0.0, kLayerReference);
  EXPECT_EQ(ref.object, WorldObject::kFloor);
  EXPECT_NEAR(ref.distance_m, 1.0, 1e-9);
}

TEST(WorldTest, DistanceToWallsMatchesGeometry) {
  World world;
  ASSERT_TRUE(World::Build(testing::Room(), &world).ok());
  // 0.25 m from the west wall's inner face, mid-height, far from floor and ceiling.
  const WorldDistance d = world.Distance({0.25, 3.0, 1.5}, 0.0);
  EXPECT_EQ(d.object, WorldObject::kReferenceMap);
  EXPECT_NEAR(d.distance_m, 0.25, 1e-9);
  // A corner: sqrt(0.3^2 + 0.4^2) = 0.5 to the overlapping walls' inner edge... the walls meet
  // at (0, 0), so the nearest surface point is the inner face of either wall: min(0.3, 0.4).
  EXPECT_NEAR(world.Distance({0.3, 0.4, 1.5}, 0.0).distance_m, 0.3, 1e-9);
  EXPECT_TRUE(world.SegmentIsFree({1, 1, 1}, {9, 5, 2}, 0.0));
  EXPECT_FALSE(world.SegmentIsFree({1, 1, 1}, {11, 1, 1}, 0.0));
}

TEST(WorldTest, MovingBoxBlocksRaysOnlyWhereItIs) {
  WorldDescription d = testing::Room();
  MovingBox person;
  person.size_m = {0.5, 0.5, 1.8};
  person.speed_mps = 1.0;
  person.waypoints_W = {{5.0, 1.0, 0.0}, {5.0, 5.0, 0.0}};
  d.moving_boxes.push_back(person);
  World world;
  ASSERT_TRUE(World::Build(d, &world).ok());
  // At t = 2 s the person stands at (5, 3).
  auto hit = world.CastRay({2.0, 3.0, 1.0}, Eigen::Vector3d::UnitX(), 50.0, 2.0);
  ASSERT_TRUE(hit.has_value());
  EXPECT_EQ(hit->object, WorldObject::kMovingBox);
  EXPECT_NEAR(hit->distance_m, 2.75, 1e-9);
  // At t = 0 it is at (5, 1): the ray at y = 3 goes through to the wall.
  hit = world.CastRay({2.0, 3.0, 1.0}, Eigen::Vector3d::UnitX(), 50.0, 0.0);
  ASSERT_TRUE(hit.has_value());
  EXPECT_EQ(hit->object, WorldObject::kReferenceMap);
  EXPECT_NEAR(world.Distance({5.0, 3.0, 2.3}, 2.0).distance_m, 0.5, 1e-9);
}

// A room with random map triangles (some lying on the floor plane), rotated static boxes and
// moving boxes, floor and ceiling.
WorldDescription ClutteredRoom() {
  WorldDescription d = testing::Room();
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> x(0.5, 9.5), y(0.5, 5.5), z(0.2, 2.8), u(-0.8, 0.8);
  for (int i = 0; i < 300; ++i) {
    const Eigen::Vector3d c(x(rng), y(rng), z(rng));
    const int b = static_cast<int>(d.vertices_W.size());
    for (int k = 0; k < 3; ++k) d.vertices_W.push_back(c + Eigen::Vector3d(u(rng), u(rng), u(rng)));
    d.triangles.emplace_back(b, b + 1, b + 2);
  }
  // Floor tiles in the plane z = 0, where the map and the floor meet (ties).
  for (int i = 0; i < 20; ++i) {
    const Eigen::Vector3d c(x(rng), y(rng), 0.0);
    const int b = static_cast<int>(d.vertices_W.size());
    d.vertices_W.push_back(c);
    d.vertices_W.push_back(c + Eigen::Vector3d(0.7, 0.1, 0.0));
    d.vertices_W.push_back(c + Eigen::Vector3d(0.2, 0.6, 0.0));
    d.triangles.emplace_back(b, b + 1, b + 2);
  }
  for (int i = 0; i < 6; ++i) {
    OrientedBox box;
    box.center_W = {x(rng), y(rng), z(rng)};
    box.size_m = {0.3 + std::abs(u(rng)), 0.3 + std::abs(u(rng)), 0.3 + std::abs(u(rng))};
    box.yaw_rad = 3.0 * u(rng);
    d.static_boxes.push_back(box);
  }
  for (int i = 0; i < 4; ++i) {
    MovingBox m;
    m.speed_mps = 0.3 + 0.2 * i;
    m.loop = i % 2 == 1;
    for (int k = 0; k < 2 + i; ++k) m.waypoints_W.emplace_back(x(rng), y(rng), 0.0);
    d.moving_boxes.push_back(m);
  }
  d.ceiling_z_m = 2.9;  // Below the wall tops.
  return d;
}

// Reference slab test (as world.cc): entry distance into lo..hi or +inf.
double SlabEntry(const Eigen::Vector3d& o, const Eigen::Vector3d& inv, const Eigen::Vector3d& lo,
                 const Eigen::Vector3d& hi, double s_max) {
  double t0 = 0.0, t1 = s_max;
  for (int k = 0; k < 3; ++k) {
    const double a = (lo[k] - o[k]) * inv[k];
    const double b = (hi[k] - o[k]) * inv[k];
    const double near = a < b ? a : b;
    const double far = a < b ? b : a;
    if (near > t0) t0 = near;
    if (far < t1) t1 = far;
  }
  return t0 <= t1 ? t0 : std::numeric_limits<double>::infinity();
}

// Reference box test: yaw evaluated per call, 0 from inside, +inf for a miss.
double BruteForceBox(const OrientedBox& box, const Eigen::Vector3d& o_W, const Eigen::Vector3d& d_W,
                     double s_max) {
  const double c = std::cos(box.yaw_rad), s = std::sin(box.yaw_rad);
  const Eigen::Vector3d r = o_W - box.center_W;
  const Eigen::Vector3d o(c * r.x() + s * r.y(), -s * r.x() + c * r.y(), r.z());
  const Eigen::Vector3d d(c * d_W.x() + s * d_W.y(), -s * d_W.x() + c * d_W.y(), d_W.z());
  const Eigen::Vector3d half = 0.5 * box.size_m;
  if ((o.array().abs() <= half.array()).all()) return 0.0;
  const Eigen::Vector3d inv(1.0 / d.x(), 1.0 / d.y(), 1.0 / d.z());
  const double entry = SlabEntry(o, inv, -half, half, s_max);
  return entry > 0.0 ? entry : std::numeric_limits<double>::infinity();
}

// The semantics of World::CastRay by brute force: every triangle (nearest, `<`, bound
// max_range), then every static and moving box, then floor and ceiling (each `<=`).
std::optional<WorldRayHit> BruteForceRay(const World& world, const Eigen::Vector3d& o,
                                         const Eigen::Vector3d& direction, double max_range,
                                         double t_s, unsigned layers) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const Eigen::Vector3d d = direction / direction.norm();
  std::optional<WorldRayHit> best;
  double best_s = max_range;
  if (layers & kLayerReferenceMap) {
    for (size_t i = 0; i < world.triangles().size(); ++i) {
      const Eigen::Vector3i& t = world.triangles()[i];
      const Eigen::Vector3d& a = world.vertices_W()[t[0]];
      const Eigen::Vector3d e1 = world.vertices_W()[t[1]] - a;
      const Eigen::Vector3d e2 = world.vertices_W()[t[2]] - a;
      const Eigen::Vector3d p = d.cross(e2);
      const double det = e1.dot(p);
      if (std::abs(det) < 1e-14) continue;
      const double inv = 1.0 / det;
      const Eigen::Vector3d r = o - a;
      const double u = r.dot(p) * inv;
      if (u < 0.0 || u > 1.0) continue;
      const Eigen::Vector3d q = r.cross(e1);
      const double v = d.dot(q) * inv;
      if (v < 0.0 || u + v > 1.0) continue;
      const double s = e2.dot(q) * inv;
      if (s > 0.0 && s < best_s) {
        best_s = s;
        best = WorldRayHit{s, WorldObject::kReferenceMap, static_cast<int>(i)};
      }
    }
  }
  auto boxes = [&](const std::vector<OrientedBox>& list, WorldObject object) {
    for (size_t i = 0; i < list.size(); ++i) {
      const double s = BruteForceBox(list[i], o, d, best_s);
      if (s <= best_s && s != kInf) {
        best_s = s;
        best = WorldRayHit{s, object, static_cast<int>(i)};
      }
    }
  };
  if (layers & kLayerStaticBoxes) boxes(world.static_boxes(), WorldObject::kStaticBox);
  if (layers & kLayerMovingBoxes) {
    std::vector<OrientedBox> placed;
    for (const MovingBox& m : world.moving_boxes()) {
      OrientedBox b;
      b.center_W = MovingBoxCenterAt(m, t_s);
      b.size_m = m.size_m;
      placed.push_back(b);
    }
    boxes(placed, WorldObject::kMovingBox);
  }
  if (layers & kLayerFloorCeiling) {
    if (world.has_floor() && d.z() < 0.0) {
      const double s = -o.z() / d.z();
      if (s > 0.0 && s <= best_s) {
        best_s = s;
        best = WorldRayHit{s, WorldObject::kFloor, -1};
      }
    }
    if (world.ceiling_z_m() && d.z() > 0.0) {
      const double s = (*world.ceiling_z_m() - o.z()) / d.z();
      if (s > 0.0 && s <= best_s) {
        best_s = s;
        best = WorldRayHit{s, WorldObject::kCeiling, -1};
      }
    }
  }
  return best;
}

void ExpectSameHit(const std::optional<WorldRayHit>& want, const std::optional<WorldRayHit>& got,
                   int ray) {
  ASSERT_EQ(want.has_value(), got.has_value()) << "ray " << ray;
  if (!want) return;
  EXPECT_EQ(want->distance_m, got->distance_m) << "ray " << ray;  // Bit for bit.
  EXPECT_EQ(want->object, got->object) << "ray " << ray;
  EXPECT_EQ(want->index, got->index) << "ray " << ray;
}

TEST(WorldTest, FastRayPathsMatchBruteForceExactly) {
  World world;
  ASSERT_TRUE(World::Build(ClutteredRoom(), &world).ok());
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> x(0.1, 9.9), y(0.1, 5.9), z(0.05, 2.85), u(-1.0, 1.0);
  std::uniform_real_distribution<double> range(0.3, 15.0), time(0.0, 30.0);
  const unsigned layer_sets[] = {kLayerAll, kLayerReference, kLayerReferenceMap,
                                 kLayerStaticBoxes | kLayerMovingBoxes, kLayerFloorCeiling};
  int ray = 0;
  int objects_seen[6] = {0, 0, 0, 0, 0, 0};
  for (int batch = 0; batch < 60; ++batch) {
    // Some origins inside a static or moving box, the rest anywhere in the room.
    Eigen::Vector3d origin(x(rng), y(rng), z(rng));
    const double t_s = time(rng);
    if (batch % 10 == 1) origin = world.static_boxes()[batch % 6].center_W;
    if (batch % 10 == 2) origin = MovingBoxCenterAt(world.moving_boxes()[batch % 4], t_s);
    const double max_range = batch % 3 == 0 ? 40.0 : range(rng);
    const unsigned layers = layer_sets[batch % 5];
    std::vector<Eigen::Vector3d> directions;
    for (int k = 0; k < 300; ++k) {
      Eigen::Vector3d dir(u(rng), u(rng), u(rng));
      if (k % 50 == 0) dir = Eigen::Vector3d(u(rng), u(rng), 0.0);  // Level: no floor, no ceiling.
      if (k % 50 == 1) dir = -Eigen::Vector3d::UnitZ();             // Straight down.
      directions.push_back(k % 7 == 0 ? 3.0 * dir : dir);           // Not all unit length.
    }
    std::vector<std::optional<WorldRayHit>> hits;
    world.CastRays(origin, directions, max_range, t_s, layers, &hits);
    ASSERT_EQ(hits.size(), directions.size());
    for (size_t k = 0; k < directions.size(); ++k, ++ray) {
      const auto want = BruteForceRay(world, origin, directions[k], max_range, t_s, layers);
      ExpectSameHit(want, world.CastRay(origin, directions[k], max_range, t_s, layers), ray);
      ExpectSameHit(want, hits[k], ray);
      ++objects_seen[want ? static_cast<int>(want->object) : 0];
    }
  }
  // Every kind of result occurred.
  for (int object = 0; object < 6; ++object) EXPECT_GT(objects_seen[object], 20) << object;
}

TEST(WorldTest, VoxelsBecomeExposedFacesOnly) {
  WorldDescription d;
  d.voxel_size_m = 0.5;
  // A 2 x 1 x 1 bar of voxels: 10 exposed faces, the shared face is dropped.
  d.voxel_centers_W = {{1.25, 1.25, 1.25}, {1.75, 1.25, 1.25}};
  World world;
  ASSERT_TRUE(World::Build(d, &world).ok());
  EXPECT_EQ(world.triangles().size(), 20u);
  const auto hit = world.CastRay({0.0, 1.25, 1.25}, Eigen::Vector3d::UnitX(), 10.0, 0.0);
  ASSERT_TRUE(hit.has_value());
  EXPECT_NEAR(hit->distance_m, 1.0, 1e-9);
  // Outward normal of the hit face (-x) from the winding.
  const Eigen::Vector3i t = world.triangles()[hit->index];
  const auto& v = world.vertices_W();
  const Eigen::Vector3d n = (v[t[1]] - v[t[0]]).cross(v[t[2]] - v[t[0]]).normalized();
  EXPECT_NEAR(n.x(), -1.0, 1e-9);
  EXPECT_NEAR(world.Distance({2.5, 1.25, 1.25}, 0.0, kLayerReferenceMap).distance_m, 0.5, 1e-9);
}

TEST(WorldTest, ValidateNamesBrokenField) {
  WorldDescription d = testing::Room();
  d.triangles.push_back({0, 1, 999});
  World world;
  Status s = World::Build(d, &world);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("triangles["), std::string::npos);
  d = testing::Room();
  OrientedBox b;
  b.size_m = {1.0, -1.0, 1.0};
  d.static_boxes.push_back(b);
  s = World::Build(d, &world);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("static_boxes[0]"), std::string::npos);
  d = testing::Room();
  d.moving_boxes.push_back(MovingBox());
  s = World::Build(d, &world);
  EXPECT_NE(s.message().find("waypoints_W is empty"), std::string::npos);
}

TEST(MovingBoxTest, PingPongWalksBackAndForth) {
  MovingBox m;
  m.speed_mps = 0.5;
  m.waypoints_W = {{0, 0, 0}, {2, 0, 0}, {2, 1, 0}};  // Path length 3 m: 6 s one way.
  m.loop = false;
  EXPECT_TRUE(MovingBoxBaseAt(m, 0.0).isApprox(Eigen::Vector3d(0, 0, 0)));
  EXPECT_TRUE(MovingBoxBaseAt(m, 2.0).isApprox(Eigen::Vector3d(1, 0, 0)));
  EXPECT_TRUE(MovingBoxBaseAt(m, 5.0).isApprox(Eigen::Vector3d(2, 0.5, 0)));
  EXPECT_TRUE(MovingBoxBaseAt(m, 6.0).isApprox(Eigen::Vector3d(2, 1, 0)));
  // Coming back.
  EXPECT_TRUE(MovingBoxBaseAt(m, 7.0).isApprox(Eigen::Vector3d(2, 0.5, 0)));
  EXPECT_TRUE(MovingBoxBaseAt(m, 10.0).isApprox(Eigen::Vector3d(1, 0, 0)));
  EXPECT_TRUE(MovingBoxVelocityAt(m, 10.0).isApprox(Eigen::Vector3d(-0.5, 0, 0)));
  EXPECT_TRUE(MovingBoxVelocityAt(m, 7.0).isApprox(Eigen::Vector3d(0, -0.5, 0)));
  // Period 12 s.
  EXPECT_LT((MovingBoxBaseAt(m, 12.0) - Eigen::Vector3d(0, 0, 0)).norm(), 1e-9);
  EXPECT_TRUE(MovingBoxBaseAt(m, 14.0).isApprox(Eigen::Vector3d(1, 0, 0)));
  EXPECT_TRUE(MovingBoxCenterAt(m, 14.0).isApprox(Eigen::Vector3d(1, 0, 0.9)));
}

TEST(MovingBoxTest, LoopCyclesThroughTheFirstWaypoint) {
  MovingBox m;
  m.speed_mps = 1.0;
  m.waypoints_W = {{0, 0, 0}, {3, 0, 0}, {3, 4, 0}};  // Closing leg 5 m: period 12 s.
  m.loop = true;
  EXPECT_TRUE(MovingBoxBaseAt(m, 3.0).isApprox(Eigen::Vector3d(3, 0, 0)));
  EXPECT_TRUE(MovingBoxBaseAt(m, 5.0).isApprox(Eigen::Vector3d(3, 2, 0)));
  // On the closing leg from (3, 4) back to (0, 0).
  EXPECT_TRUE(MovingBoxBaseAt(m, 9.5).isApprox(Eigen::Vector3d(1.5, 2, 0)));
  EXPECT_TRUE(MovingBoxVelocityAt(m, 9.5).isApprox(Eigen::Vector3d(-0.6, -0.8, 0)));
  EXPECT_TRUE(MovingBoxBaseAt(m, 15.0).isApprox(Eigen::Vector3d(3, 0, 0)));
}

TEST(MovingBoxTest, SingleWaypointOrZeroSpeedStandsStill) {
  MovingBox m;
  m.waypoints_W = {{1, 2, 0}};
  EXPECT_TRUE(MovingBoxBaseAt(m, 100.0).isApprox(Eigen::Vector3d(1, 2, 0)));
  EXPECT_TRUE(MovingBoxVelocityAt(m, 100.0).isZero());
  m.waypoints_W.push_back({5, 2, 0});
  m.speed_mps = 0.0;
  EXPECT_TRUE(MovingBoxBaseAt(m, 100.0).isApprox(Eigen::Vector3d(1, 2, 0)));
}

TEST(MovingBoxTest, PingPongStandsAtEveryWaypointOnEveryArrival) {
  MovingBox m;
  m.speed_mps = 1.0;
  m.waypoints_W = {{0, 0, 0}, {2, 0, 0}, {2, 1, 0}};
  m.dwell_s = {1.0, 0.5, 2.0};
  ASSERT_TRUE(MovingBoxDwells(m));
  // Stands at w0 from t = 0 to 1, walks 2 s to w1, stands 0.5 s, walks 1 s to w2 (t = 4.5),
  // stands 2 s, walks back 1 s to w1 (t = 7.5), stands 0.5 s, walks 2 s to w0 (t = 10): period
  // 10 s, and the next stand at w0 begins.
  EXPECT_TRUE(MovingBoxBaseAt(m, 0.0).isApprox(Eigen::Vector3d(0, 0, 0)));
  EXPECT_TRUE(MovingBoxVelocityAt(m, 0.0).isZero());
  EXPECT_TRUE(MovingBoxBaseAt(m, 0.9).isApprox(Eigen::Vector3d(0, 0, 0)));
  EXPECT_TRUE(MovingBoxVelocityAt(m, 0.9).isZero());
  EXPECT_TRUE(MovingBoxBaseAt(m, 2.0).isApprox(Eigen::Vector3d(1, 0, 0)));
  EXPECT_TRUE(MovingBoxVelocityAt(m, 2.0).isApprox(Eigen::Vector3d(1, 0, 0)));
  EXPECT_TRUE(MovingBoxBaseAt(m, 3.2).isApprox(Eigen::Vector3d(2, 0, 0)));
  EXPECT_TRUE(MovingBoxVelocityAt(m, 3.2).isZero());
  EXPECT_TRUE(MovingBoxBaseAt(m, 4.0).isApprox(Eigen::Vector3d(2, 0.5, 0)));
  EXPECT_TRUE(MovingBoxBaseAt(m, 6.0).isApprox(Eigen::Vector3d(2, 1, 0)));
  EXPECT_TRUE(MovingBoxVelocityAt(m, 6.0).isZero());
  EXPECT_TRUE(MovingBoxBaseAt(m, 7.0).isApprox(Eigen::Vector3d(2, 0.5, 0)));
  EXPECT_TRUE(MovingBoxVelocityAt(m, 7.0).isApprox(Eigen::Vector3d(0, -1, 0)));
  EXPECT_TRUE(MovingBoxBaseAt(m, 7.8).isApprox(Eigen::Vector3d(2, 0, 0)));
  EXPECT_TRUE(MovingBoxBaseAt(m, 9.0).isApprox(Eigen::Vector3d(1, 0, 0)));
  EXPECT_TRUE(MovingBoxVelocityAt(m, 9.0).isApprox(Eigen::Vector3d(-1, 0, 0)));
  EXPECT_TRUE(MovingBoxBaseAt(m, 10.5).isApprox(Eigen::Vector3d(0, 0, 0)));
  EXPECT_TRUE(MovingBoxBaseAt(m, 12.0).isApprox(Eigen::Vector3d(1, 0, 0)));
  EXPECT_TRUE(MovingBoxCenterAt(m, 12.0).isApprox(Eigen::Vector3d(1, 0, 0.9)));
}

TEST(MovingBoxTest, LoopStandsAtEachWaypointOncePerLap) {
  MovingBox m;
  m.speed_mps = 1.0;
  m.waypoints_W = {{0, 0, 0}, {3, 0, 0}, {3, 4, 0}};  // Legs 3, 4 and 5 m.
  m.loop = true;
  m.dwell_s = {0.0, 2.0, 0.0};
  // Walks 3 s, stands 2 s at (3, 0), walks 4 s and 5 s: period 14 s.
  EXPECT_TRUE(MovingBoxBaseAt(m, 1.0).isApprox(Eigen::Vector3d(1, 0, 0)));
  EXPECT_TRUE(MovingBoxVelocityAt(m, 0.0).isApprox(Eigen::Vector3d(1, 0, 0)));
  EXPECT_TRUE(MovingBoxBaseAt(m, 4.0).isApprox(Eigen::Vector3d(3, 0, 0)));
  EXPECT_TRUE(MovingBoxVelocityAt(m, 4.0).isZero());
  EXPECT_TRUE(MovingBoxBaseAt(m, 7.0).isApprox(Eigen::Vector3d(3, 2, 0)));
  EXPECT_TRUE(MovingBoxBaseAt(m, 11.5).isApprox(Eigen::Vector3d(1.5, 2, 0)));
  EXPECT_TRUE(MovingBoxBaseAt(m, 15.0).isApprox(Eigen::Vector3d(1, 0, 0)));
}

TEST(MovingBoxTest, ZeroDwellsWalkExactlyAsWithout) {
  MovingBox a;
  a.speed_mps = 0.7;
  a.waypoints_W = {{0, 0, 0}, {2, 0, 0}, {2, 1, 0}};
  MovingBox b = a;
  b.dwell_s = {0.0, 0.0, 0.0};
  EXPECT_FALSE(MovingBoxDwells(b));
  for (double t = 0.0; t < 20.0; t += 0.37) {
    EXPECT_EQ(MovingBoxBaseAt(a, t), MovingBoxBaseAt(b, t));
    EXPECT_EQ(MovingBoxVelocityAt(a, t), MovingBoxVelocityAt(b, t));
  }
}

TEST(MovingBoxTest, WorldPlacesAStandingPersonWhereItStands) {
  WorldDescription d = testing::Room();
  MovingBox person;
  person.speed_mps = 1.0;
  person.waypoints_W = {{5.0, 1.0, 0.0}, {5.0, 5.0, 0.0}};
  person.dwell_s = {0.0, 10.0};
  d.moving_boxes.push_back(person);
  World world;
  ASSERT_TRUE(World::Build(d, &world).ok());
  // Arrives at (5, 5) at t = 4 s and stands there until t = 14 s.
  for (double t : {4.5, 9.0, 13.9}) {
    EXPECT_NEAR(world.Distance({5.0, 5.0, 2.3}, t, kLayerMovingBoxes).distance_m, 0.5, 1e-9);
  }
  EXPECT_NEAR(world.Distance({5.0, 4.0, 0.9}, 15.0, kLayerMovingBoxes).distance_m, 0.0, 1e-9);
  d.moving_boxes[0].dwell_s = {1.0};
  EXPECT_NE(World::Build(d, &world).message().find("dwell_s"), std::string::npos);
  d.moving_boxes[0].dwell_s = {1.0, -1.0};
  EXPECT_NE(World::Build(d, &world).message().find("dwell_s"), std::string::npos);
}

}  // namespace
}  // namespace vantage
