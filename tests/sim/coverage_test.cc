#include "core/sim/coverage.h"

#include <cmath>

#include <gtest/gtest.h>

#include "tests/sim/test_worlds.h"

namespace vantage {
namespace {

// A wall in the plane x = 3 facing -x, y in [-4, 4], z in [0.5, 1.5].
WorldDescription Wall() {
  WorldDescription d;
  d.open_sky = true;
  d.vertices_W = {{3, -4, 0.5}, {3, 4, 0.5}, {3, 4, 1.5}, {3, -4, 1.5}};
  d.triangles = {{0, 2, 1}, {0, 3, 2}};
  return d;
}

CoverageTargets AllTargets(const std::vector<CoverageSample>& samples) {
  CoverageTargets t;
  t.is_target.assign(samples.size(), 1);
  for (const auto& s : samples) t.side_n_W.push_back(s.n_W);
  t.target_count = static_cast<int>(samples.size());
  return t;
}

TEST(CoverageTest, SamplingSpacingAndNormals) {
  World world;
  ASSERT_TRUE(World::Build(Wall(), &world).ok());
  const auto samples = SampleReferenceSurface(world, 0.1);
  // 8 m x 1 m at 0.1 m: about 800 samples (two right triangles of 80 x 10 cells, halved).
  EXPECT_GT(samples.size(), 700u);
  EXPECT_LT(samples.size(), 900u);
  for (const auto& s : samples) {
    EXPECT_NEAR(s.p_W.x(), 3.0, 1e-12);
    EXPECT_NEAR(s.n_W.x(), -1.0, 1e-12);
  }
  // Every point of the wall is within 0.1 m of some sample.
  for (double y = -3.95; y < 4.0; y += 0.37) {
    for (double z = 0.55; z < 1.5; z += 0.13) {
      double best = 1e9;
      for (const auto& s : samples)
        best = std::min(best, (s.p_W - Eigen::Vector3d(3, y, z)).norm());
      EXPECT_LE(best, 0.1) << y << " " << z;
    }
  }
}

TEST(CoverageTest, VoxelFacesGiveDistinctSamples) {
  WorldDescription d;
  d.voxel_size_m = 0.1;
  d.voxel_centers_W = {{0.05, 0.05, 0.05}};
  World world;
  ASSERT_TRUE(World::Build(d, &world).ok());
  const auto samples = SampleReferenceSurface(world, 0.1);
  ASSERT_EQ(samples.size(), 12u);  // One centroid per triangle, two triangles per face.
  for (size_t i = 0; i < samples.size(); ++i) {
    for (size_t j = i + 1; j < samples.size(); ++j) {
      EXPECT_GT((samples[i].p_W - samples[j].p_W).norm(), 0.01);
    }
  }
}

TEST(CoverageTest, KnownPoseSeesExactlyTheExpectedSamplesWithOcclusion) {
  WorldDescription d = Wall();
  // An occluder: a thin pillar x in [1.4, 1.6], y in [0.2, 0.4], all heights.
  OrientedBox pillar;
  pillar.center_W = {1.5, 0.3, 1.0};
  pillar.size_m = {0.2, 0.2, 4.0};
  d.static_boxes.push_back(pillar);
  World world;
  ASSERT_TRUE(World::Build(d, &world).ok());
  const auto samples = SampleReferenceSurface(world, 0.1);
  const CoverageTargets targets = AllTargets(samples);
  CameraModel camera;  // 85 x 70 deg, 0.3 .. 4 m, 75 deg incidence.
  const CameraFrame frame{0.0, {0.0, 0.0, 1.0}, 0.0};
  const CoverageResult r = EvaluateCoverage(world, samples, targets, {frame}, camera, {});
  EXPECT_EQ(r.excluded_samples, 0);
  // Expected, worked out by hand for a camera at (0, 0, 1) looking along +x at the plane x = 3:
  //  - range <= 4 m:        y^2 + (z - 1)^2 <= 7
  //  - horizontal FoV:      |y| <= 3 tan(42.5 deg) = 2.749
  //  - vertical FoV:        |z - 1| <= 3 tan(35 deg) = 2.1 (always here)
  //  - incidence <= 75 deg: cos = 3 / range >= 0.75 (always here)
  //  - the pillar hides y in [0.2 * 3 / 1.6, 0.4 * 3 / 1.4] = [0.375, 0.857].
  int expected = 0, checked = 0;
  for (size_t i = 0; i < samples.size(); ++i) {
    const double y = samples[i].p_W.y(), z = samples[i].p_W.z();
    const double range_margin = 7.0 - (y * y + (z - 1) * (z - 1));
    const double fov_margin = 3.0 * std::tan(0.5 * camera.horizontal_fov_rad) - std::abs(y);
    const double occ_margin = std::min(std::abs(y - 0.375), std::abs(y - 0.6 / 0.7));
    if (std::abs(range_margin) < 1e-6 || std::abs(fov_margin) < 1e-6 || occ_margin < 1e-6) {
      continue;  // Exactly on a boundary: either answer is right.
    }
    const bool visible = range_margin > 0 && fov_margin > 0 && !(y > 0.375 && y < 0.6 / 0.7);
    expected += visible;
    ++checked;
    EXPECT_EQ(r.state[i] == SampleState::kCovered, visible) << "sample at y=" << y << " z=" << z;
  }
  EXPECT_GT(checked, static_cast<int>(samples.size()) - 5);
  EXPECT_GT(expected, 300);
  EXPECT_NEAR(r.coverage, static_cast<double>(r.covered_samples) / samples.size(), 1e-12);
  EXPECT_EQ(r.target_samples, static_cast<int>(samples.size()));
}

TEST(CoverageTest, MovingObstacleOccludesOnlyAtItsFrameTime) {
  WorldDescription d = Wall();
  MovingBox person;
  person.size_m = {0.5, 8.0, 3.0};  // A screen that hides the whole wall when in front of it.
  person.speed_mps = 1.0;
  person.waypoints_W = {{1.5, 0.0, 0.0}, {1.5, 20.0, 0.0}};
  d.moving_boxes.push_back(person);
  World world;
  ASSERT_TRUE(World::Build(d, &world).ok());
  const auto samples = SampleReferenceSurface(world, 0.1);
  const CoverageTargets targets = AllTargets(samples);
  CameraModel camera;
  const CoverageResult blocked =
      EvaluateCoverage(world, samples, targets, {{0.0, {0.0, 0.0, 1.0}, 0.0}}, camera, {});
  EXPECT_EQ(blocked.covered_samples, 0);
  // At t = 15 s the screen is at y = 15, out of the way.
  const CoverageResult open =
      EvaluateCoverage(world, samples, targets, {{15.0, {0.0, 0.0, 1.0}, 0.0}}, camera, {});
  EXPECT_GT(open.covered_samples, 300);
}

TEST(CoverageTest, ResultDoesNotDependOnTheThreadCount) {
  // A walker passing in front of the wall while the camera sweeps along it: the frames split
  // between threads see different parts, and the union is the same at any thread count.
  WorldDescription d = Wall();
  MovingBox person;
  person.size_m = {0.5, 0.6, 1.8};
  person.speed_mps = 0.8;
  person.waypoints_W = {{1.8, -4.0, 0.0}, {1.8, 4.0, 0.0}};
  d.moving_boxes.push_back(person);
  World world;
  ASSERT_TRUE(World::Build(d, &world).ok());
  const auto samples = SampleReferenceSurface(world, 0.1);
  const CoverageTargets targets = AllTargets(samples);
  std::vector<CameraFrame> frames;
  for (int k = 0; k < 100; ++k) {
    const double t = 0.2 * k;
    frames.push_back(
        {t, {0.5, -4.0 + 0.03 * k, 0.8 + 0.3 * std::sin(0.1 * k)}, 0.4 * std::sin(0.07 * k)});
  }
  CameraModel camera;
  CoverageOptions options;
  options.threads = 1;
  const CoverageResult one = EvaluateCoverage(world, samples, targets, frames, camera, options);
  EXPECT_GT(one.covered_samples, 100);
  EXPECT_LT(one.covered_samples, static_cast<int>(samples.size()));
  EXPECT_GT(one.zbuffer_covered_samples, 100);
  for (int threads : {2, 3, 7}) {
    options.threads = threads;
    const CoverageResult r = EvaluateCoverage(world, samples, targets, frames, camera, options);
    EXPECT_EQ(r.state, one.state) << threads << " threads";
    EXPECT_EQ(r.covered_samples, one.covered_samples) << threads << " threads";
    EXPECT_EQ(r.zbuffer_covered_samples, one.zbuffer_covered_samples) << threads << " threads";
    EXPECT_EQ(r.coverage, one.coverage) << threads << " threads";
  }
  options.threads = 0;
  EXPECT_NE(options.Validate().message().find("threads"), std::string::npos);
}

TEST(CoverageTest, SamplesFlushBehindABoxAreExcluded) {
  WorldDescription d = Wall();
  OrientedBox cabinet;  // Touches the wall: y in [-1, 1], x in [2.2, 3.0].
  cabinet.center_W = {2.6, 0.0, 0.75};
  cabinet.size_m = {0.8, 2.0, 1.5};
  d.static_boxes.push_back(cabinet);
  World world;
  ASSERT_TRUE(World::Build(d, &world).ok());
  const auto samples = SampleReferenceSurface(world, 0.1);
  const CoverageResult r =
      EvaluateCoverage(world, samples, AllTargets(samples), {}, CameraModel(), {});
  int expected = 0;
  for (const auto& s : samples) expected += std::abs(s.p_W.y()) <= 1.1 && s.p_W.z() <= 1.6;
  EXPECT_EQ(r.excluded_samples, expected);
  EXPECT_EQ(r.covered_samples, 0);
  EXPECT_EQ(r.coverage, 0.0);
  for (size_t i = 0; i < samples.size(); ++i) {
    EXPECT_EQ(r.state[i] == SampleState::kExcluded, std::abs(samples[i].p_W.y()) <= 1.1);
  }
}

TEST(CoverageTest, TargetsAreTheFacesSeenFromReachableSpace) {
  World world;
  ASSERT_TRUE(World::Build(testing::Room(), &world).ok());
  const auto samples = SampleReferenceSurface(world, 0.1);
  CoverageOptions options;
  const CoverageTargets t =
      FindCoverageTargets(world, samples, {5.0, 3.0, 1.0}, CameraModel(), options);
  ASSERT_TRUE(t.start_free);
  EXPECT_GT(t.reachable_voxels, 1000);
  int inner_count = 0, inner_targets = 0, outer_targets = 0, hidden = 0, hidden_targets = 0;
  for (size_t i = 0; i < samples.size(); ++i) {
    const Eigen::Vector3d& p = samples[i].p_W;
    const bool on_y_plane = std::abs(p.y()) < 1e-9 || std::abs(p.y() - 6.0) < 1e-9;
    const bool on_x_plane = std::abs(p.x()) < 1e-9 || std::abs(p.x() - 10.0) < 1e-9;
    const bool mid_height = p.z() > 0.05 && p.z() < 2.95;
    // Inner faces: the room side of each wall.
    const bool inner = mid_height && ((on_y_plane && p.x() > 0.05 && p.x() < 9.95) ||
                                      (on_x_plane && p.y() > 0.05 && p.y() < 5.95));
    // Faces hidden inside the overlapping corner of the neighbouring wall.
    const bool is_hidden = (on_y_plane && (p.x() < -0.01 || p.x() > 10.01)) ||
                           (on_x_plane && (p.y() < -0.01 || p.y() > 6.01));
    const bool outer = p.x() < -0.19 || p.x() > 10.19 || p.y() < -0.19 || p.y() > 6.19;
    if (inner) {
      ++inner_count;
      inner_targets += t.is_target[i];
      // The target side faces into the room.
      const Eigen::Vector3d to_room = Eigen::Vector3d(5.0, 3.0, p.z()) - p;
      if (t.is_target[i]) {
        EXPECT_GT(t.side_n_W[i].dot(to_room), 0.0);
      }
    }
    if (outer) outer_targets += t.is_target[i];
    if (is_hidden) {
      ++hidden;
      hidden_targets += t.is_target[i];
    }
  }
  EXPECT_GT(hidden, 100);
  EXPECT_GT(inner_count, 8000);  // 96 m^2 of inner faces at 100 samples per m^2.
  EXPECT_EQ(inner_targets, inner_count);
  EXPECT_EQ(outer_targets, 0);
  EXPECT_EQ(hidden_targets, 0);
  // The wall tops touch the ceiling: not targets either.
  for (size_t i = 0; i < samples.size(); ++i) {
    if (samples[i].p_W.z() > 2.999) {
      EXPECT_FALSE(t.is_target[i]);
    }
  }
}

// A mission planned for walls only: a table top and its legs' faces in the room; the top is
// seen from the reachable space but is not of the mission's surface type.
TEST(CoverageTest, OnlyTheMissionsSurfaceTypeCountsWhenGiven) {
  WorldDescription d = testing::Room();
  testing::AddBoxMesh({4.0, 2.0, 0.0}, {6.0, 4.0, 0.8}, &d);  // A low block: sides and a top.
  World world;
  ASSERT_TRUE(World::Build(d, &world).ok());
  const auto samples = SampleReferenceSurface(world, 0.1);
  CoverageOptions all;
  CoverageOptions walls = all;
  walls.max_abs_normal_z = std::sin(0.5235987755982988);
  const Eigen::Vector3d start(2.0, 1.0, 1.5);
  const CoverageTargets t_all = FindCoverageTargets(world, samples, start, CameraModel(), all);
  const CoverageTargets t_walls = FindCoverageTargets(world, samples, start, CameraModel(), walls);
  int top_all = 0, top_walls = 0, side_all = 0, side_walls = 0;
  for (size_t i = 0; i < samples.size(); ++i) {
    const Eigen::Vector3d& p = samples[i].p_W;
    const bool on_block = p.x() >= 3.99 && p.x() <= 6.01 && p.y() >= 1.99 && p.y() <= 4.01;
    if (!on_block) {
      EXPECT_EQ(t_all.is_target[i], t_walls.is_target[i]) << "walls of the room are unchanged";
      continue;
    }
    if (std::abs(p.z() - 0.8) < 1e-9) {
      top_all += t_all.is_target[i];
      top_walls += t_walls.is_target[i];
    } else {
      side_all += t_all.is_target[i];
      side_walls += t_walls.is_target[i];
    }
  }
  EXPECT_GT(top_all, 300);  // 4 m^2 of top, seen from above.
  EXPECT_EQ(top_walls, 0);
  EXPECT_GT(side_walls, 500);
  EXPECT_EQ(side_walls, side_all);
  EXPECT_GT(t_walls.other_surface_samples, top_all);
  CoverageOptions bad;
  bad.max_abs_normal_z = 1.5;
  EXPECT_NE(bad.Validate().message().find("max_abs_normal_z"), std::string::npos);
}

TEST(CoverageTest, ZBufferMetricHidesSamplesBehindNearerSamples) {
  // A near panel at x = 2 (|y| <= 0.5) in front of the wall at x = 3.
  WorldDescription d = Wall();
  d.vertices_W.insert(d.vertices_W.end(),
                      {{2, -0.5, 0.5}, {2, 0.5, 0.5}, {2, 0.5, 1.5}, {2, -0.5, 1.5}});
  d.triangles.push_back({4, 6, 5});
  d.triangles.push_back({4, 7, 6});
  World world;
  ASSERT_TRUE(World::Build(d, &world).ok());
  const auto samples = SampleReferenceSurface(world, 0.1);
  const CoverageTargets targets = AllTargets(samples);
  const CoverageResult r =
      EvaluateCoverage(world, samples, targets, {{0.0, {0.0, 0.0, 1.0}, 0.0}}, CameraModel(), {});
  // Both metrics agree that the far wall behind the panel is hidden, so each is below 1 and the
  // panel's own samples count. The z-buffer has no incidence limit, so it is not below the
  // ray-cast coverage here.
  EXPECT_GT(r.zbuffer_covered_samples, 0);
  EXPECT_LT(r.zbuffer_coverage, 1.0);
  EXPECT_GE(r.zbuffer_covered_samples + 40, r.covered_samples);
  int far_behind_panel = 0;
  for (size_t i = 0; i < samples.size(); ++i) {
    const auto& p = samples[i].p_W;
    if (p.x() > 2.5 && std::abs(p.y()) < 0.6 && std::abs(p.z() - 1.0) < 0.3) {
      ++far_behind_panel;
      EXPECT_NE(r.state[i], SampleState::kCovered);
    }
  }
  EXPECT_GT(far_behind_panel, 10);
}

}  // namespace
}  // namespace vantage
