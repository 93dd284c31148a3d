#pragma once

// Helpers shared by map_reader_test.cc and map_reader_errors_test.cc.

#include "formats/map_reader.h"

#include <octomap/ColorOcTree.h>
#include <octomap/OcTree.h>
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
#include "core/common/angles.h"
#include "core/common/errors.h"
#include "tests/support/shared_data.h"

#include <gtest/gtest.h>

namespace vantage {
namespace map_reader_test {

namespace fs = std::filesystem;

inline std::string SharedMap(const std::string& name) {
  return std::string(VANTAGE_SHARED_DIR) + "/maps/" + name;
}

inline std::string SampleMap(const std::string& name) {
  return std::string(VANTAGE_SOURCE_DIR) + "/samples/" + name;
}

/// A scratch folder unique to the running test, removed with the fixture.
class MapReaderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           (std::string("vantage_map_reader_") + info->test_suite_name() + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string Write(const std::string& name, const std::string& bytes) const {
    const std::string path = (dir_ / name).string();
    std::ofstream out(path, std::ios::binary);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    return path;
  }

  /// The first `bytes` bytes of a shared file, written under `name`.
  std::string Truncated(const std::string& shared_name, size_t bytes, const std::string& name) {
    std::ifstream in(SharedMap(shared_name), std::ios::binary);
    std::string content((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    return Write(name, content.substr(0, bytes));
  }

  fs::path dir_;
};

template <typename T>
inline void Append(std::string* bytes, T value) {
  char raw[sizeof(T)];
  std::memcpy(raw, &value, sizeof(T));
  bytes->append(raw, sizeof(T));
}

/// Expects `read` to throw InputError naming `path` with a message containing `fragment`.
template <typename Fn>
inline void ExpectInputError(Fn&& read, const std::string& path, const std::string& fragment) {
  try {
    read();
    ADD_FAILURE() << "expected InputError containing \"" << fragment << "\"";
  } catch (const InputError& error) {
    EXPECT_EQ(error.file(), path);
    EXPECT_NE(std::string(error.what()).find(fragment), std::string::npos)
        << "message: " << error.what();
  }
}

inline void ExpectBox(const SurfaceMap& map, const Eigen::Vector3d& min_W,
                      const Eigen::Vector3d& max_W, double tolerance) {
  for (int axis = 0; axis < 3; ++axis) {
    EXPECT_NEAR(map.min_W[axis], min_W[axis], tolerance) << "min axis " << axis;
    EXPECT_NEAR(map.max_W[axis], max_W[axis], tolerance) << "max axis " << axis;
  }
}

/// Signed volume by the divergence theorem; positive when normals point out of the solid.
inline double SignedVolume(const SurfaceMap& map) {
  double volume = 0.0;
  for (const Eigen::Vector3i& t : map.triangles) {
    volume += map.points_W[t[0]].dot(map.points_W[t[1]].cross(map.points_W[t[2]])) / 6.0;
  }
  return volume;
}

// ---------------------------------------------------------------------------------------------
// The shared maps (counts and boxes from /work/shared/maps/README.md)

struct SharedCase {
  const char* file;
  MapKind kind;
  size_t points;
  size_t triangles;
  Eigen::Vector3d min_W;
  Eigen::Vector3d max_W;
};

class SharedMapTest : public ::testing::TestWithParam<SharedCase> {};

}  // namespace map_reader_test
}  // namespace vantage
