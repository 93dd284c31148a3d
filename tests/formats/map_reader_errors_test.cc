// The map reader's refusals (formats/map_reader.h): missing, empty, truncated, malformed and
// oversized files, non-finite and out-of-range data, degenerate meshes, wrong units; each an
// InputError that names the file and the fix. The formats that read are in map_reader_test.cc.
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

TEST_F(MapReaderTest, MissingFileThrows) {
  const std::string path = (dir_ / "nope.ply").string();
  ExpectInputError([&] { ReadSurfaceMap(path); }, path, "does not exist");
}

TEST_F(MapReaderTest, DirectoryThrows) {
  const std::string path = dir_.string();
  ExpectInputError([&] { ReadSurfaceMap(path); }, path, "not a regular file");
}

TEST_F(MapReaderTest, UnknownExtensionThrowsAndListsSupported) {
  const std::string path = Write("map.dae", "<COLLADA/>");
  ExpectInputError([&] { ReadSurfaceMap(path); }, path, "supported: .ply .obj");
}

TEST_F(MapReaderTest, EmptyFilesThrow) {
  for (const char* name : {"e.ply", "e.obj", "e.stl", "e.off", "e.pcd", "e.xyz", "e.bt", "e.ot"}) {
    const std::string path = Write(name, "");
    ExpectInputError([&] { ReadSurfaceMap(path); }, path, "empty");
  }
  const std::string comments_only = Write("c.xyz", "# nothing here\n\n");
  ExpectInputError([&] { ReadSurfaceMap(comments_only); }, comments_only, "no points");
}

TEST_F(MapReaderTest, TruncatedSharedFilesThrow) {
  if (!fs::exists(SharedMap("floorplan1.ply"))) VANTAGE_SHARED_MISSING("shared maps not found");
  const std::vector<std::tuple<const char*, size_t, const char*>> cases = {
      {"floorplan1.ply", 3000, "t1.ply"},         // binary faces cut
      {"floorplan1.ply", 300, "t2.ply"},          // inside the header / vertices
      {"office_surface.pcd", 1000000, "t3.pcd"},  // ascii, fewer points than POINTS
      {"pipe.pcd", 100000, "t4.pcd"},             // binary_compressed
      {"mocap.stl", 400000, "t5.stl"},            // ascii STL cut mid-facet
      {"tunnel.bt", 60000, "t6.bt"},              // node stream cut
      {"tunnel.bt", 120, "t7.bt"},                // header only
  };
  for (const auto& [shared, bytes, name] : cases) {
    const std::string path = Truncated(shared, bytes, name);
    EXPECT_THROW(ReadSurfaceMap(path), InputError) << shared << " cut at " << bytes;
  }
}

TEST_F(MapReaderTest, NonFiniteCoordinatesThrow) {
  const std::string xyz = Write("nan.xyz", "0 0 0\n1 nan 0\n");
  ExpectInputError([&] { ReadSurfaceMap(xyz); }, xyz, "NaN or infinite");
  const std::string pcd = Write("inf.pcd",
                                "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
                                "WIDTH 2\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\n"
                                "DATA ascii\n0 0 0\nnan 1 2\n");
  ExpectInputError([&] { ReadSurfaceMap(pcd); }, pcd, "NaN or infinite");
  const std::string obj = Write("inf.obj", "v 0 0 0\nv 1 0 inf\nv 0 1 0\nf 1 2 3\n");
  EXPECT_THROW(ReadSurfaceMap(obj), InputError);
}

TEST_F(MapReaderTest, DegenerateMeshesThrow) {
  // All corners on one line: every triangle has zero area.
  const std::string line = Write("line.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\nf 3 2 1\n");
  ExpectInputError([&] { ReadSurfaceMap(line); }, line, "zero area");
  const std::string repeated = Write("rep.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 0 1\n");
  ExpectInputError([&] { ReadSurfaceMap(repeated); }, repeated, "zero area");
  const std::string no_faces = Write("pts.obj", "v 0 0 0\nv 1 0 0\n");
  ExpectInputError([&] { ReadSurfaceMap(no_faces); }, no_faces, "no faces");
  const std::string off_no_faces = Write("pts.off", "OFF\n3 0 0\n0 0 0\n1 0 0\n0 1 0\n");
  ExpectInputError([&] { ReadSurfaceMap(off_no_faces); }, off_no_faces, "no faces");
  const std::string nothing = Write("none.ply",
                                    "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\n"
                                    "property float y\nproperty float z\nend_header\n");
  EXPECT_THROW(ReadSurfaceMap(nothing), InputError);
}

TEST_F(MapReaderTest, SomeZeroAreaTrianglesAreDroppedWithWarning) {
  const std::string path = Write("mixed.obj",
                                 "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 2 0 0\n"
                                 "f 1 2 3\nf 1 2 4\n");
  const SurfaceMap map = ReadSurfaceMap(path);
  EXPECT_EQ(map.triangles.size(), 1u);
  ASSERT_EQ(map.warnings.size(), 1u);
  EXPECT_NE(map.warnings[0].find("1 degenerate faces"), std::string::npos);
}

TEST_F(MapReaderTest, FaceIndicesOutOfRangeThrow) {
  const std::string ply = Write("bad.ply",
                                "ply\nformat ascii 1.0\nelement vertex 3\n"
                                "property float x\nproperty float y\nproperty float z\n"
                                "element face 1\nproperty list uchar int vertex_indices\n"
                                "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n");
  ExpectInputError([&] { ReadSurfaceMap(ply); }, ply, "refers to vertex 3");
  const std::string negative = Write("neg.ply",
                                     "ply\nformat ascii 1.0\nelement vertex 3\n"
                                     "property float x\nproperty float y\nproperty float z\n"
                                     "element face 1\nproperty list uchar int vertex_indices\n"
                                     "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 -1\n");
  EXPECT_THROW(ReadSurfaceMap(negative), InputError);
  const std::string obj = Write("bad.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n");
  ExpectInputError([&] { ReadSurfaceMap(obj); }, obj, "refers to vertex 3");
  const std::string off = Write("bad.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n");
  EXPECT_THROW(ReadSurfaceMap(off), InputError);
}

TEST_F(MapReaderTest, MalformedTextThrows) {
  const std::string xyz = Write("bad.xyz", "0 0 0\n1 2 three\n");
  ExpectInputError([&] { ReadSurfaceMap(xyz); }, xyz, "line 2");
  const std::string two = Write("two.xyz", "0 0\n");
  ExpectInputError([&] { ReadSurfaceMap(two); }, two, "at least x, y and z");
  const std::string obj = Write("junk.obj", "hello world\n");
  EXPECT_THROW(ReadSurfaceMap(obj), InputError);
  const std::string bt = Write("junk.bt", "# not an octomap\n");
  ExpectInputError([&] { ReadSurfaceMap(bt); }, bt, "OctoMap could not read");
}

// ---------------------------------------------------------------------------------------------
// Units and size

TEST_F(MapReaderTest, MillimetreMapIsRejectedUnlessScaled) {
  const std::string path = Write("mm.xyz", "0 0 0\n15000 8000 2500\n");
  ExpectInputError([&] { ReadSurfaceMap(path); }, path, "millimetres");
  MapReadOptions options;
  options.scale_to_m = 0.001;
  const SurfaceMap map = ReadSurfaceMap(path, options);
  EXPECT_TRUE(map.warnings.empty());
  ExpectBox(map, Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(15, 8, 2.5), 1e-12);
}

TEST_F(MapReaderTest, LargeOrIntegralExtentsWarn) {
  const SurfaceMap integral = ReadSurfaceMap(Write("int.xyz", "0 0 0\n400 300 25\n"));
  ASSERT_EQ(integral.warnings.size(), 1u);
  EXPECT_NE(integral.warnings[0].find("millimetres"), std::string::npos);
  const SurfaceMap large = ReadSurfaceMap(Write("big.xyz", "0 0 0\n1500.5 3.25 2\n"));
  ASSERT_EQ(large.warnings.size(), 1u);
  EXPECT_NE(large.warnings[0].find("check that it is in metres"), std::string::npos);
  const SurfaceMap small = ReadSurfaceMap(Write("small.xyz", "0 0 0\n20 10 3\n"));
  EXPECT_TRUE(small.warnings.empty());
}

TEST_F(MapReaderTest, TooManyPointsThrows) {
  MapReadOptions options;
  options.max_points = 2;
  const std::string path = Write("three.xyz", "0 0 0\n1 0 0\n0 1 0\n");
  ExpectInputError([&] { ReadSurfaceMap(path, options); }, path, "max_points");
}

TEST(MapReadOptionsTest, ValidateNamesTheBrokenField) {
  EXPECT_TRUE(MapReadOptions().Validate().ok());
  MapReadOptions options;
  options.max_extent_m = -1.0;
  EXPECT_NE(options.Validate().message().find("max_extent_m"), std::string::npos);
  options = MapReadOptions();
  options.scale_to_m = 0.0;
  EXPECT_NE(options.Validate().message().find("scale_to_m"), std::string::npos);
  options = MapReadOptions();
  options.max_points = 0;
  EXPECT_NE(options.Validate().message().find("max_points"), std::string::npos);
  options = MapReadOptions();
  options.warn_extent_m = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(options.Validate().code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace vantage
