#include "formats/octomap_writer.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include "core/common/angles.h"
#include "core/common/errors.h"
#include "formats/map_reader.h"
#include "tests/support/shared_data.h"

namespace vantage {
namespace {

namespace fs = std::filesystem;
using VoxelKey = std::tuple<int64_t, int64_t, int64_t>;

class OctomapWriterTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / (std::string("vantage_octomap_writer_") + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string PathOf(const std::string& name) const { return (dir_ / name).string(); }

  fs::path dir_;
};

std::string ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

/// Surface samples: a tilted plane, a sphere shell and a solid 0.4 m cube (which OctoMap
/// prunes into coarse leaves). Deterministic, and no sample lies on a voxel boundary.
std::vector<Eigen::Vector3d> SurfaceSamples() {
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 60; ++i) {
    for (int j = 0; j < 40; ++j) {
      const double x = -3.0 + 0.0731 * i + 0.0013;
      const double y = 1.0 + 0.0517 * j + 0.0021;
      points.emplace_back(x, y, 0.3 * x - 0.2 * y + 1.0173);
    }
  }
  for (int i = 0; i < 50; ++i) {
    for (int j = 0; j < 100; ++j) {
      const double theta = kPi * (i + 0.5) / 50.0;
      const double phi = 2.0 * kPi * j / 100.0;
      points.emplace_back(2.0 + 1.3 * std::sin(theta) * std::cos(phi),
                          -1.0 + 1.3 * std::sin(theta) * std::sin(phi),
                          1.5 + 1.3 * std::cos(theta));
    }
  }
  for (int i = 0; i < 8; ++i) {
    for (int j = 0; j < 8; ++j) {
      for (int k = 0; k < 8; ++k) {
        points.emplace_back(0.8 + 0.05 * i + 0.025, -2.4 + 0.05 * j + 0.025,
                            0.4 + 0.05 * k + 0.025);
      }
    }
  }
  return points;
}

std::set<VoxelKey> ExpectedVoxels(const std::vector<Eigen::Vector3d>& points, double resolution) {
  std::set<VoxelKey> keys;
  for (const Eigen::Vector3d& p : points) {
    keys.emplace(static_cast<int64_t>(std::floor(p.x() / resolution)),
                 static_cast<int64_t>(std::floor(p.y() / resolution)),
                 static_cast<int64_t>(std::floor(p.z() / resolution)));
  }
  return keys;
}

std::set<VoxelKey> VoxelsOf(const SurfaceMap& map, double resolution) {
  std::set<VoxelKey> keys;
  for (const Eigen::Vector3d& p : map.points_W) {
    const Eigen::Vector3d cell = p / resolution - Eigen::Vector3d::Constant(0.5);
    EXPECT_NEAR(cell.x(), std::round(cell.x()), 1e-6);
    keys.emplace(std::llround(cell.x()), std::llround(cell.y()), std::llround(cell.z()));
  }
  return keys;
}

TEST_F(OctomapWriterTest, ReadsBackAsTheSameVoxelSet) {
  for (double resolution : {0.1, 0.05, 0.25}) {
    OctomapWriteOptions options;
    options.resolution_m = resolution;
    const std::vector<Eigen::Vector3d> points = SurfaceSamples();
    const std::string path = PathOf("surface.bt");
    const int64_t written = WriteOccupancyOctomap(points, path, options);
    const std::set<VoxelKey> expected = ExpectedVoxels(points, resolution);
    EXPECT_EQ(written, static_cast<int64_t>(expected.size())) << resolution;

    const SurfaceMap map = ReadSurfaceMap(path);
    EXPECT_EQ(map.kind, MapKind::kOccupancy);
    EXPECT_DOUBLE_EQ(map.voxel_size_m, resolution);
    EXPECT_EQ(map.points_W.size(), expected.size()) << "each voxel read back once";
    EXPECT_EQ(VoxelsOf(map, resolution), expected) << resolution;
    EXPECT_FALSE(fs::exists(path + ".tmp"));
  }
}

TEST_F(OctomapWriterTest, PlanesFillTheLayersBelowAndAboveOverTheRectangle) {
  // A floor at z = 0 and a ceiling at z = 2.6 over [-1, 2] x [0.5, 1.5], with one wall point.
  OctomapWriteOptions options;
  options.planes.push_back({0.0, Eigen::Vector2d(-1.0, 0.5), Eigen::Vector2d(2.0, 1.5)});
  options.planes.push_back({2.6, Eigen::Vector2d(-1.0, 0.5), Eigen::Vector2d(2.0, 1.5)});
  const std::vector<Eigen::Vector3d> points = {Eigen::Vector3d(0.55, 1.05, 1.25)};
  const std::string path = PathOf("planes.bt");
  const int64_t written = WriteOccupancyOctomap(points, path, options);

  std::set<VoxelKey> expected = ExpectedVoxels(points, 0.1);
  for (int64_t x = -10; x <= 20; ++x) {
    for (int64_t y = 5; y <= 15; ++y) {
      for (int64_t z : {-1, 0, 25, 26}) expected.emplace(x, y, z);
    }
  }
  EXPECT_EQ(written, static_cast<int64_t>(expected.size()));
  EXPECT_EQ(VoxelsOf(ReadSurfaceMap(path), 0.1), expected);
}

TEST_F(OctomapWriterTest, InvalidPlanesAreRefusedNamingThem) {
  OctomapWriteOptions options;
  options.planes.push_back({0.0, Eigen::Vector2d(2.0, 0.0), Eigen::Vector2d(1.0, 1.0)});
  EXPECT_NE(options.Validate().message().find("planes[0]"), std::string::npos);
  options.planes[0] = {std::nan(""), Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(1.0, 1.0)};
  EXPECT_NE(options.Validate().message().find("finite"), std::string::npos);
  EXPECT_THROW(WriteOccupancyOctomap({}, PathOf("bad.bt"), options), InputError);
  EXPECT_FALSE(fs::exists(PathOf("bad.bt")));
}

TEST_F(OctomapWriterTest, SolidBlocksArePrunedIntoCoarseLeaves) {
  const std::vector<Eigen::Vector3d> points = SurfaceSamples();
  const std::string path = PathOf("pruned.bt");
  const int64_t written = WriteOccupancyOctomap(points, path, OctomapWriteOptions());
  octomap::OcTree tree(0.1);
  ASSERT_TRUE(tree.readBinary(path));
  int64_t occupied_leaves = 0;
  int64_t coarse = 0;
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    ++occupied_leaves;
    if (it.getDepth() < tree.getTreeDepth()) ++coarse;
  }
  EXPECT_GT(coarse, 0);
  EXPECT_LT(occupied_leaves, written);
}

TEST_F(OctomapWriterTest, SameInputGivesIdenticalBytesWhateverThePointOrder) {
  std::vector<Eigen::Vector3d> points = SurfaceSamples();
  const OctomapWriteOptions options;
  WriteOccupancyOctomap(points, PathOf("a.bt"), options);
  WriteOccupancyOctomap(points, PathOf("b.bt"), options);
  std::reverse(points.begin(), points.end());
  points.insert(points.end(), points.begin(), points.begin() + 100);  // duplicates
  WriteOccupancyOctomap(points, PathOf("c.bt"), options);
  const std::string a = ReadBytes(PathOf("a.bt"));
  ASSERT_FALSE(a.empty());
  EXPECT_EQ(a.rfind("# Octomap OcTree binary file", 0), 0u);
  EXPECT_EQ(a, ReadBytes(PathOf("b.bt")));
  EXPECT_EQ(a, ReadBytes(PathOf("c.bt")));
}

TEST_F(OctomapWriterTest, BytesEqualOctomapsOwnBinaryWriter) {
  const std::vector<Eigen::Vector3d> points = SurfaceSamples();
  WriteOccupancyOctomap(points, PathOf("ours.bt"), OctomapWriteOptions());
  octomap::OcTree tree(0.1);
  for (const Eigen::Vector3d& p : points) tree.updateNode(p.x(), p.y(), p.z(), true);
  ASSERT_TRUE(tree.writeBinary(PathOf("octomap.bt")));  // prints a debug line on stderr
  EXPECT_EQ(ReadBytes(PathOf("ours.bt")), ReadBytes(PathOf("octomap.bt")));
}

TEST_F(OctomapWriterTest, SharedTunnelRoundTripsVoxelForVoxel) {
  const std::string shared = std::string(VANTAGE_SHARED_DIR) + "/maps/tunnel.bt";
  if (!fs::exists(shared)) VANTAGE_SHARED_MISSING("shared map not found: " << shared);
  const SurfaceMap original = ReadSurfaceMap(shared);
  const std::string path = PathOf("tunnel_copy.bt");
  const int64_t written = WriteOccupancyOctomap(original.points_W, path, OctomapWriteOptions());
  EXPECT_EQ(written, static_cast<int64_t>(original.points_W.size()));
  const SurfaceMap copy = ReadSurfaceMap(path);
  EXPECT_EQ(VoxelsOf(copy, 0.1), VoxelsOf(original, 0.1));
  EXPECT_EQ(copy.min_W, original.min_W);
  EXPECT_EQ(copy.max_W, original.max_W);
}

TEST_F(OctomapWriterTest, OverwritesAnExistingFile) {
  const std::string path = PathOf("map.bt");
  {
    std::ofstream out(path);
    out << "old content";
  }
  EXPECT_EQ(WriteOccupancyOctomap({Eigen::Vector3d(0.05, 0.05, 0.05)}, path, {}), 1);
  const SurfaceMap map = ReadSurfaceMap(path);
  ASSERT_EQ(map.points_W.size(), 1u);
  EXPECT_TRUE(map.points_W[0].isApprox(Eigen::Vector3d(0.05, 0.05, 0.05)));
}

TEST_F(OctomapWriterTest, EmptyInputWritesAnEmptyTree) {
  const std::string path = PathOf("empty.bt");
  EXPECT_EQ(WriteOccupancyOctomap({}, path, {}), 0);
  octomap::OcTree tree(0.1);
  ASSERT_TRUE(tree.readBinary(path));
  EXPECT_EQ(tree.size(), 0u);
  // The map reader refuses a map without surfaces.
  EXPECT_THROW(ReadSurfaceMap(path), InputError);
}

TEST_F(OctomapWriterTest, BadPointsThrowAndLeaveNoFile) {
  const std::string path = PathOf("bad.bt");
  const std::vector<Eigen::Vector3d> nan_point = {Eigen::Vector3d(0, 0, 0),
                                                  Eigen::Vector3d(0, std::nan(""), 0)};
  EXPECT_THROW(WriteOccupancyOctomap(nan_point, path, {}), InputError);
  // 0.1 m voxels reach about +-3276.8 m.
  EXPECT_THROW(WriteOccupancyOctomap({Eigen::Vector3d(5000.0, 0, 0)}, path, {}), InputError);
  EXPECT_FALSE(fs::exists(path));
  EXPECT_FALSE(fs::exists(path + ".tmp"));
}

TEST_F(OctomapWriterTest, UnwritableDirectoryThrows) {
  const std::string path = PathOf("missing_dir/map.bt");
  try {
    WriteOccupancyOctomap({Eigen::Vector3d(0, 0, 0)}, path, {});
    ADD_FAILURE() << "expected InputError";
  } catch (const InputError& error) {
    EXPECT_EQ(error.file(), path);
    EXPECT_NE(std::string(error.what()).find("directory"), std::string::npos);
  }
}

TEST(OctomapWriteOptionsTest, ValidateNamesTheBrokenField) {
  EXPECT_TRUE(OctomapWriteOptions().Validate().ok());
  const auto broken = [](auto edit) {
    OctomapWriteOptions options;
    edit(options);
    return options.Validate().message();
  };
  EXPECT_NE(broken([](auto& o) { o.resolution_m = 0.0; }).find("resolution_m"), std::string::npos);
  EXPECT_NE(broken([](auto& o) { o.prob_hit = 0.4; }).find("prob_hit"), std::string::npos);
  EXPECT_NE(broken([](auto& o) { o.prob_miss = 0.6; }).find("prob_miss"), std::string::npos);
  EXPECT_NE(broken([](auto& o) { o.clamp_min = 0.0; }).find("clamp_min"), std::string::npos);
  EXPECT_NE(broken([](auto& o) { o.clamp_max = 0.1; }).find("clamp_max"), std::string::npos);
  EXPECT_NE(broken([](auto& o) { o.occupancy_threshold = 0.99; }).find("occupancy_threshold"),
            std::string::npos);
  OctomapWriteOptions options;
  options.resolution_m = -1.0;
  EXPECT_THROW(WriteOccupancyOctomap({}, "/tmp/never_written.bt", options), InputError);
  EXPECT_FALSE(fs::exists("/tmp/never_written.bt"));
}

}  // namespace
}  // namespace vantage
