// Inserting a LiDAR scan into the onboard map (OccupancyMap::InsertScan, occupancy_map_scan.cc):
// hits, free space, the sensor model's clamping, dynamic returns, reference walls kept solid,
// shadows behind new obstacles, the volume bound, two ray walkers, and OctoMap's own insertion
// as the reference.
#include "core/flight/occupancy_map.h"

#include <cmath>
#include <fstream>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include "core/common/angles.h"
#include "tests/flight/occupancy_map_test_util.h"
#include "tests/support/shared_data.h"

namespace vantage {
namespace {

using namespace occupancy_map_test;

TEST(OccupancyMapTest, ScanBeyondTheVolumeUpdatesTheOctreeThereOnlyWhenAsked) {
  // The volume ends at x = 6.1 (its last voxel holds x = 6); a wall at x = 8 is outside it.
  OccupancyMapOptions outside_too = SmallRoomOptions();
  outside_too.map_outside_volume = true;
  auto clipped = MapWithReference({Eigen::Vector3d(-2.5, -2.5, 0.0)});
  auto full = MapWithReference({Eigen::Vector3d(-2.5, -2.5, 0.0)}, outside_too);
  const Eigen::Isometry3d T_WS = Pose(Eigen::Vector3d(0.0, 0.0, 1.0), 0.0);
  for (int i = 0; i < 2; ++i) {
    clipped->InsertScan(ToSensor(WallPoints(8.0), T_WS), T_WS, {});
    full->InsertScan(ToSensor(WallPoints(8.0), T_WS), T_WS, {});
  }
  EXPECT_EQ(full->State(Eigen::Vector3d(8.0, 0.0, 1.0)), VoxelState::kOccupied);
  EXPECT_EQ(full->State(Eigen::Vector3d(7.0, 0.0, 1.0)), VoxelState::kFree);
  EXPECT_GT(full->NewOccupiedCount(), 1000);
  // By default nothing beyond the volume's faces is mapped, and the rays clear the volume up
  // to and including its last voxel.
  EXPECT_EQ(clipped->State(Eigen::Vector3d(8.0, 0.0, 1.0)), VoxelState::kUnknown);
  EXPECT_EQ(clipped->State(Eigen::Vector3d(6.15, 0.0, 1.0)), VoxelState::kUnknown);
  EXPECT_EQ(clipped->State(Eigen::Vector3d(6.05, 0.0, 1.0)), VoxelState::kFree);
  EXPECT_EQ(clipped->NewOccupiedCount(), 0);
  for (const auto* map : {clipped.get(), full.get()}) {
    EXPECT_EQ(map->State(Eigen::Vector3d(4.0, 0.0, 1.0)), VoxelState::kFree);
    // Outside the volume the distance field counts everything as solid.
    EXPECT_LT(map->Distance(Eigen::Vector3d(7.8, 0.0, 1.0), nullptr), 0.0);
  }
}

TEST(OccupancyMapTest, InsideTheVolumeMappingOutsideChangesNoAnswer) {
  // Random scans from poses inside and outside the volume, many of their rays leaving it or
  // entering it: with and without map_outside_volume every voxel of the volume has the same
  // state and distance, and the summaries differ only by the voxels outside.
  OccupancyMapOptions outside_too = SmallRoomOptions();
  outside_too.map_outside_volume = true;
  const std::vector<Eigen::Vector3d> reference = WallPoints(3.0);
  auto clipped = MapWithReference(reference);
  auto full = MapWithReference(reference, outside_too);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::uniform_real_distribution<double> range(0.5, 14.0);
  for (int scan = 0; scan < 12; ++scan) {
    // Every fourth pose lies beyond the volume's +x face (x = 6.05).
    const Eigen::Vector3d origin_W(scan % 4 == 3 ? 7.0 : 1.5 + 3.0 * unit(rng), 2.5 * unit(rng),
                                   1.25 + unit(rng));
    const Eigen::Isometry3d T_WS = Pose(origin_W, 3.0 * unit(rng));
    std::vector<Eigen::Vector3d> points_S;
    for (int k = 0; k < 3000; ++k) {
      const Eigen::Vector3d dir = Eigen::Vector3d(unit(rng), unit(rng), 0.4 * unit(rng));
      points_S.push_back(range(rng) * dir.normalized());
    }
    const ScanInsertSummary a = clipped->InsertScan(points_S, T_WS, {});
    const ScanInsertSummary b = full->InsertScan(points_S, T_WS, {});
    EXPECT_LE(a.free_updates, b.free_updates);
    EXPECT_LT(a.free_updates, b.free_updates) << "no ray left the volume in scan " << scan;
    EXPECT_EQ(a.points_beyond_range, b.points_beyond_range);
  }
  const Eigen::Vector3d lo = clipped->distance_bounds_min_W();
  const Eigen::Vector3d hi = clipped->distance_bounds_max_W();
  int compared = 0;
  int free_voxels = 0;
  for (double x = lo.x(); x <= hi.x() + 1e-9; x += 0.1) {
    for (double y = lo.y(); y <= hi.y() + 1e-9; y += 0.1) {
      for (double z = lo.z(); z <= hi.z() + 1e-9; z += 0.1) {
        const Eigen::Vector3d p(x, y, z);
        const VoxelState state = clipped->State(p);
        ASSERT_EQ(state, full->State(p)) << p.transpose();
        ASSERT_EQ(clipped->Distance(p, nullptr), full->Distance(p, nullptr)) << p.transpose();
        free_voxels += state == VoxelState::kFree;
        ++compared;
      }
    }
  }
  EXPECT_GT(compared, 100000);
  EXPECT_GT(free_voxels, 10000);
  EXPECT_EQ(clipped->State(Eigen::Vector3d(7.0, 0.0, 1.25)), VoxelState::kUnknown);
  EXPECT_NE(full->State(Eigen::Vector3d(7.0, 0.0, 1.25)), VoxelState::kUnknown);
}

TEST(OccupancyMapTest, WalkingTheRaysOnTwoThreadsChangesNothing) {
  // The same random scans (some rays leaving the volume, a box standing in the room) into a
  // map walked by one thread and one walked by two: equal summaries, equal new voxels in the
  // same order of discovery, and every voxel of the volume with the same state and distance.
  OccupancyMapOptions one_thread = SmallRoomOptions();
  one_thread.threads = 1;
  OccupancyMapOptions two_threads = SmallRoomOptions();
  two_threads.threads = 2;
  const std::vector<Eigen::Vector3d> reference = WallPoints(3.0);
  auto serial = MapWithReference(reference, one_thread);
  auto parallel = MapWithReference(reference, two_threads);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::uniform_real_distribution<double> range(0.5, 9.0);
  for (int scan = 0; scan < 10; ++scan) {
    const Eigen::Isometry3d T_WS = Pose(
        Eigen::Vector3d(1.0 + unit(rng), 2.0 * unit(rng), 1.2 + 0.5 * unit(rng)), 3.0 * unit(rng));
    std::vector<Eigen::Vector3d> points_S;
    for (int k = 0; k < 5000; ++k) {
      const Eigen::Vector3d dir = Eigen::Vector3d(unit(rng), unit(rng), 0.4 * unit(rng));
      points_S.push_back(range(rng) * dir.normalized());
    }
    // The face of a box standing in the room, seen by every scan.
    for (double y = -1.6; y <= -0.4; y += 0.05) {
      for (double z = 0.4; z <= 1.6; z += 0.05) {
        points_S.push_back(T_WS.inverse() * Eigen::Vector3d(2.2, y, z));
      }
    }
    const ScanInsertSummary a = serial->InsertScan(points_S, T_WS, {});
    const ScanInsertSummary b = parallel->InsertScan(points_S, T_WS, {});
    EXPECT_EQ(a.free_updates, b.free_updates) << scan;
    EXPECT_EQ(a.occupied_updates, b.occupied_updates) << scan;
    EXPECT_EQ(a.state_changes, b.state_changes) << scan;
    EXPECT_EQ(a.new_occupied_voxels, b.new_occupied_voxels) << scan;
    EXPECT_EQ(a.shadow_voxels, b.shadow_voxels) << scan;
    EXPECT_GT(a.free_updates, 10000) << scan;
  }
  EXPECT_GT(serial->NewOccupiedCount(), 20);
  EXPECT_EQ(serial->NewOccupiedVoxels(), parallel->NewOccupiedVoxels());
  const Eigen::Vector3d lo = serial->distance_bounds_min_W();
  const Eigen::Vector3d hi = serial->distance_bounds_max_W();
  for (double x = lo.x(); x <= hi.x() + 1e-9; x += 0.1) {
    for (double y = lo.y(); y <= hi.y() + 1e-9; y += 0.1) {
      for (double z = lo.z(); z <= hi.z() + 1e-9; z += 0.1) {
        const Eigen::Vector3d p(x, y, z);
        ASSERT_EQ(serial->State(p), parallel->State(p)) << p.transpose();
        Eigen::Vector3d g1, g2;
        ASSERT_EQ(serial->Distance(p, &g1), parallel->Distance(p, &g2)) << p.transpose();
        ASSERT_EQ(g1, g2) << p.transpose();
      }
    }
  }
  one_thread.threads = 0;
  EXPECT_NE(one_thread.Validate().message().find("threads"), std::string::npos);
}

TEST(OccupancyMapTest, RescanOfClampedSpaceCountsUpdatesButChangesNothing) {
  // One wall inside the volume (x = 3) and one beyond it (x = 8, seen through a gap in the
  // first), so both the cached volume and the octree-only path are exercised. After enough
  // scans every traced voxel sits at a clamping bound; a further scan must still count its
  // updates but change no state, no distance and no new-voxel count.
  OccupancyMapOptions options = SmallRoomOptions();
  options.map_outside_volume = true;
  auto map = MapWithReference({Eigen::Vector3d(-2.5, -2.5, 0.0)}, options);
  const Eigen::Isometry3d T_WS = Pose(Eigen::Vector3d(0.0, 0.0, 1.0), 0.0);
  std::vector<Eigen::Vector3d> targets;
  for (const Eigen::Vector3d& p : WallPoints(3.0)) {
    if (std::abs(p.y()) > 0.5) targets.push_back(p);
  }
  for (const Eigen::Vector3d& p : WallPoints(8.0)) {
    if (std::abs(p.y()) < 0.8) targets.push_back(p);
  }
  const std::vector<Eigen::Vector3d> scan = ToSensor(targets, T_WS);
  ScanInsertSummary before;
  for (int i = 0; i < 8; ++i) before = map->InsertScan(scan, T_WS, {});
  const std::vector<Eigen::Vector3d> probes = {
      Eigen::Vector3d(3.0, 1.0, 1.0), Eigen::Vector3d(8.0, 0.0, 1.0),
      Eigen::Vector3d(2.0, 1.0, 1.0), Eigen::Vector3d(5.0, 0.0, 1.0),
      Eigen::Vector3d(7.0, 0.2, 1.5), Eigen::Vector3d(2.7, -1.2, 0.4)};
  std::vector<VoxelState> states;
  std::vector<double> distances;
  for (const Eigen::Vector3d& p : probes) {
    states.push_back(map->State(p));
    distances.push_back(map->Distance(p, nullptr));
  }
  EXPECT_EQ(states[0], VoxelState::kOccupied);
  EXPECT_EQ(states[1], VoxelState::kOccupied);
  EXPECT_EQ(states[3], VoxelState::kFree);
  const ScanInsertSummary after = map->InsertScan(scan, T_WS, {});
  EXPECT_EQ(after.state_changes, 0);
  EXPECT_GT(after.free_updates, 1000);
  EXPECT_EQ(after.free_updates, before.free_updates);
  EXPECT_EQ(after.occupied_updates, before.occupied_updates);
  EXPECT_EQ(after.new_occupied_voxels, before.new_occupied_voxels);
  for (size_t k = 0; k < probes.size(); ++k) {
    EXPECT_EQ(map->State(probes[k]), states[k]) << k;
    EXPECT_EQ(map->Distance(probes[k], nullptr), distances[k]) << k;
  }
}

TEST(OccupancyMapTest, WallScanOccupiesWallAndFreesSpaceInFront) {
  auto map = MapWithReference({Eigen::Vector3d(-2.5, -2.5, 0.0)});
  ASSERT_NE(map, nullptr);
  const Eigen::Isometry3d T_WS = Pose(Eigen::Vector3d(0.0, 0.0, 1.0), 0.3);
  const std::vector<Eigen::Vector3d> wall = WallPoints(3.0);
  ScanInsertSummary summary;
  // A single hit gives 0.70 < 0.80: two scans are needed to cross the threshold.
  for (int i = 0; i < 2; ++i) summary = map->InsertScan(ToSensor(wall, T_WS), T_WS, {});
  EXPECT_EQ(summary.points, static_cast<int>(wall.size()));
  EXPECT_EQ(summary.points_beyond_range, 0);
  EXPECT_GT(summary.free_updates, 0);
  EXPECT_EQ(map->State(Eigen::Vector3d(3.0, 0.0, 1.0)), VoxelState::kOccupied);
  EXPECT_EQ(map->State(Eigen::Vector3d(3.0, 1.0, 2.0)), VoxelState::kOccupied);
  for (double x = 0.3; x < 2.8; x += 0.25) {
    EXPECT_EQ(map->State(Eigen::Vector3d(x, 0.0, 1.0)), VoxelState::kFree) << "x = " << x;
  }
  EXPECT_EQ(map->State(Eigen::Vector3d(3.5, 0.0, 1.0)), VoxelState::kUnknown);
  // The wall is new relative to the reference.
  EXPECT_GT(summary.new_occupied_voxels, 1000);
  EXPECT_EQ(summary.new_occupied_voxels, map->NewOccupiedCount());
}

TEST(OccupancyMapTest, SingleHitStaysBelowThreshold) {
  auto map = MapWithReference({Eigen::Vector3d(-2.5, -2.5, 0.0)});
  const Eigen::Isometry3d T_WS = Pose(Eigen::Vector3d(0.0, 0.0, 1.0), 0.0);
  map->InsertScan(ToSensor(WallPoints(3.0), T_WS), T_WS, {});
  // p_hit 0.70 from unknown (0.5) is below the 0.80 occupancy threshold.
  EXPECT_EQ(map->State(Eigen::Vector3d(3.0, 0.0, 1.0)), VoxelState::kFree);
}

TEST(OccupancyMapTest, MaxRangeRayClearsButDoesNotOccupy) {
  OccupancyMapOptions options = SmallRoomOptions();
  options.max_range_m = 2.0;
  std::unique_ptr<OccupancyMap> map;
  ASSERT_TRUE(
      OccupancyMap::CreateFromPoints(options, {Eigen::Vector3d(-2.5, -2.5, 0.0)}, &map).ok());
  const Eigen::Isometry3d T_WS = Pose(Eigen::Vector3d(0.0, 0.0, 1.0), 0.0);
  // Returns at 5 m along +x, beyond the 2 m range.
  std::vector<Eigen::Vector3d> far_S(50, Eigen::Vector3d(5.0, 0.0, 0.0));
  ScanInsertSummary summary;
  for (int i = 0; i < 3; ++i) summary = map->InsertScan(far_S, T_WS, {});
  EXPECT_EQ(summary.points_beyond_range, 50);
  EXPECT_EQ(summary.occupied_updates, 0);
  EXPECT_EQ(map->State(Eigen::Vector3d(1.0, 0.0, 1.0)), VoxelState::kFree);
  EXPECT_EQ(map->State(Eigen::Vector3d(1.9, 0.0, 1.0)), VoxelState::kFree);
  EXPECT_EQ(map->State(Eigen::Vector3d(5.0, 0.0, 1.0)), VoxelState::kUnknown);
  EXPECT_EQ(map->State(Eigen::Vector3d(3.0, 0.0, 1.0)), VoxelState::kUnknown);
  EXPECT_EQ(map->NewOccupiedCount(), 0);
}

TEST(OccupancyMapTest, DynamicObstacleIsNotBurnedIn) {
  auto map = MapWithReference(WallPoints(4.0));
  const Eigen::Isometry3d T_WS = Pose(Eigen::Vector3d(0.0, 0.0, 1.0), 0.0);
  // A person standing at x = 2: returns on its front face.
  DynamicObstacleTrack person;
  person.track_id = 7;
  person.center_W = Eigen::Vector3d(2.2, 0.0, 0.9);
  person.half_size_m = Eigen::Vector3d(0.2, 0.25, 0.9);
  std::vector<Eigen::Vector3d> hits_W;
  for (double y = -0.2; y <= 0.2 + 1e-9; y += 0.05) {
    for (double z = 0.2; z <= 1.6 + 1e-9; z += 0.05) hits_W.emplace_back(2.0, y, z);
  }
  ScanInsertSummary summary;
  for (int i = 0; i < 4; ++i) summary = map->InsertScan(ToSensor(hits_W, T_WS), T_WS, {person});
  EXPECT_EQ(summary.points_dynamic, static_cast<int>(hits_W.size()));
  EXPECT_EQ(summary.occupied_updates, 0);
  EXPECT_NE(map->State(Eigen::Vector3d(2.0, 0.0, 1.0)), VoxelState::kOccupied);
  EXPECT_EQ(map->NewOccupiedCount(), 0);
  // The space in front of the person is still cleared.
  EXPECT_EQ(map->State(Eigen::Vector3d(1.0, 0.0, 1.0)), VoxelState::kFree);

  // Without the track the same returns are burned in.
  for (int i = 0; i < 4; ++i) map->InsertScan(ToSensor(hits_W, T_WS), T_WS, {});
  EXPECT_EQ(map->State(Eigen::Vector3d(2.0, 0.0, 1.0)), VoxelState::kOccupied);
  EXPECT_GT(map->NewOccupiedCount(), 0);
}

// Rays through a reference voxel clear it in the octree; the distance field keeps it solid
// unless keep_reference_in_field is off.
TEST(OccupancyMapTest, RaysClearingAReferenceVoxelLeaveItSolidInTheField) {
  const Eigen::Vector3d wall_W(2.05, 0.05, 1.05);
  const Eigen::Isometry3d T_WS = Pose(Eigen::Vector3d(0.05, 0.05, 1.05), 0.0);
  const std::vector<Eigen::Vector3d> beyond_S = ToSensor({Eigen::Vector3d(4.05, 0.05, 1.05)}, T_WS);
  for (const bool keep : {true, false}) {
    OccupancyMapOptions options = SmallRoomOptions();
    options.keep_reference_in_field = keep;
    std::unique_ptr<OccupancyMap> map;
    ASSERT_TRUE(OccupancyMap::CreateFromPoints(options, {wall_W}, &map).ok());
    EXPECT_NEAR(map->Distance(wall_W, nullptr), 0.0, 1e-6);
    for (int i = 0; i < 10; ++i) map->InsertScan(beyond_S, T_WS, {});
    EXPECT_EQ(map->State(wall_W), VoxelState::kFree) << "keep " << keep;
    EXPECT_TRUE(map->InReference(wall_W));
    if (keep) {
      EXPECT_NEAR(map->Distance(wall_W, nullptr), 0.0, 1e-6);
      EXPECT_FALSE(map->CastRay(T_WS.translation(), Eigen::Vector3d(3.0, 0.05, 1.05)).hit);
    } else {
      EXPECT_GT(map->Distance(wall_W, nullptr), 0.5);
    }
  }
}

// Reference: the wall at x = 4. Scanned from (0, 0, 1): the wall and, in front of it, the
// face of an unforeseen box at x = 2 (y in [-0.4, 0.4], z in [0, 1.2]).
std::vector<Eigen::Vector3d> WallWithBoxFace() {
  std::vector<Eigen::Vector3d> scan_W;
  for (const Eigen::Vector3d& p : WallPoints(4.0)) {
    if (std::abs(p.y()) > 0.45 || p.z() > 1.25) scan_W.push_back(p);
  }
  for (double y = -0.4; y <= 0.4 + 1e-9; y += 0.04) {
    for (double z = 0.0; z <= 1.2 + 1e-9; z += 0.04) scan_W.emplace_back(2.0, y, z);
  }
  return scan_W;
}

TEST(OccupancyMapTest, NewObstacleShadowsTheUnknownSpaceBehindItUntilSeen) {
  auto map = MapWithReference(WallPoints(4.0));
  const Eigen::Isometry3d T_WS = Pose(Eigen::Vector3d(0.0, 0.0, 1.0), 0.0);
  const std::vector<Eigen::Vector3d> scan_W = WallWithBoxFace();
  ScanInsertSummary summary;
  for (int i = 0; i < 3; ++i) summary = map->InsertScan(ToSensor(scan_W, T_WS), T_WS, {});
  EXPECT_GT(summary.shadow_voxels, 0);
  EXPECT_EQ(summary.shadow_voxels, map->ShadowCount());
  // Behind the face, within the default 1 m: a shadow, occupied in the distance field only.
  const Eigen::Vector3d behind(2.55, 0.05, 0.65);  // A voxel centre.
  EXPECT_TRUE(map->InShadow(behind));
  EXPECT_EQ(map->State(behind), VoxelState::kUnknown);
  EXPECT_LT(map->Distance(behind, nullptr), 0.06);
  EXPECT_FALSE(map->CastRay(Eigen::Vector3d(2.55, 1.0, 0.6), behind).hit);
  // Beyond the depth, and in front of the face, there is none.
  EXPECT_FALSE(map->InShadow(Eigen::Vector3d(3.35, 0.0, 0.6)));
  EXPECT_FALSE(map->InShadow(Eigen::Vector3d(1.5, 0.0, 0.6)));
  EXPECT_GT(map->Distance(Eigen::Vector3d(3.55, 0.0, 0.6), nullptr), 0.2);

  // Looking across the space behind the face (from beside the box toward y = -1.5) observes
  // it: the shadows on those rays clear, in the octree's state and in the distance field.
  // Shadow voxel centres in the box's part that the side scan crosses.
  auto shadows_crossed = [&map]() {
    int n = 0;
    for (double x = 2.35; x < 2.8; x += 0.1)
      for (double z = 0.45; z < 0.8; z += 0.1) n += map->InShadow(Eigen::Vector3d(x, 0.05, z));
    return n;
  };
  const int shadows_before = shadows_crossed();
  EXPECT_GT(shadows_before, 10);
  const Eigen::Isometry3d T_side = Pose(Eigen::Vector3d(2.55, 1.5, 0.6), -kPi / 2.0);
  std::vector<Eigen::Vector3d> across_W;
  for (double x = 1.9; x <= 3.2 + 1e-9; x += 0.03) {
    for (double z = 0.0; z <= 1.2 + 1e-9; z += 0.03) across_W.emplace_back(x, -1.5, z);
  }
  for (int i = 0; i < 2; ++i) map->InsertScan(ToSensor(across_W, T_side), T_side, {});
  EXPECT_FALSE(map->InShadow(behind));
  EXPECT_EQ(map->State(behind), VoxelState::kFree);
  EXPECT_GT(map->Distance(behind, nullptr), 0.1);
  EXPECT_LT(shadows_crossed(), shadows_before / 2);
}

TEST(OccupancyMapTest, CastRayStopsAtAShadowOnlyWhenAsked) {
  auto map = MapWithReference(WallPoints(4.0));
  const Eigen::Isometry3d T_WS = Pose(Eigen::Vector3d(0.0, 0.0, 1.0), 0.0);
  for (int i = 0; i < 3; ++i) map->InsertScan(ToSensor(WallWithBoxFace(), T_WS), T_WS, {});
  // From beside the box, across the space behind its face (x = 2.55), to the wall behind it.
  const Eigen::Vector3d from(2.55, 1.5, 0.65);
  const Eigen::Vector3d to(2.55, -0.05, 0.65);
  EXPECT_FALSE(map->CastRay(from, to).hit);
  EXPECT_FALSE(map->CastRay(from, to, RayBlockers::kOccupied).hit);
  const RayHit hit = map->CastRay(from, to, RayBlockers::kOccupiedOrShadow);
  ASSERT_TRUE(hit.hit);
  EXPECT_TRUE(hit.shadow);
  EXPECT_FALSE(hit.in_reference);
  EXPECT_TRUE(map->InShadow(hit.p_W));
  EXPECT_LE(std::abs(hit.p_W.y()), 0.5);  // The first shadow voxel is behind the face's rim.
  // An occupied voxel before any shadow is reported as occupied, not as a shadow.
  const RayHit face = map->CastRay(Eigen::Vector3d(0.0, 0.0, 0.65), Eigen::Vector3d(3.9, 0.0, 0.65),
                                   RayBlockers::kOccupiedOrShadow);
  ASSERT_TRUE(face.hit);
  EXPECT_FALSE(face.shadow);
  EXPECT_NEAR(face.p_W.x(), 2.05, 1e-6);
}

TEST(OccupancyMapTest, ReferenceSurfacesCastNoShadowAndDepthZeroDisablesShadows) {
  // A scan of the reference wall alone leaves no shadow.
  auto map = MapWithReference(WallPoints(4.0));
  const Eigen::Isometry3d T_WS = Pose(Eigen::Vector3d(0.0, 0.0, 1.0), 0.0);
  const std::vector<Eigen::Vector3d> wall = WallPoints(4.0);
  for (int i = 0; i < 3; ++i) map->InsertScan(ToSensor(wall, T_WS), T_WS, {});
  EXPECT_EQ(map->ShadowCount(), 0);
  // With shadow_depth_m = 0 the box face casts none either.
  OccupancyMapOptions options = SmallRoomOptions();
  options.shadow_depth_m = 0.0;
  std::unique_ptr<OccupancyMap> plain;
  ASSERT_TRUE(OccupancyMap::CreateFromPoints(options, wall, &plain).ok());
  const std::vector<Eigen::Vector3d> scan_W = WallWithBoxFace();
  for (int i = 0; i < 3; ++i) plain->InsertScan(ToSensor(scan_W, T_WS), T_WS, {});
  EXPECT_EQ(plain->ShadowCount(), 0);
  EXPECT_FALSE(plain->InShadow(Eigen::Vector3d(2.55, 0.0, 0.6)));
  EXPECT_GT(plain->Distance(Eigen::Vector3d(2.55, 0.0, 0.6), nullptr), 0.3);
}

TEST(OccupancyMapTest, MatchesOctomapInsertPointCloudWithoutMarginOrDiscretization) {
  // With the free-space margin off and per-return tracing, the cached index-space traversal
  // must give exactly what OctoMap's own insertPointCloud gives.
  OccupancyMapOptions options = SmallRoomOptions();
  options.free_space_margin_m = 0.0;
  options.discretize_scan = false;
  options.max_range_m = 100.0;
  const Eigen::Vector3d seed(-2.55, -2.55, 0.05);
  std::unique_ptr<OccupancyMap> map;
  ASSERT_TRUE(OccupancyMap::CreateFromPoints(options, {seed}, &map).ok());
  octomap::OcTree tree(options.resolution_m);
  tree.setProbHit(options.prob_hit);
  tree.setProbMiss(options.prob_miss);
  tree.setClampingThresMin(options.clamping_min);
  tree.setClampingThresMax(options.clamping_max);
  tree.setOccupancyThres(options.occupancy_threshold);
  tree.setNodeValue(octomap::point3d(seed.x(), seed.y(), seed.z()),
                    octomap::logodds(options.clamping_max));

  std::mt19937 rng(7);
  std::uniform_real_distribution<double> uy(-2.5, 2.5), uz(0.0, 2.5), ux(1.0, 5.5);
  // Returns seen in every scan (so that voxels become occupied) and fresh ones.
  std::vector<Eigen::Vector3d> fixed_W;
  for (int i = 0; i < 1500; ++i) fixed_W.emplace_back(ux(rng), uy(rng), uz(rng));
  for (int scan = 0; scan < 4; ++scan) {
    const Eigen::Isometry3d T_WS =
        Pose(Eigen::Vector3d(-1.0 + 0.3 * scan, 0.2 * scan, 1.0 + 0.1 * scan), 0.2 * scan);
    std::vector<Eigen::Vector3d> points_W = fixed_W;
    for (int i = 0; i < 1500; ++i) points_W.emplace_back(ux(rng), uy(rng), uz(rng));
    map->InsertScan(ToSensor(points_W, T_WS), T_WS, {});
    octomap::Pointcloud cloud;
    for (const Eigen::Vector3d& p : points_W) cloud.push_back(p.x(), p.y(), p.z());
    const Eigen::Vector3d o = T_WS.translation();
    tree.insertPointCloud(cloud, octomap::point3d(o.x(), o.y(), o.z()));
  }
  int compared = 0;
  int mismatches = 0;
  int occupied = 0;
  for (double x = -2.95; x < 5.9; x += 0.1) {
    for (double y = -2.95; y < 2.95; y += 0.1) {
      for (double z = -0.45; z < 2.95; z += 0.1) {
        const octomap::OcTreeNode* node = tree.search(x, y, z);
        const VoxelState expected = node == nullptr             ? VoxelState::kUnknown
                                    : tree.isNodeOccupied(node) ? VoxelState::kOccupied
                                                                : VoxelState::kFree;
        ++compared;
        if (expected == VoxelState::kOccupied) ++occupied;
        if (map->State(Eigen::Vector3d(x, y, z)) != expected) ++mismatches;
      }
    }
  }
  EXPECT_GT(compared, 100000);
  EXPECT_GT(occupied, 500);
  EXPECT_EQ(mismatches, 0);
}

}  // namespace
}  // namespace vantage
