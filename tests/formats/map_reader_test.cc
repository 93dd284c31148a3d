// The map reader (formats/map_reader.h) on every format it reads, on the shared and bundled
// maps; its refusals are in map_reader_errors_test.cc.
#include "formats/map_reader.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>
#include <octomap/ColorOcTree.h>
#include <octomap/OcTree.h>

#include "core/common/angles.h"
#include "core/common/errors.h"
#include "tests/formats/map_reader_test_util.h"
#include "tests/support/shared_data.h"

namespace vantage {
namespace {

using namespace map_reader_test;

TEST_P(SharedMapTest, LoadsWithDocumentedCountsAndBox) {
  const SharedCase& c = GetParam();
  const std::string path = SharedMap(c.file);
  if (!fs::exists(path)) VANTAGE_SHARED_MISSING("shared map not found: " << path);
  const SurfaceMap map = ReadSurfaceMap(path);
  EXPECT_EQ(map.kind, c.kind);
  EXPECT_EQ(map.points_W.size(), c.points);
  EXPECT_EQ(map.triangles.size(), c.triangles);
  EXPECT_TRUE(map.normals_W.empty());
  EXPECT_TRUE(map.warnings.empty()) << map.warnings.front();
  EXPECT_EQ(map.voxel_size_m, 0.0);
  // The README rounds to 3 decimals.
  ExpectBox(map, c.min_W, c.max_W, 1.5e-3);
  for (const Eigen::Vector3i& t : map.triangles) {
    for (int k = 0; k < 3; ++k) {
      ASSERT_GE(t[k], 0);
      ASSERT_LT(t[k], static_cast<int>(map.points_W.size()));
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Shared, SharedMapTest,
                         ::testing::Values(SharedCase{"office_surface.pcd",
                                                      MapKind::kPointCloud,
                                                      118787,
                                                      0,
                                                      {-9.563, -14.134, -0.647},
                                                      {9.827, 14.336, 2.558}},
                                           SharedCase{"MBS.pcd",
                                                      MapKind::kPointCloud,
                                                      20571,
                                                      0,
                                                      {-53.828, -12.788, -13.310},
                                                      {46.391, 12.829, 35.779}},
                                           SharedCase{"pipe.pcd",
                                                      MapKind::kPointCloud,
                                                      26245,
                                                      0,
                                                      {-43.697, -33.426, -20.807},
                                                      {30.087, 33.498, 20.685}},
                                           SharedCase{"dronearena_static_map.pcd",
                                                      MapKind::kPointCloud,
                                                      49423,
                                                      0,
                                                      {-4.05, -6.65, -1.15},
                                                      {12.95, 6.75, 2.95}},
                                           SharedCase{"mocap.stl",
                                                      MapKind::kMesh,
                                                      1889,
                                                      4378,
                                                      {-0.0065, -0.5262, -0.0053},
                                                      {4.2002, 3.4529, 2.2741}},
                                           SharedCase{"floorplan1.ply",
                                                      MapKind::kMesh,
                                                      176,
                                                      264,
                                                      {-20.075, -10.075, 0.0},
                                                      {20.075, 10.075, 2.5}},
                                           SharedCase{"floorplan2.ply",
                                                      MapKind::kMesh,
                                                      104,
                                                      156,
                                                      {-10.075, -10.075, 0.0},
                                                      {10.075, 10.075, 2.5}},
                                           SharedCase{"tunnel_straight.ply",
                                                      MapKind::kMesh,
                                                      96,
                                                      188,
                                                      {-0.5, -4.575, 0.0},
                                                      {49.5, 4.575, 8.5}}),
                         [](const ::testing::TestParamInfo<SharedCase>& param_info) {
                           std::string name = param_info.param.file;
                           std::replace_if(
                               name.begin(), name.end(), [](char c) { return !std::isalnum(c); },
                               '_');
                           return name;
                         });

TEST(SharedMapReaderTest, TunnelOctomapGivesResolutionSizedOccupiedVoxels) {
  const std::string path = SharedMap("tunnel.bt");
  if (!fs::exists(path)) VANTAGE_SHARED_MISSING("shared map not found: " << path);
  const SurfaceMap map = ReadSurfaceMap(path);
  EXPECT_EQ(map.kind, MapKind::kOccupancy);
  EXPECT_DOUBLE_EQ(map.voxel_size_m, 0.1);
  EXPECT_TRUE(map.triangles.empty());
  // 136,438 occupied leaves; pruned (coarse) leaves expand into several voxels each.
  EXPECT_GT(map.points_W.size(), 136438u);
  // Voxel centres lie half a voxel inside the documented occupied-voxel box.
  ExpectBox(map, Eigen::Vector3d(-6.0, -11.3, -0.9), Eigen::Vector3d(5.7, 22.0, 6.0), 0.051);
  // Every centre is at (k + 0.5) * 0.1 and appears once.
  std::vector<std::tuple<int64_t, int64_t, int64_t>> keys;
  keys.reserve(map.points_W.size());
  for (const Eigen::Vector3d& p : map.points_W) {
    const Eigen::Vector3d cell = p / 0.1 - Eigen::Vector3d::Constant(0.5);
    ASSERT_NEAR(cell.x(), std::round(cell.x()), 1e-6);
    ASSERT_NEAR(cell.y(), std::round(cell.y()), 1e-6);
    ASSERT_NEAR(cell.z(), std::round(cell.z()), 1e-6);
    keys.emplace_back(std::llround(cell.x()), std::llround(cell.y()), std::llround(cell.z()));
  }
  std::sort(keys.begin(), keys.end());
  EXPECT_EQ(std::adjacent_find(keys.begin(), keys.end()), keys.end());
}

TEST(SharedMapReaderTest, ClosedWallBoxesWindOutward) {
  const std::string path = SharedMap("floorplan1.ply");
  if (!fs::exists(path)) VANTAGE_SHARED_MISSING("shared map not found: " << path);
  // README: closed, volume 88.69 m^3 with outward normals.
  EXPECT_NEAR(SignedVolume(ReadSurfaceMap(path)), 88.69, 0.01);
}

TEST(SharedMapReaderTest, SameFileGivesSameMap) {
  const std::string path = SharedMap("pipe.pcd");
  if (!fs::exists(path)) VANTAGE_SHARED_MISSING("shared map not found: " << path);
  const SurfaceMap a = ReadSurfaceMap(path);
  const SurfaceMap b = ReadSurfaceMap(path);
  ASSERT_EQ(a.points_W.size(), b.points_W.size());
  for (size_t i = 0; i < a.points_W.size(); ++i) ASSERT_EQ(a.points_W[i], b.points_W[i]);
}

// ---------------------------------------------------------------------------------------------
// The bundled samples (samples/README.md)

struct SampleCase {
  const char* file;
  size_t vertices;
  size_t triangles;
  Eigen::Vector3d min_W;
  Eigen::Vector3d max_W;
  Eigen::Vector3d start_W;  // suggested start in free space
};

class SampleMapTest : public ::testing::TestWithParam<SampleCase> {};

TEST_P(SampleMapTest, LoadsWithExpectedBoxAndStartInside) {
  const SampleCase& c = GetParam();
  const SurfaceMap map = ReadSurfaceMap(SampleMap(c.file));
  EXPECT_EQ(map.kind, MapKind::kMesh);
  EXPECT_EQ(map.points_W.size(), c.vertices);
  EXPECT_EQ(map.triangles.size(), c.triangles);
  EXPECT_TRUE(map.warnings.empty());
  ExpectBox(map, c.min_W, c.max_W, 1e-6);
  EXPECT_EQ(map.min_W.z(), 0.0) << "floor at z = 0";
  EXPECT_TRUE((c.start_W.array() > map.min_W.array()).all());
  EXPECT_TRUE((c.start_W.array() < map.max_W.array()).all());
  EXPECT_LT(std::filesystem::file_size(SampleMap(c.file)), 2u * 1024 * 1024);
}

INSTANTIATE_TEST_SUITE_P(
    Samples, SampleMapTest,
    ::testing::Values(
        SampleCase{"tunnel_bend.ply", 821, 1620, {0, -2, 0}, {16, 14, 3.75}, {1, 0, 1}},
        SampleCase{"office_floor.ply", 112, 168, {0, 0, 0}, {15, 10, 2.6}, {1, 5, 1}},
        SampleCase{"column_hall.ply", 200, 352, {0, 0, 0}, {16, 10, 3}, {1, 5, 1}}),
    [](const ::testing::TestParamInfo<SampleCase>& param_info) {
      std::string name = param_info.param.file;
      return name.substr(0, name.find('.'));
    });

TEST(SampleMapsTest, SolidsAreClosedWithOutwardNormals) {
  // Office: 14 wall boxes, 0.15 m thick, 2.6 m high, 81.2 m of wall in total (centre lines
  // of the boxes: 2 x 15 + 2 x 9.7 + 21.4 corridor (2 x 14.7 less five 1.6 m doors) +
  // 11.55 partitions).
  const double office_m3 = (2 * 15.0 + 2 * 9.7 + 21.4 + 11.55) * 0.15 * 2.6;
  EXPECT_NEAR(SignedVolume(ReadSurfaceMap(SampleMap("office_floor.ply"))), office_m3, 1e-3);
  // Hall: walls, four 0.5 m square columns and four 16-sided round ones of radius 0.25 m.
  const double walls_m3 = (2 * 16.0 * 0.2 + 2 * 9.6 * 0.2) * 3.0;
  const double squares_m3 = 4 * 0.5 * 0.5 * 3.0;
  const double rounds_m3 = 4 * 0.5 * 16 * 0.25 * 0.25 * std::sin(2 * kPi / 16) * 3.0;
  EXPECT_NEAR(SignedVolume(ReadSurfaceMap(SampleMap("column_hall.ply"))),
              walls_m3 + squares_m3 + rounds_m3, 1e-3);
}

TEST(SampleMapsTest, TunnelNormalsPointIntoTheTunnel) {
  const SurfaceMap map = ReadSurfaceMap(SampleMap("tunnel_bend.ply"));
  int floor = 0;
  int roof = 0;
  for (const Eigen::Vector3i& t : map.triangles) {
    const Eigen::Vector3d& a = map.points_W[t[0]];
    const Eigen::Vector3d& b = map.points_W[t[1]];
    const Eigen::Vector3d& c = map.points_W[t[2]];
    const Eigen::Vector3d n = (b - a).cross(c - a).normalized();
    if (a.z() == 0 && b.z() == 0 && c.z() == 0) {
      EXPECT_GT(n.z(), 0.999);  // the floor faces up
      ++floor;
    } else if (std::min({a.z(), b.z(), c.z()}) > 3.7) {
      EXPECT_LT(n.z(), -0.9);  // the crown faces down
      ++roof;
    }
  }
  EXPECT_EQ(floor, 2 * 2 * 40);  // two floor strips per ring gap, 40 gaps
  EXPECT_GT(roof, 0);
  // The far end is closed by a cap facing back down the tunnel (-y): its triangles share
  // the cap centre, the last vertex.
  const int cap_centre = static_cast<int>(map.points_W.size()) - 1;
  int cap = 0;
  for (const Eigen::Vector3i& t : map.triangles) {
    if (t[0] != cap_centre && t[1] != cap_centre && t[2] != cap_centre) continue;
    const Eigen::Vector3d n =
        (map.points_W[t[1]] - map.points_W[t[0]]).cross(map.points_W[t[2]] - map.points_W[t[0]]);
    EXPECT_LT(n.normalized().y(), -0.999);
    ++cap;
  }
  EXPECT_EQ(cap, 20);
}

TEST(SampleMapsTest, HallCloudHasUnitNormalsFacingTheInterior) {
  const SurfaceMap cloud = ReadSurfaceMap(SampleMap("column_hall_cloud.ply"));
  EXPECT_EQ(cloud.kind, MapKind::kPointCloud);
  EXPECT_EQ(cloud.points_W.size(), 7860u);
  ASSERT_EQ(cloud.normals_W.size(), cloud.points_W.size());
  EXPECT_TRUE(cloud.triangles.empty());
  EXPECT_TRUE(cloud.warnings.empty());
  // Inner faces of the perimeter at y = 0.2 and 9.8 (stored as floats).
  EXPECT_TRUE((cloud.min_W.array() >= Eigen::Array3d(0.0, 0.2 - 1e-6, 0.0)).all());
  EXPECT_TRUE((cloud.max_W.array() <= Eigen::Array3d(16.0, 9.8 + 1e-6, 3.0)).all());
  int south_wall = 0;
  for (size_t i = 0; i < cloud.points_W.size(); ++i) {
    EXPECT_NEAR(cloud.normals_W[i].norm(), 1.0, 1e-9);
    EXPECT_GT(cloud.normals_W[i].z(), -0.1) << "no bottom faces";
    if (std::abs(cloud.points_W[i].y() - 0.2) < 1e-5) {
      EXPECT_GT(cloud.normals_W[i].y(), 0.999) << "the south wall faces north, into the hall";
      ++south_wall;
    }
  }
  EXPECT_GT(south_wall, 1000);  // 16 m x 3 m at 40 points per m^2, about 1900
}

TEST(SampleMapsTest, EveryOfficeRoomIsReachableFromTheCorridor) {
  // Flood fill at z = 1 m on a 5 cm grid; walls are the footprints of the 14 boxes (eight
  // consecutive vertices each, axis-aligned).
  const SurfaceMap map = ReadSurfaceMap(SampleMap("office_floor.ply"));
  ASSERT_EQ(map.points_W.size() % 8, 0u);
  constexpr double kCell = 0.05;
  constexpr int kNx = 15 / 0.05 + 20, kNy = 10 / 0.05 + 20;  // one metre margin around
  auto centre = [](int i) { return (i - 10 + 0.5) * kCell; };
  std::vector<char> blocked(kNx * kNy, 0);
  for (size_t box = 0; box < map.points_W.size(); box += 8) {
    Eigen::Vector3d lo = map.points_W[box], hi = map.points_W[box];
    for (size_t k = 1; k < 8; ++k) {
      lo = lo.cwiseMin(map.points_W[box + k]);
      hi = hi.cwiseMax(map.points_W[box + k]);
    }
    for (int i = 0; i < kNx; ++i) {
      for (int j = 0; j < kNy; ++j) {
        if (centre(i) > lo.x() && centre(i) < hi.x() && centre(j) > lo.y() && centre(j) < hi.y()) {
          blocked[i * kNy + j] = 1;
        }
      }
    }
  }
  auto cell = [](double x, double y) {
    const int i = static_cast<int>(std::floor(x / kCell)) + 10;
    const int j = static_cast<int>(std::floor(y / kCell)) + 10;
    return i * kNy + j;
  };
  std::vector<char> reached(kNx * kNy, 0);
  std::vector<int> stack = {cell(1.0, 5.0)};
  ASSERT_FALSE(blocked[stack.front()]);
  reached[stack.front()] = 1;
  while (!stack.empty()) {
    const int at = stack.back();
    stack.pop_back();
    const int i = at / kNy, j = at % kNy;
    const int neighbours[4][2] = {{i + 1, j}, {i - 1, j}, {i, j + 1}, {i, j - 1}};
    for (const auto& n : neighbours) {
      if (n[0] < 0 || n[0] >= kNx || n[1] < 0 || n[1] >= kNy) continue;
      const int next = n[0] * kNy + n[1];
      if (blocked[next] || reached[next]) continue;
      reached[next] = 1;
      stack.push_back(next);
    }
  }
  // One probe in each of the five rooms; the outside stays unreachable.
  for (const auto& [x, y] : std::vector<std::pair<double, double>>{
           {2.5, 2.0}, {7.5, 2.0}, {12.5, 2.0}, {3.5, 8.0}, {11.0, 8.0}}) {
    EXPECT_TRUE(reached[cell(x, y)]) << "room at " << x << ", " << y;
  }
  // Both probes lie in the margin outside the walls, on the grid (x = 15.5 would be its 321st
  // column, one past the end).
  EXPECT_FALSE(reached[cell(-0.5, -0.5)]);
  EXPECT_FALSE(reached[cell(15.25, 5.0)]);
}

// ---------------------------------------------------------------------------------------------
// Formats written by the tests

TEST_F(MapReaderTest, AsciiPlyMeshWithQuadIsFanTriangulated) {
  const std::string path = Write("quad.ply",
                                 "ply\nformat ascii 1.0\nelement vertex 4\n"
                                 "property float x\nproperty float y\nproperty float z\n"
                                 "element face 1\nproperty list uchar int vertex_indices\n"
                                 "end_header\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n");
  const SurfaceMap map = ReadSurfaceMap(path);
  EXPECT_EQ(map.kind, MapKind::kMesh);
  ASSERT_EQ(map.triangles.size(), 2u);
  EXPECT_EQ(map.triangles[0], Eigen::Vector3i(0, 1, 2));
  EXPECT_EQ(map.triangles[1], Eigen::Vector3i(0, 2, 3));
  // Counter-clockwise seen from +z: the normal (b-a)x(c-a) points up.
  const Eigen::Vector3d n =
      (map.points_W[1] - map.points_W[0]).cross(map.points_W[2] - map.points_W[0]);
  EXPECT_GT(n.z(), 0.0);
  ExpectBox(map, Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 1, 0), 0.0);
}

TEST_F(MapReaderTest, BinaryPlyPointCloudWithNormals) {
  std::string bytes =
      "ply\nformat binary_little_endian 1.0\nelement vertex 2\n"
      "property float x\nproperty float y\nproperty float z\n"
      "property float nx\nproperty float ny\nproperty float nz\nend_header\n";
  for (float v : {1.0f, 2.0f, 3.0f, 0.0f, 0.0f, 2.0f, -1.0f, 0.5f, 4.0f, 3.0f, 0.0f, 0.0f}) {
    Append(&bytes, v);
  }
  const SurfaceMap map = ReadSurfaceMap(Write("cloud.ply", bytes));
  EXPECT_EQ(map.kind, MapKind::kPointCloud);
  ASSERT_EQ(map.points_W.size(), 2u);
  EXPECT_TRUE(map.triangles.empty());
  EXPECT_EQ(map.points_W[1], Eigen::Vector3d(-1.0, 0.5, 4.0));
  ASSERT_EQ(map.normals_W.size(), 2u);
  // Normals come out unit length.
  EXPECT_TRUE(map.normals_W[0].isApprox(Eigen::Vector3d(0, 0, 1)));
  EXPECT_TRUE(map.normals_W[1].isApprox(Eigen::Vector3d(1, 0, 0)));
}

TEST_F(MapReaderTest, BigEndianPlyWithVertexIndexListAndDoubles) {
  std::string bytes =
      "ply\nformat binary_big_endian 1.0\ncomment written by a test\nelement vertex 3\n"
      "property double x\nproperty double y\nproperty double z\n"
      "element face 1\nproperty list uint8 uint32 vertex_index\nend_header\n";
  auto append_big_endian = [&bytes](auto value) {
    char raw[sizeof(value)];
    std::memcpy(raw, &value, sizeof(value));
    for (size_t k = sizeof(value); k-- > 0;) bytes.push_back(raw[k]);
  };
  for (double v : {0.0, 0.0, 1.0, 4.0, 0.0, 1.0, 0.0, 2.5, 1.0}) append_big_endian(v);
  bytes.push_back(3);
  for (uint32_t i : {0u, 1u, 2u}) append_big_endian(i);
  const SurfaceMap map = ReadSurfaceMap(Write("big.ply", bytes));
  EXPECT_EQ(map.kind, MapKind::kMesh);
  ASSERT_EQ(map.triangles.size(), 1u);
  EXPECT_EQ(map.points_W[1], Eigen::Vector3d(4.0, 0.0, 1.0));
  ExpectBox(map, Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(4, 2.5, 1), 0.0);
}

TEST_F(MapReaderTest, ObjWithSlashedFaceCorners) {
  const std::string path = Write("tri.obj",
                                 "# a triangle\nv 0 0 0\nv 2 0 0\nv 0 3 0\nvn 0 0 1\n"
                                 "f 1//1 2//1 3//1\n");
  const SurfaceMap map = ReadSurfaceMap(path);
  EXPECT_EQ(map.kind, MapKind::kMesh);
  ASSERT_EQ(map.triangles.size(), 1u);
  EXPECT_EQ(map.triangles[0], Eigen::Vector3i(0, 1, 2));
  ExpectBox(map, Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(2, 3, 0), 0.0);
}

TEST_F(MapReaderTest, OffMesh) {
  const std::string path = Write("tet.off",
                                 "OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n"
                                 "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n");
  const SurfaceMap map = ReadSurfaceMap(path);
  EXPECT_EQ(map.kind, MapKind::kMesh);
  EXPECT_EQ(map.points_W.size(), 4u);
  EXPECT_EQ(map.triangles.size(), 4u);
  EXPECT_NEAR(SignedVolume(map), 1.0 / 6.0, 1e-12);
}

TEST_F(MapReaderTest, AsciiAndBinaryStlGiveTheSameWeldedMesh) {
  // Two triangles sharing an edge: four distinct vertices after welding.
  const std::vector<std::array<float, 9>> facets = {{0, 0, 0, 1, 0, 0, 1, 1, 0},
                                                    {0, 0, 0, 1, 1, 0, 0, 1, 0}};
  std::string ascii = "solid two\n";
  std::string binary(80, ' ');
  Append(&binary, static_cast<uint32_t>(facets.size()));
  for (const auto& f : facets) {
    ascii += " facet normal 0 0 1\n  outer loop\n";
    for (int v = 0; v < 3; ++v) {
      ascii += "   vertex " + std::to_string(f[3 * v]) + " " + std::to_string(f[3 * v + 1]) + " " +
               std::to_string(f[3 * v + 2]) + "\n";
    }
    ascii += "  endloop\n endfacet\n";
    for (float n : {0.0f, 0.0f, 1.0f}) Append(&binary, n);
    for (float c : f) Append(&binary, c);
    Append(&binary, uint16_t{0});
  }
  ascii += "endsolid two\n";
  for (const std::string& path : {Write("a.stl", ascii), Write("b.STL", binary)}) {
    const SurfaceMap map = ReadSurfaceMap(path);
    EXPECT_EQ(map.kind, MapKind::kMesh) << path;
    EXPECT_EQ(map.points_W.size(), 4u) << path;
    EXPECT_EQ(map.triangles.size(), 2u) << path;
    ExpectBox(map, Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 1, 0), 0.0);
  }
}

TEST_F(MapReaderTest, AsciiPcdWithPaddingCountAndNormals) {
  const std::string path =
      Write("padded.pcd",
            "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z _ normal_x normal_y normal_z curvature hist\n"
            "SIZE 4 4 4 1 4 4 4 4 4\nTYPE F F F U F F F F F\nCOUNT 1 1 1 4 1 1 1 1 3\n"
            "WIDTH 3\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\nDATA ascii\n"
            "1 2 3 0 0 0 0 0 0 2 0 7 8 9\n"
            "4 5 6 0 0 0 0 3 0 0 0 7 8 9\n"
            "-1 -2 -3 0 0 0 0 0 -5 0 0 7 8 9\n");
  const SurfaceMap map = ReadSurfaceMap(path);
  EXPECT_EQ(map.kind, MapKind::kPointCloud);
  ASSERT_EQ(map.points_W.size(), 3u);
  EXPECT_EQ(map.points_W[1], Eigen::Vector3d(4, 5, 6));
  ASSERT_EQ(map.normals_W.size(), 3u);
  EXPECT_TRUE(map.normals_W[0].isApprox(Eigen::Vector3d(0, 0, 1)));
  EXPECT_TRUE(map.normals_W[1].isApprox(Eigen::Vector3d(1, 0, 0)));
  EXPECT_TRUE(map.normals_W[2].isApprox(Eigen::Vector3d(0, -1, 0)));
  ExpectBox(map, Eigen::Vector3d(-1, -2, -3), Eigen::Vector3d(4, 5, 6), 0.0);
}

TEST_F(MapReaderTest, BinaryPcdWithDoubleCoordinatesAndPadding) {
  std::string bytes =
      "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z _ intensity\nSIZE 8 8 8 1 4\n"
      "TYPE F F F U F\nCOUNT 1 1 1 3 1\nWIDTH 2\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\n"
      "POINTS 2\nDATA binary\n";
  for (int i = 0; i < 2; ++i) {
    Append(&bytes, 0.25 + i);
    Append(&bytes, -1.5);
    Append(&bytes, 1e-3 * i);
    bytes.append(3, '\0');
    Append(&bytes, 42.0f);
  }
  const SurfaceMap map = ReadSurfaceMap(Write("double.pcd", bytes));
  ASSERT_EQ(map.points_W.size(), 2u);
  EXPECT_EQ(map.points_W[0], Eigen::Vector3d(0.25, -1.5, 0.0));
  EXPECT_EQ(map.points_W[1], Eigen::Vector3d(1.25, -1.5, 1e-3));
  EXPECT_TRUE(map.normals_W.empty());
}

TEST_F(MapReaderTest, XyzTextWithCommentsCommasAndNormals) {
  const std::string path =
      Write("cloud.xyz", "# x y z nx ny nz\n0, 0, 0, 0, 0, 1\n\n1.5 -2 +3 1 0 0  # trailing\n");
  const SurfaceMap map = ReadSurfaceMap(path);
  EXPECT_EQ(map.kind, MapKind::kPointCloud);
  ASSERT_EQ(map.points_W.size(), 2u);
  EXPECT_EQ(map.points_W[1], Eigen::Vector3d(1.5, -2, 3));
  ASSERT_EQ(map.normals_W.size(), 2u);
  EXPECT_EQ(map.normals_W[1], Eigen::Vector3d(1, 0, 0));
}

TEST_F(MapReaderTest, XyzSixColumnsThatAreNotNormalsAreIgnoredWithWarning) {
  const SurfaceMap map = ReadSurfaceMap(Write("rgb.xyz", "0 0 0 255 0 0\n1 1 1 0 255 0\n"));
  EXPECT_EQ(map.points_W.size(), 2u);
  EXPECT_TRUE(map.normals_W.empty());
  ASSERT_EQ(map.warnings.size(), 1u);
  EXPECT_NE(map.warnings[0].find("not unit normals"), std::string::npos);
}

TEST_F(MapReaderTest, OctomapOtColorTreeAndPrunedLeavesExpand) {
  const std::string path = (dir_ / "block.ot").string();
  {
    octomap::ColorOcTree tree(0.5);
    // A 2x2x2 block of occupied voxels aligned with a depth-15 node: pruned into one leaf.
    for (double x : {0.25, 0.75}) {
      for (double y : {0.25, 0.75}) {
        for (double z : {0.25, 0.75}) tree.updateNode(octomap::point3d(x, y, z), true);
      }
    }
    tree.updateNode(octomap::point3d(-2.25, 3.25, 1.75), true);
    tree.updateNode(octomap::point3d(5.25, 5.25, 5.25), false);  // free: not a surface
    tree.prune();
    ASSERT_TRUE(tree.write(path));
  }
  const SurfaceMap map = ReadSurfaceMap(path);
  EXPECT_EQ(map.kind, MapKind::kOccupancy);
  EXPECT_DOUBLE_EQ(map.voxel_size_m, 0.5);
  ASSERT_EQ(map.points_W.size(), 9u);
  std::vector<Eigen::Vector3d> points = map.points_W;
  EXPECT_NE(std::find(points.begin(), points.end(), Eigen::Vector3d(0.75, 0.25, 0.75)),
            points.end());
  EXPECT_NE(std::find(points.begin(), points.end(), Eigen::Vector3d(-2.25, 3.25, 1.75)),
            points.end());
  ExpectBox(map, Eigen::Vector3d(-2.25, 0.25, 0.25), Eigen::Vector3d(0.75, 3.25, 1.75), 0.0);
}

// ---------------------------------------------------------------------------------------------
// Bad input

TEST(MapReaderExtensionsTest, ListsEverySupportedFormat) {
  const std::vector<std::string> expected = {".ply", ".obj", ".stl", ".off",
                                             ".pcd", ".xyz", ".bt",  ".ot"};
  EXPECT_EQ(SupportedMapExtensions(), expected);
  EXPECT_STREQ(MapKindName(MapKind::kOccupancy), "occupancy");
}

}  // namespace
}  // namespace vantage
