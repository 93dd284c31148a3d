#include "core/flight/view_angle_planner.h"

#include <cmath>
#include <memory>
#include <vector>

#include <gtest/gtest.h>

#include "core/common/angles.h"
#include "core/flight/occupancy_map.h"
#include "core/geometry/camera_view.h"

namespace vantage {
namespace {

constexpr double kHalf = 4.0;  // The room spans [-4, 4] x [-4, 4] x [0, 3] m.

// Inner faces of the four walls, sampled every 0.1 m, normals pointing into the room.
std::vector<SurfaceSample> RoomSamples() {
  std::vector<SurfaceSample> samples;
  for (double s = -kHalf + 0.05; s < kHalf; s += 0.1) {
    for (double z = 0.05; z < 3.0; z += 0.1) {
      samples.push_back({Eigen::Vector3d(kHalf, s, z), -Eigen::Vector3d::UnitX()});
      samples.push_back({Eigen::Vector3d(-kHalf, s, z), Eigen::Vector3d::UnitX()});
      samples.push_back({Eigen::Vector3d(s, kHalf, z), -Eigen::Vector3d::UnitY()});
      samples.push_back({Eigen::Vector3d(s, -kHalf, z), Eigen::Vector3d::UnitY()});
    }
  }
  return samples;
}

// The reference walls: one voxel layer just behind each sampled face.
std::vector<Eigen::Vector3d> RoomReference() {
  std::vector<Eigen::Vector3d> points;
  for (const SurfaceSample& s : RoomSamples()) points.push_back(s.p_W - 0.05 * s.n_W);
  return points;
}

std::unique_ptr<OccupancyMap> RoomMap() {
  OccupancyMapOptions options;
  std::unique_ptr<OccupancyMap> map;
  const Status status = OccupancyMap::CreateFromPoints(options, RoomReference(), &map);
  EXPECT_TRUE(status.ok()) << status.ToString();
  return map;
}

// Scans the face y = y_m, x in [x0, x1], z in [z0, z1] (a 4 cm grid) twice from sensor_W,
// so that its voxels become occupied.
void ScanFaceFrom(OccupancyMap* map, const Eigen::Vector3d& sensor_W, double x0, double x1,
                  double y_m, double z0, double z1) {
  std::vector<Eigen::Vector3d> points_S;
  for (double x = x0; x <= x1 + 1e-9; x += 0.04) {
    for (double z = z0; z <= z1 + 1e-9; z += 0.04) {
      points_S.push_back(Eigen::Vector3d(x, y_m, z) - sensor_W);
    }
  }
  Eigen::Isometry3d T_WS = Eigen::Isometry3d::Identity();
  T_WS.translation() = sensor_W;
  for (int i = 0; i < 2; ++i) map->InsertScan(points_S, T_WS, {});
}

// The same from the room centre.
void ScanFace(OccupancyMap* map, double x0, double x1, double y_m, double z0, double z1) {
  ScanFaceFrom(map, Eigen::Vector3d(0.0, 0.0, 1.5), x0, x1, y_m, z0, z1);
}

// The front face (y = 2) of an unforeseen box x in [-0.5, 0.5], z in [0.5, 2.5].
void AddUnforeseenBox(OccupancyMap* map) { ScanFace(map, -0.5, 0.5, 2.0, 0.5, 2.5); }

Viewpoint MakeViewpoint(int id, const Eigen::Vector3d& p_W, double yaw_rad) {
  Viewpoint v;
  v.id = ViewpointId(id);
  v.p_W = p_W;
  v.yaw_rad = yaw_rad;
  return v;
}

double AngleBetween(double a, double b) { return std::abs(WrapAngle(a - b)); }

TEST(ViewAnglePlannerOptionsTest, DefaultsAreValidAndValidateNamesField) {
  ViewAnglePlannerOptions options;
  EXPECT_TRUE(options.Validate().ok());
  EXPECT_EQ(options.num_yaws, 72);
  options.scanned_fraction = 0.0;
  const Status status = options.Validate();
  EXPECT_FALSE(status.ok());
  EXPECT_NE(status.message().find("scanned_fraction"), std::string::npos);
  options = ViewAnglePlannerOptions();
  options.switch_gain = -0.1;
  EXPECT_NE(options.Validate().message().find("switch_gain"), std::string::npos);
  options = ViewAnglePlannerOptions();
  options.pending_weight = std::nan("");
  EXPECT_NE(options.Validate().message().find("pending_weight"), std::string::npos);
}

TEST(ViewAnglePlannerTest, RejectsZeroNormal) {
  const ViewAnglePlanner planner(ViewAnglePlannerOptions(), CameraModel(),
                                 {{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()}});
  EXPECT_EQ(planner.status().code(), StatusCode::kInvalidArgument);
}

TEST(ViewAnglePlannerTest, BucketsSamplesIntoCells) {
  const ViewAnglePlanner planner(ViewAnglePlannerOptions(), CameraModel(), RoomSamples());
  ASSERT_TRUE(planner.status().ok());
  EXPECT_EQ(planner.sample_count(), static_cast<int>(RoomSamples().size()));
  // Each wall is 8 m x 3 m: 16 x 6 cells of 0.5 m.
  EXPECT_EQ(planner.cell_count(), 4 * 16 * 6);
  EXPECT_DOUBLE_EQ(planner.CellWeightAt(Eigen::Vector3d(kHalf, 0.1, 1.0)), 1.0);
  EXPECT_DOUBLE_EQ(planner.CellWeightAt(Eigen::Vector3d(0.0, 0.0, 1.0)), 0.0);
}

TEST(ViewAnglePlannerTest, ClearViewpointIsNotBlocked) {
  auto map = RoomMap();
  ViewAnglePlanner planner(ViewAnglePlannerOptions(), CameraModel(), RoomSamples());
  const auto blocked = planner.UpdateBlockedViewpoints(
      *map, {MakeViewpoint(0, Eigen::Vector3d(0.0, 1.2, 1.5), kPi / 2)});
  EXPECT_TRUE(blocked.empty());
  EXPECT_EQ(planner.occluded_cell_count(), 0);
}

TEST(ViewAnglePlannerTest, ViewpointBehindNewBoxHasItsLineOfSightCut) {
  auto map = RoomMap();
  AddUnforeseenBox(map.get());
  ASSERT_GT(map->NewOccupiedCount(), 0);
  ViewAnglePlanner planner(ViewAnglePlannerOptions(), CameraModel(), RoomSamples());
  // Looks at the +y wall through the box; the -x viewpoint is unaffected.
  const auto blocked = planner.UpdateBlockedViewpoints(
      *map, {MakeViewpoint(3, Eigen::Vector3d(0.0, 1.2, 1.5), kPi / 2),
             MakeViewpoint(4, Eigen::Vector3d(-2.0, -2.0, 1.5), kPi)});
  ASSERT_EQ(blocked.size(), 1u);
  EXPECT_EQ(blocked[0].id, ViewpointId(3));
  EXPECT_EQ(blocked[0].reason, BlockReason::kLineOfSightCut);
  EXPECT_GT(blocked[0].occluded_cells, 0);
  EXPECT_LE(blocked[0].occluded_cells, blocked[0].nominal_cells);
  // The cells straight behind the box are occluded and weigh more; the side walls do not.
  EXPECT_DOUBLE_EQ(planner.CellWeightAt(Eigen::Vector3d(0.1, kHalf, 1.5)), 4.0);
  EXPECT_DOUBLE_EQ(planner.CellWeightAt(Eigen::Vector3d(-kHalf, -2.0, 1.5)), 1.0);
}

TEST(ViewAnglePlannerTest, NewVoxelsHuggingTheReferenceDoNotCutTheLineOfSight) {
  // The room with a 2 m wide reference pillar in front of the +y wall (y in [1.8, 2.2]).
  std::vector<Eigen::Vector3d> points = RoomReference();
  for (double x = -1.0; x <= 1.0 + 1e-9; x += 0.05) {
    for (double y = 1.8; y <= 2.2 + 1e-9; y += 0.05) {
      for (double z = 0.05; z < 3.0; z += 0.05) points.push_back(Eigen::Vector3d(x, y, z));
    }
  }
  std::unique_ptr<OccupancyMap> map;
  ASSERT_TRUE(OccupancyMap::CreateFromPoints(OccupancyMapOptions(), points, &map).ok());
  // The LiDAR sees the pillar's face one voxel nearer than the reference has it.
  ScanFace(map.get(), -1.0, 1.0, 1.68, 0.2, 2.8);
  ASSERT_GT(map->NewOccupiedCount(), 0);
  const Viewpoint facing_pillar = MakeViewpoint(5, Eigen::Vector3d(0.0, 0.3, 1.5), kPi / 2);
  ViewAnglePlanner planner(ViewAnglePlannerOptions(), CameraModel(), RoomSamples());
  EXPECT_TRUE(planner.UpdateBlockedViewpoints(*map, {facing_pillar}).empty());
  EXPECT_EQ(planner.occluded_cell_count(), 0);
  // Without the tolerance the same voxels count as an unforeseen occluder.
  ViewAnglePlannerOptions strict;
  strict.reference_tolerance_m = 0.0;
  ViewAnglePlanner strict_planner(strict, CameraModel(), RoomSamples());
  const auto blocked = strict_planner.UpdateBlockedViewpoints(*map, {facing_pillar});
  ASSERT_EQ(blocked.size(), 1u);
  EXPECT_EQ(blocked[0].reason, BlockReason::kLineOfSightCut);
}

TEST(ViewAnglePlannerTest, ViewpointInsideNewObstacleIsBlocked) {
  auto map = RoomMap();
  AddUnforeseenBox(map.get());
  ViewAnglePlanner planner(ViewAnglePlannerOptions(), CameraModel(), RoomSamples());
  const auto blocked = planner.UpdateBlockedViewpoints(
      *map, {MakeViewpoint(5, Eigen::Vector3d(0.0, 2.2, 1.5), kPi / 2)});
  ASSERT_EQ(blocked.size(), 1u);
  EXPECT_EQ(blocked[0].reason, BlockReason::kInsideObstacle);
  // Every cell it was meant to see is occluded.
  EXPECT_EQ(blocked[0].occluded_cells, blocked[0].nominal_cells);
  EXPECT_GT(blocked[0].nominal_cells, 10);
}

TEST(ViewAnglePlannerTest, PicksTheYawThatFacesTheOccludedPatch) {
  auto map = RoomMap();
  AddUnforeseenBox(map.get());
  ViewAnglePlanner planner(ViewAnglePlannerOptions(), CameraModel(), RoomSamples());
  // In the corner region, 1.8 m from both the -x wall and the +y wall; nominally facing -x.
  const Eigen::Vector3d p_r(-2.2, 2.2, 1.5);
  const double nominal_yaw = kPi;

  // Before anything is occluded the scene is symmetric about the room diagonal, and of the
  // two best (oblique) yaws the one nearer the nominal yaw is taken.
  const ViewAngleSummary before = planner.SelectYaw(*map, p_r, nominal_yaw);
  ASSERT_TRUE(before.status.ok()) << before.status.ToString();
  EXPECT_EQ(before.candidate_scores.size(), 72u);
  EXPECT_LT(AngleBetween(before.yaw_rad, nominal_yaw), kPi / 4);

  const auto blocked = planner.UpdateBlockedViewpoints(
      *map, {MakeViewpoint(3, Eigen::Vector3d(0.0, 1.2, 1.5), kPi / 2)});
  ASSERT_EQ(blocked.size(), 1u);
  const ViewAngleSummary after = planner.SelectYaw(*map, p_r, nominal_yaw);
  ASSERT_TRUE(after.status.ok());
  // The occluded patch is on the +y wall around x in [-1.7, 1.7]: from p_r it lies between
  // yaw 20 deg and 90 deg.
  EXPECT_GT(after.yaw_rad, 0.2);
  EXPECT_LT(after.yaw_rad, kPi / 2 + 0.1);
  EXPECT_GT(after.score, after.nominal_score);
  EXPECT_GT(after.occluded_cells, 0);
  EXPECT_GT(after.rays_cast, 0);
  EXPECT_LE(after.visible_cells, after.rays_cast);
  // The chosen yaw's score is the largest candidate score.
  for (double s : after.candidate_scores) EXPECT_LE(s, after.score + 1e-9);
}

TEST(ViewAnglePlannerTest, ScannedSurfaceWeighsLessAndTurnsTheCameraAway) {
  auto map = RoomMap();
  ViewAnglePlanner planner(ViewAnglePlannerOptions(), CameraModel(), RoomSamples());
  const Eigen::Vector3d p_r(-2.2, 2.2, 1.5);
  const int newly = planner.MarkScanned(*map, p_r, kPi);
  EXPECT_GT(newly, 100);
  EXPECT_EQ(planner.scanned_sample_count(), newly);
  // Scanning the same view again adds nothing.
  EXPECT_EQ(planner.MarkScanned(*map, p_r, kPi), 0);
  EXPECT_DOUBLE_EQ(planner.CellWeightAt(Eigen::Vector3d(-kHalf, 2.2, 1.5)), 0.1);
  // The -x wall is done, so the camera turns to the +y wall.
  const ViewAngleSummary summary = planner.SelectYaw(*map, p_r, kPi);
  ASSERT_TRUE(summary.status.ok());
  EXPECT_LT(AngleBetween(summary.yaw_rad, kPi / 2), kPi / 4);
  EXPECT_GT(summary.scanned_cells, 0);
}

TEST(ViewAnglePlannerTest, SurfaceAViewpointStillToComeSeesDoesNotPullTheCameraAway) {
  auto map = RoomMap();
  ViewAnglePlanner planner(ViewAnglePlannerOptions(), CameraModel(), RoomSamples());
  const Eigen::Vector3d p_r(-2.2, 2.2, 1.5);
  // The -x wall is done from here; without other viewpoints the camera turns to the +y wall
  // (ScannedSurfaceWeighsLessAndTurnsTheCameraAway).
  planner.MarkScanned(*map, p_r, kPi);
  // A viewpoint still to come faces the +y wall from nearby: that wall is counted on.
  planner.RegisterViewpoints(*map, {MakeViewpoint(1, p_r, kPi),
                                    MakeViewpoint(2, Eigen::Vector3d(-1.5, 1.8, 1.5), kPi / 2)});
  EXPECT_GT(planner.pending_cell_count(), 0);
  EXPECT_DOUBLE_EQ(planner.CellWeightAt(Eigen::Vector3d(-1.5, kHalf, 1.5)), 0.1);
  const ViewAngleSummary counted_on = planner.SelectYaw(*map, p_r, kPi, ViewpointId(1));
  ASSERT_TRUE(counted_on.status.ok()) << counted_on.status.ToString();
  // The -x wall is scanned and the +y wall is counted on: the camera looks elsewhere (the
  // surface nobody is counted on for), not at the +y wall.
  EXPECT_GT(AngleBetween(counted_on.yaw_rad, kPi / 2), kPi / 4) << counted_on.yaw_rad;
  // The viewpoint's own cells are not pending for itself: its nominal view scores as
  // unobserved surface.
  planner.MarkViewpointDone(ViewpointId(2));
  EXPECT_DOUBLE_EQ(planner.CellWeightAt(Eigen::Vector3d(-1.5, kHalf, 1.5)), 1.0);
  // A fresh planner: viewpoint 1 faces -x; viewpoint 2 will do the +y wall. The incumbent
  // (nominal) yaw is kept although the +y wall alone would score as much without viewpoint 2.
  ViewAnglePlanner fresh(ViewAnglePlannerOptions(), CameraModel(), RoomSamples());
  fresh.RegisterViewpoints(*map, {MakeViewpoint(1, p_r, kPi),
                                  MakeViewpoint(2, Eigen::Vector3d(-1.5, 1.8, 1.5), kPi / 2)});
  const ViewAngleSummary own = fresh.SelectYaw(*map, p_r, kPi, ViewpointId(1));
  ASSERT_TRUE(own.status.ok());
  EXPECT_LT(AngleBetween(own.yaw_rad, kPi), kPi / 4) << own.yaw_rad;
  EXPECT_GT(own.nominal_score, 0.0);
}

TEST(ViewAnglePlannerTest, ABlockedViewpointIsNoLongerCountedOn) {
  auto map = RoomMap();
  ViewAnglePlanner planner(ViewAnglePlannerOptions(), CameraModel(), RoomSamples());
  const Viewpoint behind_box = MakeViewpoint(3, Eigen::Vector3d(0.0, 1.2, 1.5), kPi / 2);
  planner.RegisterViewpoints(*map, {behind_box});
  const Eigen::Vector3d patch(0.1, kHalf, 1.5);
  ASSERT_DOUBLE_EQ(planner.CellWeightAt(patch), 0.1);  // Pending: viewpoint 3 will see it.
  AddUnforeseenBox(map.get());
  ASSERT_EQ(planner.UpdateBlockedViewpoints(*map, {behind_box}).size(), 1u);
  // Viewpoint 3 cannot see the patch any more: it is occluded, worth 4, not pending.
  EXPECT_DOUBLE_EQ(planner.CellWeightAt(patch), 4.0);
  EXPECT_EQ(planner.pending_cell_count(), 0);
}

TEST(ViewAnglePlannerTest, TheIncumbentYawStandsUnlessBeatenByTheSwitchGain) {
  auto map = RoomMap();
  AddUnforeseenBox(map.get());
  ViewAnglePlanner planner(ViewAnglePlannerOptions(), CameraModel(), RoomSamples());
  planner.UpdateBlockedViewpoints(*map,
                                  {MakeViewpoint(3, Eigen::Vector3d(0.0, 1.2, 1.5), kPi / 2)});
  const Eigen::Vector3d p_r(-2.2, 2.2, 1.5);
  const ViewAngleSummary first = planner.SelectYaw(*map, p_r, kPi);
  ASSERT_TRUE(first.status.ok());
  ASSERT_GT(AngleBetween(first.yaw_rad, kPi), 0.1);
  // A yaw that scores less than the best, but within the switch gain: as the incumbent it
  // stands.
  double near_best = std::nan("");
  for (int k = 0; k < 72; ++k) {
    const double score = first.candidate_scores[k];
    if (score < first.score - 1e-9 && 1.1 * score > first.score + 1e-9) {
      near_best = WrapAngle(2.0 * kPi * k / 72.0);
      break;
    }
  }
  ASSERT_TRUE(std::isfinite(near_best));
  const ViewAngleSummary again = planner.SelectYaw(*map, p_r, kPi, ViewpointId(), near_best);
  ASSERT_TRUE(again.status.ok());
  ASSERT_GT(again.incumbent_score * 1.1, first.score);
  EXPECT_NEAR(AngleBetween(again.yaw_rad, near_best), 0.0, 1e-9);
  EXPECT_DOUBLE_EQ(again.score, again.incumbent_score);
  // Without hysteresis the best candidate wins again.
  ViewAnglePlannerOptions no_hysteresis;
  no_hysteresis.switch_gain = 0.0;
  no_hysteresis.min_switch_gain = 0.0;
  ViewAnglePlanner eager(no_hysteresis, CameraModel(), RoomSamples());
  eager.UpdateBlockedViewpoints(*map, {MakeViewpoint(3, Eigen::Vector3d(0.0, 1.2, 1.5), kPi / 2)});
  const ViewAngleSummary switched = eager.SelectYaw(*map, p_r, kPi, ViewpointId(), near_best);
  if (switched.score > switched.incumbent_score + 1e-9) {
    EXPECT_NEAR(AngleBetween(switched.yaw_rad, first.yaw_rad), 0.0, 1e-9);
  }
  // An incumbent facing the bare -x wall is beaten by far.
  const ViewAngleSummary away = planner.SelectYaw(*map, p_r, kPi, ViewpointId(), -kPi / 2);
  EXPECT_NEAR(AngleBetween(away.yaw_rad, first.yaw_rad), 0.0, 1e-9);
}

TEST(ViewAnglePlannerTest, ScanningRecoversOccludedCells) {
  auto map = RoomMap();
  AddUnforeseenBox(map.get());
  ViewAnglePlanner planner(ViewAnglePlannerOptions(), CameraModel(), RoomSamples());
  planner.UpdateBlockedViewpoints(*map,
                                  {MakeViewpoint(3, Eigen::Vector3d(0.0, 1.2, 1.5), kPi / 2)});
  const Eigen::Vector3d patch(0.1, kHalf, 1.5);
  ASSERT_DOUBLE_EQ(planner.CellWeightAt(patch), 4.0);
  // Seen from between the box and the wall (where the LiDAR has looked too, clearing the
  // shadow behind the box), the patch is scanned and stops attracting.
  const Eigen::Vector3d between(0.0, 2.8, 1.5);
  ScanFaceFrom(map.get(), between, -1.0, 1.0, kHalf + 0.02, 0.5, 2.5);
  planner.MarkScanned(*map, between, kPi / 2);
  EXPECT_DOUBLE_EQ(planner.CellWeightAt(patch), 0.1);
}

TEST(ViewAnglePlannerTest, TheWallBehindABoxIsNotScannedThroughItsShadow) {
  // A box 1 m in front of the +y wall: the LiDAR saw its front face (y = 3) only, so the
  // space between it and the wall is a shadow. From (2, 2), beside the box, the rays to the
  // wall behind it pass beside the face and through that shadow.
  auto map = RoomMap();
  ScanFace(map.get(), -0.5, 0.5, 3.0, 0.5, 2.5);
  ASSERT_TRUE(map->InShadow(Eigen::Vector3d(0.05, 3.55, 1.55)));
  const Eigen::Vector3d p(2.0, 2.0, 1.5);
  const double yaw = 3.0 * kPi / 4.0;
  const Eigen::Vector3d behind(0.1, kHalf, 1.6);  // A cell of the wall behind the box.
  const Eigen::Vector3d beside(1.1, kHalf, 1.6);  // A cell of the wall in plain sight.
  ViewAnglePlannerOptions through_options;
  through_options.shadows_occlude = false;
  ViewAnglePlanner through(through_options, CameraModel(), RoomSamples());
  ViewAnglePlanner careful(ViewAnglePlannerOptions(), CameraModel(), RoomSamples());
  ASSERT_TRUE(careful.status().ok());
  const int seen_through = through.MarkScanned(*map, p, yaw);
  const int seen_careful = careful.MarkScanned(*map, p, yaw);
  EXPECT_GT(seen_careful, 0);
  EXPECT_LT(seen_careful, seen_through);
  // Looking through the shadow, the wall behind the box would count as scanned; it is not.
  EXPECT_DOUBLE_EQ(through.CellWeightAt(behind), 0.1);
  EXPECT_DOUBLE_EQ(careful.CellWeightAt(behind), 1.0);
  // The wall in plain sight is scanned either way.
  EXPECT_DOUBLE_EQ(through.CellWeightAt(beside), 0.1);
  EXPECT_DOUBLE_EQ(careful.CellWeightAt(beside), 0.1);
}

// After the nominal capture, one more view only where it adds enough not yet scanned surface;
// what the camera has already seen counts for nothing.
TEST(ViewAnglePlannerTest, AnExtraViewIsAskedForOnlyWhereItAddsUnscannedSurface) {
  auto map = RoomMap();
  ViewAnglePlanner planner(ViewAnglePlannerOptions(), CameraModel(), RoomSamples());
  const Eigen::Vector3d p(0.0, 1.2, 1.5);
  const double nominal = kPi / 2;
  planner.MarkScanned(*map, p, nominal);
  const ViewAngleSummary extra = planner.SelectExtraYaw(*map, p, nominal, ViewpointId(3));
  ASSERT_TRUE(extra.status.ok());
  // The other walls are unscanned: another yaw adds more than the switch gain.
  EXPECT_GE(AngleBetween(extra.yaw_rad, nominal), 0.5 * CameraModel().horizontal_fov_rad - 1e-9);
  EXPECT_GE(extra.score, ViewAnglePlannerOptions().min_switch_gain);
  // The nominal view adds nothing any more: only unscanned samples count.
  EXPECT_LT(extra.incumbent_score, 1e-9);
  // Once everything in reach has been seen, there is no extra view.
  for (int k = 0; k < 72; ++k) planner.MarkScanned(*map, p, 2.0 * kPi * k / 72.0);
  const ViewAngleSummary none = planner.SelectExtraYaw(*map, p, nominal, ViewpointId(3));
  ASSERT_TRUE(none.status.ok());
  EXPECT_NEAR(AngleBetween(none.yaw_rad, nominal), 0.0, 1e-12);
}

TEST(ViewAnglePlannerTest, WallsHideWhatIsBehindThem) {
  auto map = RoomMap();
  ViewAnglePlanner planner(ViewAnglePlannerOptions(), CameraModel(), RoomSamples());
  // Just outside the +x wall looking in: every sample faces away or is behind the wall.
  EXPECT_EQ(planner.MarkScanned(*map, Eigen::Vector3d(kHalf + 1.0, 0.0, 1.5), kPi), 0);
}

TEST(ViewAnglePlannerTest, SameInputSameOutput) {
  auto map = RoomMap();
  AddUnforeseenBox(map.get());
  ViewAnglePlanner a(ViewAnglePlannerOptions(), CameraModel(), RoomSamples());
  ViewAnglePlanner b(ViewAnglePlannerOptions(), CameraModel(), RoomSamples());
  const std::vector<Viewpoint> vps = {MakeViewpoint(3, Eigen::Vector3d(0.0, 1.2, 1.5), kPi / 2)};
  a.UpdateBlockedViewpoints(*map, vps);
  b.UpdateBlockedViewpoints(*map, vps);
  const ViewAngleSummary sa = a.SelectYaw(*map, Eigen::Vector3d(1.0, -1.0, 1.2), 0.3);
  const ViewAngleSummary sb = b.SelectYaw(*map, Eigen::Vector3d(1.0, -1.0, 1.2), 0.3);
  EXPECT_EQ(sa.yaw_rad, sb.yaw_rad);
  EXPECT_EQ(sa.candidate_scores, sb.candidate_scores);
  EXPECT_EQ(sa.rays_cast, sb.rays_cast);
}

}  // namespace
}  // namespace vantage
