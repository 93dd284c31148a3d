#include "formats/mesh_header.h"

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "core/common/errors.h"
#include "formats/map_reader.h"

namespace vantage {
namespace {

namespace fs = std::filesystem;

std::string WriteTemp(const std::string& name, const std::string& bytes) {
  const fs::path dir = fs::temp_directory_path() / "vantage_mesh_header_test";
  fs::create_directories(dir);
  std::ofstream(dir / name, std::ios::binary) << bytes;
  return (dir / name).string();
}

// The message of the InputError `check` throws on `bytes`, or "" when it accepts them.
template <typename Check>
std::string Refusal(Check check, const std::string& name, const std::string& bytes) {
  try {
    check(WriteTemp(name, bytes), 1000);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

const char kTetraPly[] =
    "ply\nformat ascii 1.0\ncomment a tetrahedron\nelement vertex 4\nproperty float x\n"
    "property float y\nproperty float z\nelement face 4\n"
    "property list uchar int vertex_indices\nend_header\n"
    "0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";

TEST(MeshHeaderTest, PlyHeadersAreCheckedBeforePclSeesThem) {
  EXPECT_EQ(Refusal(CheckPlyHeader, "ok.ply", kTetraPly), "");
  std::string ply = kTetraPly;
  // A count PCL cannot allocate (it terminated the process), or that the data cannot hold.
  std::string huge = ply;
  huge.replace(huge.find("vertex 4"), 8, "vertex 99999999999");
  EXPECT_NE(Refusal(CheckPlyHeader, "huge.ply", huge).find("count from 0 to 1000"),
            std::string::npos);
  std::string lying = ply;
  lying.replace(lying.find("face 4"), 6, "face 400");
  EXPECT_NE(Refusal(CheckPlyHeader, "lying.ply", lying).find("truncated"), std::string::npos);
  std::string negative = ply;
  negative.replace(negative.find("face 4"), 6, "face -8");
  EXPECT_NE(Refusal(CheckPlyHeader, "neg.ply", negative).find("element NAME COUNT"),
            std::string::npos);
  std::string keyword = ply;
  keyword.replace(keyword.find("property float y"), 16, "propXrty float y");
  EXPECT_NE(Refusal(CheckPlyHeader, "kw.ply", keyword).find("unknown keyword"), std::string::npos);
  EXPECT_NE(Refusal(CheckPlyHeader, "noend.ply", "ply\nformat ascii 1.0\nelement vertex 1\n")
                .find("no end_header"),
            std::string::npos);
  EXPECT_NE(Refusal(CheckPlyHeader, "notply.ply", "solid x\n").find("not a PLY file"),
            std::string::npos);
  // The second PLY find: a list among the vertex properties made PCL assert (SIGABRT).
  EXPECT_NE(Refusal(CheckPlyHeader, "vlist.ply",
                    "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n"
                    "property list uchar int vertex_indices\nend_header\n0 3 0 1 2\n")
                .find("belong to the face element"),
            std::string::npos);
}

TEST(MeshHeaderTest, OffCountsAreWholeNumbersTheFileCanHold) {
  const std::string tetra =
      "OFF\n# comment\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
  EXPECT_EQ(Refusal(CheckOffHeader, "ok.off", tetra), "");
  EXPECT_EQ(Refusal(CheckOffHeader, "one_line.off", "COFF 1 0 0\n0 0 0 1 1 1 1\n"), "");
  // The fuzzer's input: 343 faces claimed, one line of data whose first number (a face's
  // vertex count, 10^33) CGAL's scanner cast from double to size_t.
  EXPECT_NE(Refusal(CheckOffHeader, "e33.off", "OFF\n0\n0343 2\n   99999999999999999999 2\n")
                .find("truncated"),
            std::string::npos);
  EXPECT_NE(Refusal(CheckOffHeader, "huge.off", "OFF\n99999999999999999999 1 0\n")
                .find("not whole numbers"),
            std::string::npos);
  EXPECT_NE(Refusal(CheckOffHeader, "float.off", "OFF\n4.5 4 0\n").find("not whole numbers"),
            std::string::npos);
  EXPECT_NE(Refusal(CheckOffHeader, "lying.off", "OFF\n900 4 0\n0 0 0\n").find("truncated"),
            std::string::npos);
  EXPECT_NE(Refusal(CheckOffHeader, "short.off", "OFF\n4 4\n").find("ends before"),
            std::string::npos);
  EXPECT_NE(Refusal(CheckOffHeader, "ply.off", "ply\n").find("not an OFF file"), std::string::npos);
}

TEST(MeshHeaderTest, OffFilesAreReadLineByLine) {
  // Colours after the coordinates and after the indices (COFF) are ignored.
  const OffMesh m =
      ReadOffFile(WriteTemp("c.off",
                            "COFF\n3 1 0\n0 0 0 1 0 0 1\n1 0 0 0 1 0 1\n0 1 0 0 0 1 1\n"
                            "3 0 1 2 255 0 0\n"),
                  1000);
  ASSERT_EQ(m.points.size(), 3u);
  EXPECT_EQ(m.points[1], (std::array<double, 3>{1, 0, 0}));
  ASSERT_EQ(m.faces.size(), 1u);
  EXPECT_EQ(m.faces[0], (std::vector<int64_t>{0, 1, 2}));
  auto refusal = [](const std::string& name, const std::string& bytes) {
    try {
      ReadOffFile(WriteTemp(name, bytes), 1000);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const std::string v3 = "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n";
  // The second fuzzer find: a face's vertex count of 8.9e56, which CGAL cast to size_t.
  EXPECT_NE(refusal("fc.off", v3 + "888888888888888888888888888888888888888880 0 1 2\n")
                .find("vertex count from 1"),
            std::string::npos);
  EXPECT_NE(refusal("fi.off", v3 + "3 0 1 3\n").find("refers to vertex \"3\""), std::string::npos);
  EXPECT_NE(refusal("fv.off", "OFF\n3 1 0\n0 0 0\n1 0 nan\n0 1 0\n3 0 1 2\n")
                .find("three finite coordinates"),
            std::string::npos);
  EXPECT_NE(refusal("ft.off", v3).find("truncated"), std::string::npos);
  EXPECT_NE(refusal("fb.off", "OFF BINARY\n1 0 0\n" + std::string(12, '\0')).find("not supported"),
            std::string::npos);
}

// Every input a fuzzer found (tests/fuzz/regressions) ends in an InputError, not a crash.
TEST(MeshHeaderTest, TheFuzzersCrashersAreRefused) {
  const fs::path dir = fs::path(VANTAGE_SOURCE_DIR) / "tests/fuzz/regressions";
  int n = 0;
  for (const char* kind : {"ply", "pcd", "off"}) {
    for (const auto& e : fs::directory_iterator(dir / kind)) {
      ++n;
      EXPECT_THROW(ReadSurfaceMap(e.path().string()), InputError) << e.path();
    }
  }
  EXPECT_GE(n, 5);
}

}  // namespace
}  // namespace vantage
