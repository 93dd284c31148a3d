// The Embree ray caster of World::CastRays against the reference caster (World's own
// double-precision BVH, World::CastRaysReference): every beam of several full-density LiDAR scans
// from several positions and times, on the bundled sample worlds and on the shared maps and
// scenarios (skipped when absent). docs/simulator.md, "Ray casting", states the rules asserted
// here.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/sim/lidar.h"
#include "core/sim/world.h"
#include "formats/map_reader.h"
#include "formats/scenario_json.h"
#include "tests/sim/test_worlds.h"
#include "tests/support/shared_data.h"

namespace vantage {
namespace {

namespace fs = std::filesystem;

// Equal distances: the Embree caster reports the reference caster's own double-precision
// distance to the plane of the triangle it finds, so the same triangle gives the same bits;
// another triangle of the same plane (a wall split into several triangles, overlapping voxel
// faces) differs by a few double roundings. 1e-9 m per metre of range is far above that and far
// below anything physical.
double SameDistance(double range_m) { return 1e-9 * (1.0 + range_m); }

// Float rounding of Embree's single-precision traversal: coordinates and distances carry a
// relative error of about 6e-8 each, and its intersection test a few of those. A triangle within
// 1e-5 m per metre (of range and of the origin's largest coordinate) of an edge may be reported
// or missed by Embree where the double-precision test decides otherwise, and of two triangles
// that near to each other along the ray Embree may keep either.
double FloatRounding(double range_m, const Eigen::Vector3d& o_W) {
  return 1e-5 * (1.0 + range_m + o_W.cwiseAbs().maxCoeff());
}

double PointSegmentDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                            const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double f = std::clamp((p - a).dot(ab) / std::max(ab.squaredNorm(), 1e-300), 0.0, 1.0);
  return (p - (a + f * ab)).norm();
}

// Distance from the point where the ray meets map triangle `tri` at s to its nearest edge [m].
double EdgeDistance(const World& world, int tri, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                    double s) {
  const Eigen::Vector3i& t = world.triangles()[tri];
  const Eigen::Vector3d p = o + s * d;
  const auto& v = world.vertices_W();
  return std::min({PointSegmentDistance(p, v[t[0]], v[t[1]]),
                   PointSegmentDistance(p, v[t[1]], v[t[2]]),
                   PointSegmentDistance(p, v[t[2]], v[t[0]])});
}

struct Tally {
  long rays = 0;
  long hits = 0;
  long same = 0;            // Same hit / no hit, kind and distance (SameDistance).
  long other_triangle = 0;  // Both on the map, equal distances, another triangle index.
  long float_order = 0;     // Both on the map, distances apart by float rounding only.
  long grazing = 0;         // Explained by a map triangle's edge at float rounding.
  long unexplained = 0;
};

// Casts every beam of `lidar` from p at the given yaws and times with both casters and tallies
// the comparison; every disagreement must be a float-rounding case (see above).
void Compare(const std::string& label, const World& world, const LidarModel& lidar,
             const Eigen::Vector3d& p, const std::vector<double>& yaws,
             const std::vector<double>& times, Tally* tally) {
  const double range = lidar.options().max_range_m;
  std::vector<Eigen::Vector3d> d_W(lidar.directions_S().size());
  std::vector<std::optional<WorldRayHit>> embree(d_W.size()), reference(d_W.size());
  for (double yaw : yaws) {
    const Eigen::Matrix3d R = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    for (size_t i = 0; i < d_W.size(); ++i) d_W[i] = R * lidar.directions_S()[i];
    for (double t : times) {
      const int n = static_cast<int>(d_W.size());
      world.CastRays(p, d_W.data(), n, range, t, kLayerAll, embree.data());
      world.CastRaysReference(p, d_W.data(), n, range, t, kLayerAll, reference.data());
      for (int i = 0; i < n; ++i) {
        ++tally->rays;
        const auto& e = embree[i];
        const auto& r = reference[i];
        if (r) ++tally->hits;
        const double s_e = e ? e->distance_m : range;
        const double s_r = r ? r->distance_m : range;
        if (e.has_value() == r.has_value() &&
            (!e || (e->object == r->object && std::abs(s_e - s_r) <= SameDistance(s_r)))) {
          if (e && e->index != r->index) {
            ++tally->other_triangle;
          } else {
            ++tally->same;
          }
          continue;
        }
        const double rounding = FloatRounding(std::max(s_e, s_r), p);
        const bool e_map = e && e->object == WorldObject::kReferenceMap;
        const bool r_map = r && r->object == WorldObject::kReferenceMap;
        if (e_map && r_map && std::abs(s_e - s_r) <= rounding) {
          ++tally->float_order;
          continue;
        }
        // A map triangle that one caster hit and the other did not, hit within float rounding of
        // its edge; or both casters within float rounding of each other (e.g. a floor triangle
        // against the floor plane).
        const bool grazing =
            (e_map && EdgeDistance(world, e->index, p, d_W[i].normalized(), s_e) <= rounding) ||
            (r_map && EdgeDistance(world, r->index, p, d_W[i].normalized(), s_r) <= rounding) ||
            (e && r && std::abs(s_e - s_r) <= rounding);
        if (grazing) {
          ++tally->grazing;
          continue;
        }
        ++tally->unexplained;
        ADD_FAILURE() << label << ": beam " << i << " from " << p.transpose() << " yaw " << yaw
                      << " t " << t << ": Embree "
                      << (e ? std::string(WorldObjectName(e->object)) + " " +
                                  std::to_string(e->index) + " at " + std::to_string(s_e)
                            : std::string("no hit"))
                      << ", reference "
                      << (r ? std::string(WorldObjectName(r->object)) + " " +
                                  std::to_string(r->index) + " at " + std::to_string(s_r)
                            : std::string("no hit"));
      }
    }
  }
}

// Compares the casters on `world` from `start` (when given) and from four points spread over
// the map at z = 1 m (or half the ceiling), full density (625 x 32 beams), three yaws and three
// times (the moving boxes move between them).
void CompareWorld(const std::string& label, const World& world,
                  const std::optional<Eigen::Vector3d>& start) {
  LidarOptions options;
  options.horizontal_beams = 625;
  options.vertical_beams = 32;
  const LidarModel lidar(options);
  const Eigen::Vector3d lo = world.map_min_W(), hi = world.map_max_W();
  const double z = std::min(1.0, 0.5 * world.ceiling_z_m().value_or(2.0));
  std::vector<Eigen::Vector3d> positions;
  if (start) positions.push_back(*start);
  for (const auto& f : {Eigen::Vector2d(0.5, 0.5), Eigen::Vector2d(0.27, 0.31),
                        Eigen::Vector2d(0.71, 0.64), Eigen::Vector2d(0.33, 0.77)}) {
    positions.emplace_back(lo.x() + f.x() * (hi.x() - lo.x()), lo.y() + f.y() * (hi.y() - lo.y()),
                           z);
  }
  Tally tally;
  for (const Eigen::Vector3d& p : positions) {
    Compare(label, world, lidar, p, {0.0, 0.7, 2.1}, {0.0, 7.3, 31.1}, &tally);
  }
  std::printf(
      "[%s] %zu triangles: %ld rays, %ld hits; same %ld, same distance on another triangle %ld, "
      "float order %ld, grazing edge %ld, unexplained %ld\n",
      label.c_str(), world.triangles().size(), tally.rays, tally.hits, tally.same,
      tally.other_triangle, tally.float_order, tally.grazing, tally.unexplained);
  EXPECT_EQ(tally.unexplained, 0) << label;
  // Float-rounding cases are rare: at most one beam in 1,000 (the most seen: 3.6 in 10,000 on
  // floorplan1.ply, whose overlapping walls lie 1e-7 m apart).
  EXPECT_LE(tally.float_order + tally.grazing, tally.rays / 1000) << label;
  EXPECT_GT(tally.hits, 0) << label;
}

World BuildWorld(const WorldDescription& d) {
  World world;
  const Status status = World::Build(d, &world);
  EXPECT_TRUE(status.ok()) << status.ToString();
  return world;
}

TEST(WorldReferenceCasterTest, RoomWithBoxesAndAPersonAgrees) {
  WorldDescription d = testing::Room();
  OrientedBox box;
  box.center_W = {7.0, 2.0, 0.6};
  box.size_m = {1.0, 0.8, 1.2};
  box.yaw_rad = 0.4;
  d.static_boxes.push_back(box);
  MovingBox person;
  person.waypoints_W = {{1.5, 3.0, 0.0}, {8.5, 3.0, 0.0}};
  d.moving_boxes.push_back(person);
  CompareWorld("room", BuildWorld(d), Eigen::Vector3d(2.0, 1.5, 1.0));
}

TEST(WorldReferenceCasterTest, SampleScenariosAgree) {
  const fs::path dir = fs::path(VANTAGE_SOURCE_DIR) / "samples" / "scenarios";
  int worlds = 0;
  for (const char* name : {"office_floor_people.json", "office_floor_boxes.json",
                           "column_hall_people.json", "tunnel_bend_people.json"}) {
    const Scenario s = ReadScenario((dir / name).string());
    const World world = BuildWorld(WorldFromMap(ReadSurfaceMap(s.reference_map_path), s, 0.1));
    CompareWorld(name, world, s.start_W);
    ++worlds;
  }
  // The point-cloud sample (voxelised into faces).
  const fs::path cloud = fs::path(VANTAGE_SOURCE_DIR) / "samples" / "column_hall_cloud.ply";
  CompareWorld("column_hall_cloud.ply",
               BuildWorld(WorldFromMap(ReadSurfaceMap(cloud.string()), Scenario(), 0.1)),
               std::nullopt);
  EXPECT_EQ(worlds, 4);
}

class SharedMapTest : public ::testing::TestWithParam<const char*> {};

TEST_P(SharedMapTest, Agrees) {
  const fs::path path = fs::path(VANTAGE_SHARED_DIR) / "maps" / GetParam();
  if (!fs::exists(path)) VANTAGE_SHARED_MISSING("shared map not found: " << path);
  const World world = BuildWorld(WorldFromMap(ReadSurfaceMap(path.string()), Scenario(), 0.1));
  CompareWorld(GetParam(), world, std::nullopt);
}

INSTANTIATE_TEST_SUITE_P(Maps, SharedMapTest,
                         ::testing::Values("floorplan1.ply", "floorplan2.ply",
                                           "tunnel_straight.ply", "tunnel.bt", "office_surface.pcd",
                                           "mocap.stl", "MBS.pcd", "dronearena_static_map.pcd",
                                           "pipe.pcd"),
                         [](const ::testing::TestParamInfo<const char*>& param) {
                           std::string name = param.param;
                           std::replace(name.begin(), name.end(), '.', '_');
                           return name;
                         });

// The shared scenarios: their maps with the static boxes and the walking people.
TEST(WorldReferenceCasterTest, SharedScenariosAgree) {
  const fs::path dir = fs::path(VANTAGE_SHARED_DIR) / "scenarios";
  if (!fs::is_directory(dir)) VANTAGE_SHARED_MISSING("no shared scenarios at " << dir);
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.path().extension() == ".json") files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) VANTAGE_SHARED_MISSING("no shared scenarios at " << dir);
  for (const fs::path& file : files) {
    const Scenario s = ReadScenario(file.string());
    const World world = BuildWorld(WorldFromMap(ReadSurfaceMap(s.reference_map_path), s, 0.1));
    CompareWorld(s.name, world, s.start_W);
  }
}

}  // namespace
}  // namespace vantage
