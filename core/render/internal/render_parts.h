#pragma once

// The renderer's private parts, shared by its two writers (render_png.cc, render_svg.cc): the
// colours, the bitmap font, the layout of the picture and its legend. Not part of the
// library's interface.

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "core/render/render.h"

namespace vantage {
namespace render_internal {

struct Rgb {
  uint8_t r, g, b;
};

inline constexpr Rgb kWhite{255, 255, 255};
inline constexpr Rgb kBlack{0, 0, 0};
inline constexpr Rgb kMap{60, 60, 60};
inline constexpr Rgb kBoxFill{245, 150, 40};
inline constexpr Rgb kBoxEdge{120, 60, 0};
inline constexpr Rgb kTrack{140, 60, 180};
inline constexpr Rgb kPlanned{30, 90, 220};
inline constexpr Rgb kFlown{220, 30, 30};
inline constexpr Rgb kStart{0, 150, 0};
inline constexpr Rgb kExcluded{150, 180, 255};
// Mission review (render --diff).
inline constexpr Rgb kUnchanged{150, 150, 150};
inline constexpr Rgb kRemoved{215, 25, 28};
inline constexpr Rgb kAdded{0, 170, 80};
inline constexpr Rgb kMoved{245, 130, 0};
inline constexpr Rgb kOldPath{200, 200, 200};

inline constexpr int kTitleBandPx = 36;
inline constexpr int kLegendWidthPx = 300;
inline constexpr int kTextScale = 2;

// 5 x 7 glyphs, one byte a row, bit 4 the leftmost column. Lower case prints as upper case.
struct Glyph {
  char c;
  std::array<uint8_t, 7> rows;
};
inline constexpr Glyph kFont[] = {
    {'0', {0x0E, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0E}},
    {'1', {0x04, 0x0C, 0x04, 0x04, 0x04, 0x04, 0x0E}},
    {'2', {0x0E, 0x11, 0x01, 0x02, 0x04, 0x08, 0x1F}},
    {'3', {0x1F, 0x02, 0x04, 0x02, 0x01, 0x11, 0x0E}},
    {'4', {0x02, 0x06, 0x0A, 0x12, 0x1F, 0x02, 0x02}},
    {'5', {0x1F, 0x10, 0x1E, 0x01, 0x01, 0x11, 0x0E}},
    {'6', {0x06, 0x08, 0x10, 0x1E, 0x11, 0x11, 0x0E}},
    {'7', {0x1F, 0x01, 0x02, 0x04, 0x08, 0x08, 0x08}},
    {'8', {0x0E, 0x11, 0x11, 0x0E, 0x11, 0x11, 0x0E}},
    {'9', {0x0E, 0x11, 0x11, 0x0F, 0x01, 0x02, 0x0C}},
    {'A', {0x0E, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11}},
    {'B', {0x1E, 0x11, 0x11, 0x1E, 0x11, 0x11, 0x1E}},
    {'C', {0x0E, 0x11, 0x10, 0x10, 0x10, 0x11, 0x0E}},
    {'D', {0x1C, 0x12, 0x11, 0x11, 0x11, 0x12, 0x1C}},
    {'E', {0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x1F}},
    {'F', {0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x10}},
    {'G', {0x0E, 0x11, 0x10, 0x17, 0x11, 0x11, 0x0F}},
    {'H', {0x11, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11}},
    {'I', {0x0E, 0x04, 0x04, 0x04, 0x04, 0x04, 0x0E}},
    {'J', {0x07, 0x02, 0x02, 0x02, 0x02, 0x12, 0x0C}},
    {'K', {0x11, 0x12, 0x14, 0x18, 0x14, 0x12, 0x11}},
    {'L', {0x10, 0x10, 0x10, 0x10, 0x10, 0x10, 0x1F}},
    {'M', {0x11, 0x1B, 0x15, 0x15, 0x11, 0x11, 0x11}},
    {'N', {0x11, 0x11, 0x19, 0x15, 0x13, 0x11, 0x11}},
    {'O', {0x0E, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E}},
    {'P', {0x1E, 0x11, 0x11, 0x1E, 0x10, 0x10, 0x10}},
    {'Q', {0x0E, 0x11, 0x11, 0x11, 0x15, 0x12, 0x0D}},
    {'R', {0x1E, 0x11, 0x11, 0x1E, 0x14, 0x12, 0x11}},
    {'S', {0x0F, 0x10, 0x10, 0x0E, 0x01, 0x01, 0x1E}},
    {'T', {0x1F, 0x04, 0x04, 0x04, 0x04, 0x04, 0x04}},
    {'U', {0x11, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E}},
    {'V', {0x11, 0x11, 0x11, 0x11, 0x11, 0x0A, 0x04}},
    {'W', {0x11, 0x11, 0x11, 0x15, 0x15, 0x15, 0x0A}},
    {'X', {0x11, 0x11, 0x0A, 0x04, 0x0A, 0x11, 0x11}},
    {'Y', {0x11, 0x11, 0x11, 0x0A, 0x04, 0x04, 0x04}},
    {'Z', {0x1F, 0x01, 0x02, 0x04, 0x08, 0x10, 0x1F}},
    {'.', {0x00, 0x00, 0x00, 0x00, 0x00, 0x0C, 0x0C}},
    {'-', {0x00, 0x00, 0x00, 0x1F, 0x00, 0x00, 0x00}},
    {':', {0x00, 0x0C, 0x0C, 0x00, 0x0C, 0x0C, 0x00}},
    {'%', {0x18, 0x19, 0x02, 0x04, 0x08, 0x13, 0x03}},
    {'(', {0x02, 0x04, 0x08, 0x08, 0x08, 0x04, 0x02}},
    {')', {0x08, 0x04, 0x02, 0x02, 0x02, 0x04, 0x08}},
    {'/', {0x00, 0x01, 0x02, 0x04, 0x08, 0x10, 0x00}},
    {'+', {0x00, 0x04, 0x04, 0x1F, 0x04, 0x04, 0x00}},
    {',', {0x00, 0x00, 0x00, 0x00, 0x0C, 0x04, 0x08}},
    {'_', {0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x1F}},
    {'=', {0x00, 0x00, 0x1F, 0x00, 0x1F, 0x00, 0x00}},
    {'>', {0x08, 0x04, 0x02, 0x01, 0x02, 0x04, 0x08}},
};

inline const Glyph* FindGlyph(char c) {
  if (c >= 'a' && c <= 'z') c = static_cast<char>(c - 'a' + 'A');
  for (const Glyph& g : kFont) {
    if (g.c == c) return &g;
  }
  return nullptr;
}

// Heat-map colour of a covered fraction: red (0) -> yellow (0.5) -> green (1).
inline Rgb HeatColour(double f) {
  f = std::clamp(f, 0.0, 1.0);
  const Rgb a = f < 0.5 ? Rgb{215, 48, 39} : Rgb{254, 224, 139};
  const Rgb b = f < 0.5 ? Rgb{254, 224, 139} : Rgb{26, 152, 80};
  const double t = f < 0.5 ? 2.0 * f : 2.0 * f - 1.0;
  auto mix = [t](uint8_t x, uint8_t y) {
    return static_cast<uint8_t>(std::lround(x + t * (y - x)));
  };
  return {mix(a.r, b.r), mix(a.g, b.g), mix(a.b, b.b)};
}

inline Rgb Lighten(Rgb c, double keep) {
  auto l = [keep](uint8_t x) { return static_cast<uint8_t>(std::lround(255 - keep * (255 - x))); };
  return {l(c.r), l(c.g), l(c.b)};
}

inline std::string Hex(Rgb c) {
  char buf[8];
  std::snprintf(buf, sizeof(buf), "#%02x%02x%02x", c.r, c.g, c.b);
  return buf;
}

// Corners of a box footprint in the xy plane, counter-clockwise.
inline std::array<Eigen::Vector2d, 4> Footprint(const Eigen::Vector3d& c,
                                                const Eigen::Vector3d& size, double yaw) {
  const Eigen::Vector2d ex = 0.5 * size.x() * Eigen::Vector2d(std::cos(yaw), std::sin(yaw));
  const Eigen::Vector2d ey = 0.5 * size.y() * Eigen::Vector2d(-std::sin(yaw), std::cos(yaw));
  const Eigen::Vector2d o = c.head<2>();
  return {o - ex - ey, o + ex - ey, o + ex + ey, o - ex + ey};
}

// The picture's geometry: world xy -> pixel, plus which map triangles are drawn.
struct Layout {
  Eigen::Vector2d lo = Eigen::Vector2d::Zero(), hi = Eigen::Vector2d::Zero();
  double ppm = 1.0;
  int map_w = 1, map_h = 1;
  int width = 1, height = 1;
  std::vector<int> band_triangles;

  Eigen::Vector2d Px(const Eigen::Vector2d& p) const {
    return Eigen::Vector2d((p.x() - lo.x()) * ppm, kTitleBandPx + (hi.y() - p.y()) * ppm);
  }
  Eigen::Vector2d Px(const Eigen::Vector3d& p) const { return Px(Eigen::Vector2d(p.head<2>())); }
};

struct HeatCell {
  int covered = 0;
  int uncovered = 0;
  int excluded = 0;
};

inline std::map<std::pair<int, int>, HeatCell> HeatCells(const RenderScene& scene, double cell_m) {
  std::map<std::pair<int, int>, HeatCell> cells;
  const size_t n = std::min(scene.samples.size(), scene.sample_states.size());
  for (size_t i = 0; i < n; ++i) {
    const SampleState s = scene.sample_states[i];
    if (s == SampleState::kNotTarget) continue;
    const std::pair<int, int> key(static_cast<int>(std::floor(scene.samples[i].p_W.x() / cell_m)),
                                  static_cast<int>(std::floor(scene.samples[i].p_W.y() / cell_m)));
    HeatCell& c = cells[key];
    if (s == SampleState::kCovered) ++c.covered;
    if (s == SampleState::kUncovered) ++c.uncovered;
    if (s == SampleState::kExcluded) ++c.excluded;
  }
  return cells;
}

inline Layout MakeLayout(const RenderScene& scene, const RenderOptions& options) {
  Layout l;
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector2d hi = -lo;
  auto add = [&](const Eigen::Vector3d& p) {
    lo = lo.cwiseMin(p.head<2>());
    hi = hi.cwiseMax(p.head<2>());
  };
  for (size_t t = 0; t < scene.map_triangles.size(); ++t) {
    const Eigen::Vector3i& tri = scene.map_triangles[t];
    double zmin = std::numeric_limits<double>::infinity(), zmax = -zmin;
    for (int k = 0; k < 3; ++k) {
      zmin = std::min(zmin, scene.map_vertices_W[tri[k]].z());
      zmax = std::max(zmax, scene.map_vertices_W[tri[k]].z());
    }
    for (int k = 0; k < 3; ++k) add(scene.map_vertices_W[tri[k]]);
    // Thin horizontal faces (wall tops) are drawn at any height so that walls show filled; wide
    // ones (floors, roofs, ceilings) only inside the band, so they never hide the inside.
    const Eigen::Vector3d& a = scene.map_vertices_W[tri[0]];
    const Eigen::Vector3d& b = scene.map_vertices_W[tri[1]];
    const Eigen::Vector3d& c = scene.map_vertices_W[tri[2]];
    const double area2 = (b - a).cross(c - a).norm();
    const double longest = std::max({(b - a).norm(), (c - b).norm(), (a - c).norm()});
    const bool thin = longest > 0.0 && area2 / longest <= options.thin_face_m;
    if (thin || (zmax >= options.band_min_z_m && zmin <= options.band_max_z_m)) {
      l.band_triangles.push_back(static_cast<int>(t));
    }
  }
  for (const auto& b : scene.static_boxes) {
    for (const auto& c : Footprint(b.center_W, b.size_m, b.yaw_rad)) add({c.x(), c.y(), 0.0});
  }
  for (const auto& m : scene.moving_boxes)
    for (const auto& w : m.waypoints_W) add(w);
  for (const auto& p : scene.planned_path_W) add(p);
  for (const auto& p : scene.flown_path_W) add(p);
  for (const auto& v : scene.viewpoints) add(v.p_W);
  for (const auto& s : scene.samples) add(s.p_W);
  for (const auto* set : {&scene.diff.unchanged, &scene.diff.removed, &scene.diff.added})
    for (const auto& v : *set) add(v.p_W);
  for (const auto& [a, b] : scene.diff.moved) {
    add(a.p_W);
    add(b.p_W);
  }
  for (const auto& p : scene.diff.old_path_W) add(p);
  if (scene.has_start) add(scene.start_W);
  if (!(lo.x() <= hi.x())) {
    lo.setZero();
    hi = Eigen::Vector2d::Ones();
  }
  l.lo = lo - Eigen::Vector2d::Constant(options.margin_m);
  l.hi = hi + Eigen::Vector2d::Constant(options.margin_m);
  const Eigen::Vector2d extent = l.hi - l.lo;
  l.ppm = std::min(options.pixels_per_m, options.max_image_px / extent.maxCoeff());
  l.map_w = std::max(1, static_cast<int>(std::ceil(extent.x() * l.ppm)));
  l.map_h = std::max(1, static_cast<int>(std::ceil(extent.y() * l.ppm)));
  l.width = l.map_w + kLegendWidthPx;
  l.height = std::max(l.map_h + kTitleBandPx, kTitleBandPx + 420);
  return l;
}

// The scale bar length: 1, 2 or 5 times a power of ten, about a fifth of the map width.
inline double ScaleBarLength(const Layout& l) {
  const double target = 0.2 * (l.hi.x() - l.lo.x());
  const double p = std::pow(10.0, std::floor(std::log10(std::max(target, 1e-3))));
  for (double m : {5.0, 2.0, 1.0}) {
    if (m * p <= target) return m * p;
  }
  return p;
}

inline std::string LengthLabel(double m) {
  char buf[32];
  if (m >= 1.0) {
    std::snprintf(buf, sizeof(buf), "%g M", m);
  } else {
    std::snprintf(buf, sizeof(buf), "%g CM", m * 100.0);
  }
  return buf;
}

struct LegendEntry {
  std::string label;
  Rgb colour;
  int kind;  // 0 line, 1 filled box, 2 dot with arrow, 3 dashed line, 4 square, 5 move arrow
};

inline std::vector<LegendEntry> Legend(const RenderScene& scene, const Layout& l) {
  std::vector<LegendEntry> e;
  if (!l.band_triangles.empty()) e.push_back({"reference map", kMap, 0});
  if (!scene.static_boxes.empty()) e.push_back({"unforeseen box", kBoxFill, 1});
  if (!scene.moving_boxes.empty()) e.push_back({"person track", kTrack, 3});
  if (!scene.planned_path_W.empty()) e.push_back({"planned path", kPlanned, 0});
  if (!scene.viewpoints.empty()) e.push_back({"viewpoint + yaw", kPlanned, 2});
  if (!scene.flown_path_W.empty()) e.push_back({"flown path", kFlown, 0});
  if (!scene.diff.old_path_W.empty()) e.push_back({"old path", kOldPath, 3});
  if (!scene.diff.unchanged.empty()) e.push_back({"unchanged viewpoint", kUnchanged, 2});
  if (!scene.diff.removed.empty()) e.push_back({"removed viewpoint", kRemoved, 2});
  if (!scene.diff.added.empty()) e.push_back({"added viewpoint", kAdded, 2});
  if (!scene.diff.moved.empty()) e.push_back({"moved: old -> new", kMoved, 5});
  if (scene.has_start) e.push_back({"start", kStart, 4});
  return e;
}

}  // namespace render_internal
}  // namespace vantage
