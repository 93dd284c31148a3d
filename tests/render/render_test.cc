#include "core/render/render.h"

#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "core/common/angles.h"
#include "formats/picture_files.h"
#include "tests/sim/test_worlds.h"

namespace vantage {
namespace {

namespace fs = std::filesystem;

uint32_t BigEndian32(const std::string& s, size_t at) {
  return (static_cast<uint32_t>(static_cast<uint8_t>(s[at])) << 24) |
         (static_cast<uint32_t>(static_cast<uint8_t>(s[at + 1])) << 16) |
         (static_cast<uint32_t>(static_cast<uint8_t>(s[at + 2])) << 8) |
         static_cast<uint32_t>(static_cast<uint8_t>(s[at + 3]));
}

std::string ReadAll(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

RenderScene RoomScene() {
  const WorldDescription d = testing::Room();
  RenderScene scene;
  scene.title = "room test";
  scene.map_vertices_W = d.vertices_W;
  scene.map_triangles = d.triangles;
  OrientedBox box;
  box.center_W = {5, 3, 0.5};
  box.yaw_rad = 0.4;
  scene.static_boxes.push_back(box);
  MovingBox person;
  person.waypoints_W = {{2, 1, 0}, {2, 5, 0}};
  scene.moving_boxes.push_back(person);
  scene.planned_path_W = {{1, 1, 1}, {9, 1, 1}, {9, 5, 1}};
  scene.flown_path_W = {{1, 1.1, 1}, {9, 1.2, 1}, {8.9, 5, 1}};
  scene.viewpoints = {{{3, 1, 1}, -kPi / 2}, {{9, 3, 1}, 0.0}};
  scene.has_start = true;
  scene.start_W = {1, 1, 1};
  scene.samples = {
      {{5, 0, 1}, {0, 1, 0}, 0}, {{5, 6, 1}, {0, -1, 0}, 1}, {{0, 3, 1}, {1, 0, 0}, 2}};
  scene.sample_states = {SampleState::kCovered, SampleState::kUncovered, SampleState::kExcluded};
  return scene;
}

TEST(RenderTest, PngHasSignatureAndIhdrSize) {
  const RenderScene scene = RoomScene();
  RenderOptions options;
  const RgbImage img = RenderTopDown(scene, options);
  // 10.4 m + 2 m margin at 40 px/m, plus the legend panel.
  EXPECT_EQ(img.width, static_cast<int>(std::ceil(12.4 * 40)) + 300);
  EXPECT_GT(img.height, static_cast<int>(8.4 * 40));
  const fs::path dir = fs::path(VANTAGE_BINARY_DIR) / "tests_sim_out";
  fs::create_directories(dir);
  const fs::path png = dir / "room.png";
  WriteTopDownPng(png.string(), scene, options);
  const std::string bytes = ReadAll(png);
  ASSERT_GT(bytes.size(), 33u);
  EXPECT_EQ(bytes.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  EXPECT_EQ(bytes.substr(12, 4), "IHDR");
  EXPECT_EQ(BigEndian32(bytes, 16), static_cast<uint32_t>(img.width));
  EXPECT_EQ(BigEndian32(bytes, 20), static_cast<uint32_t>(img.height));
  EXPECT_EQ(bytes[24], 8);  // Bit depth.
  EXPECT_EQ(bytes[25], 2);  // RGB.
  EXPECT_EQ(bytes.substr(bytes.size() - 8, 4), "IEND");
  // Deterministic.
  EXPECT_EQ(EncodePng(RenderTopDown(scene, options)), bytes);
}

TEST(RenderTest, PixelsShowTheLayers) {
  const RenderScene scene = RoomScene();
  const RgbImage img = RenderTopDown(scene);
  auto at = [&](double x, double y) {
    // World -> pixel as the renderer lays it out: lo = (-1.2, -1.2), 40 px/m, 36 px title.
    const int px = static_cast<int>((x + 1.2) * 40), py = static_cast<int>(36 + (7.2 - y) * 40);
    const size_t i = (static_cast<size_t>(py) * img.width + px) * 3;
    return std::array<int, 3>{img.rgb[i], img.rgb[i + 1], img.rgb[i + 2]};
  };
  EXPECT_EQ(at(5.0, 3.0), (std::array<int, 3>{245, 150, 40}));   // The box.
  EXPECT_EQ(at(-0.1, 3.0), (std::array<int, 3>{60, 60, 60}));    // The west wall.
  EXPECT_EQ(at(5.0, 4.5), (std::array<int, 3>{255, 255, 255}));  // Empty floor.
}

TEST(RenderTest, SvgAndPly) {
  const RenderScene scene = RoomScene();
  const std::string svg = RenderTopDownSvg(scene);
  EXPECT_EQ(svg.rfind("<?xml", 0), 0u);
  EXPECT_NE(svg.find("<svg xmlns=\"http://www.w3.org/2000/svg\""), std::string::npos);
  EXPECT_NE(svg.find("</svg>\n"), std::string::npos);
  for (const char* id :
       {"id=\"map\"", "id=\"static_obstacles\"", "id=\"dynamic_obstacles\"", "id=\"planned_path\"",
        "id=\"flown_path\"", "id=\"viewpoints\"", "id=\"coverage\"", "id=\"legend\"",
        "id=\"scale_bar\"", "id=\"north_arrow\""}) {
    EXPECT_NE(svg.find(id), std::string::npos) << id;
  }
  size_t opens = 0, pos = 0;
  while ((pos = svg.find("<g", pos)) != std::string::npos) ++opens, ++pos;
  size_t closes = 0;
  pos = 0;
  while ((pos = svg.find("</g>", pos)) != std::string::npos) ++closes, ++pos;
  EXPECT_EQ(opens, closes);
  const std::string ply = CoveragePly(scene.samples, scene.sample_states);
  EXPECT_EQ(ply.rfind("ply\nformat ascii 1.0\n", 0), 0u);
  EXPECT_NE(ply.find("element vertex 3\n"), std::string::npos);
  EXPECT_NE(ply.find(" 0 170 60 3\n"), std::string::npos);
  EXPECT_NE(ply.find(" 220 20 20 2\n"), std::string::npos);
  EXPECT_NE(ply.find(" 40 90 255 1\n"), std::string::npos);
}

TEST(RenderTest, MissionScene) {
  Mission m;
  m.start_p_W = {1, 1, 1};
  Viewpoint v;
  v.id = ViewpointId(0);
  v.p_W = {2, 2, 1};
  v.yaw_rad = 1.0;
  m.viewpoints.push_back(v);
  Leg leg;
  leg.to = ViewpointId(0);
  leg.path_W = {{1, 1, 1}, {2, 2, 1}};
  m.legs.push_back(leg);
  const WorldDescription d = testing::Room();
  const RenderScene scene = SceneFromMission(m, d.vertices_W, d.triangles);
  EXPECT_EQ(scene.viewpoints.size(), 1u);
  EXPECT_EQ(scene.planned_path_W.size(), 2u);
  EXPECT_TRUE(scene.has_start);
  EXPECT_GT(RenderTopDown(scene).width, 0);
  RenderOptions bad;
  bad.heat_cell_m = 0.0;
  EXPECT_FALSE(bad.Validate().ok());
}

}  // namespace
}  // namespace vantage
