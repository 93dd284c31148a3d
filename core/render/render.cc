#include "core/render/render.h"

#include <png.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <sstream>

namespace vantage {
namespace {

struct Rgb {
  uint8_t r, g, b;
};

constexpr Rgb kWhite{255, 255, 255};
constexpr Rgb kBlack{0, 0, 0};
constexpr Rgb kMap{60, 60, 60};
constexpr Rgb kBoxFill{245, 150, 40};
constexpr Rgb kBoxEdge{120, 60, 0};
constexpr Rgb kTrack{140, 60, 180};
constexpr Rgb kPlanned{30, 90, 220};
constexpr Rgb kFlown{220, 30, 30};
constexpr Rgb kStart{0, 150, 0};
constexpr Rgb kExcluded{150, 180, 255};
// Mission review (render --diff).
constexpr Rgb kUnchanged{150, 150, 150};
constexpr Rgb kRemoved{215, 25, 28};
constexpr Rgb kAdded{0, 170, 80};
constexpr Rgb kMoved{245, 130, 0};
constexpr Rgb kOldPath{200, 200, 200};

constexpr int kTitleBandPx = 36;
constexpr int kLegendWidthPx = 300;
constexpr int kTextScale = 2;

// 5 x 7 glyphs, one byte a row, bit 4 the leftmost column. Lower case prints as upper case.
struct Glyph {
  char c;
  std::array<uint8_t, 7> rows;
};
constexpr Glyph kFont[] = {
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

const Glyph* FindGlyph(char c) {
  if (c >= 'a' && c <= 'z') c = static_cast<char>(c - 'a' + 'A');
  for (const Glyph& g : kFont) {
    if (g.c == c) return &g;
  }
  return nullptr;
}

// Heat-map colour of a covered fraction: red (0) -> yellow (0.5) -> green (1).
Rgb HeatColour(double f) {
  f = std::clamp(f, 0.0, 1.0);
  const Rgb a = f < 0.5 ? Rgb{215, 48, 39} : Rgb{254, 224, 139};
  const Rgb b = f < 0.5 ? Rgb{254, 224, 139} : Rgb{26, 152, 80};
  const double t = f < 0.5 ? 2.0 * f : 2.0 * f - 1.0;
  auto mix = [t](uint8_t x, uint8_t y) {
    return static_cast<uint8_t>(std::lround(x + t * (y - x)));
  };
  return {mix(a.r, b.r), mix(a.g, b.g), mix(a.b, b.b)};
}

Rgb Lighten(Rgb c, double keep) {
  auto l = [keep](uint8_t x) { return static_cast<uint8_t>(std::lround(255 - keep * (255 - x))); };
  return {l(c.r), l(c.g), l(c.b)};
}

std::string Hex(Rgb c) {
  char buf[8];
  std::snprintf(buf, sizeof(buf), "#%02x%02x%02x", c.r, c.g, c.b);
  return buf;
}

// Corners of a box footprint in the xy plane, counter-clockwise.
std::array<Eigen::Vector2d, 4> Footprint(const Eigen::Vector3d& c, const Eigen::Vector3d& size,
                                         double yaw) {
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

std::map<std::pair<int, int>, HeatCell> HeatCells(const RenderScene& scene, double cell_m) {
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

Layout MakeLayout(const RenderScene& scene, const RenderOptions& options) {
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
double ScaleBarLength(const Layout& l) {
  const double target = 0.2 * (l.hi.x() - l.lo.x());
  const double p = std::pow(10.0, std::floor(std::log10(std::max(target, 1e-3))));
  for (double m : {5.0, 2.0, 1.0}) {
    if (m * p <= target) return m * p;
  }
  return p;
}

std::string LengthLabel(double m) {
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

std::vector<LegendEntry> Legend(const RenderScene& scene, const Layout& l) {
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

// ---- Raster drawing ----

class Canvas {
 public:
  explicit Canvas(RgbImage* img) : img_(img) {}

  void Blend(int x, int y, Rgb c, double alpha = 1.0) {
    if (x < 0 || y < 0 || x >= img_->width || y >= img_->height) return;
    uint8_t* p = &img_->rgb[(static_cast<size_t>(y) * img_->width + x) * 3];
    p[0] = static_cast<uint8_t>(std::lround(p[0] + alpha * (c.r - p[0])));
    p[1] = static_cast<uint8_t>(std::lround(p[1] + alpha * (c.g - p[1])));
    p[2] = static_cast<uint8_t>(std::lround(p[2] + alpha * (c.b - p[2])));
  }

  void FillRect(double x0, double y0, double x1, double y1, Rgb c) {
    for (int y = static_cast<int>(std::floor(std::min(y0, y1)));
         y < static_cast<int>(std::ceil(std::max(y0, y1))); ++y)
      for (int x = static_cast<int>(std::floor(std::min(x0, x1)));
           x < static_cast<int>(std::ceil(std::max(x0, x1))); ++x)
        Blend(x, y, c);
  }

  // Fills a convex polygon (pixel centres inside all edges, either winding).
  void FillConvex(const std::vector<Eigen::Vector2d>& poly, Rgb c) {
    Eigen::Vector2d lo = poly[0], hi = poly[0];
    for (const auto& p : poly) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    double area = 0.0;
    for (size_t i = 0; i < poly.size(); ++i) {
      const auto& a = poly[i];
      const auto& b = poly[(i + 1) % poly.size()];
      area += a.x() * b.y() - b.x() * a.y();
    }
    const double sign = area >= 0.0 ? 1.0 : -1.0;
    for (int y = std::max(0, static_cast<int>(std::floor(lo.y())));
         y <= std::min(img_->height - 1, static_cast<int>(std::ceil(hi.y()))); ++y) {
      for (int x = std::max(0, static_cast<int>(std::floor(lo.x())));
           x <= std::min(img_->width - 1, static_cast<int>(std::ceil(hi.x()))); ++x) {
        const Eigen::Vector2d q(x + 0.5, y + 0.5);
        bool inside = true;
        for (size_t i = 0; i < poly.size() && inside; ++i) {
          const auto& a = poly[i];
          const auto& b = poly[(i + 1) % poly.size()];
          const double cr = (b.x() - a.x()) * (q.y() - a.y()) - (b.y() - a.y()) * (q.x() - a.x());
          if (sign * cr < 0.0) inside = false;
        }
        if (inside) Blend(x, y, c);
      }
    }
  }

  // A segment of the given width (pixels), with round caps.
  void Line(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double width, Rgb c) {
    const double r = 0.5 * width;
    const Eigen::Vector2d lo = a.cwiseMin(b) - Eigen::Vector2d::Constant(r + 1);
    const Eigen::Vector2d hi = a.cwiseMax(b) + Eigen::Vector2d::Constant(r + 1);
    const Eigen::Vector2d ab = b - a;
    const double len_sq = ab.squaredNorm();
    for (int y = std::max(0, static_cast<int>(lo.y()));
         y <= std::min(img_->height - 1, static_cast<int>(hi.y())); ++y) {
      for (int x = std::max(0, static_cast<int>(lo.x()));
           x <= std::min(img_->width - 1, static_cast<int>(hi.x())); ++x) {
        const Eigen::Vector2d q(x + 0.5, y + 0.5);
        const double t = len_sq > 0.0 ? std::clamp((q - a).dot(ab) / len_sq, 0.0, 1.0) : 0.0;
        const double d = (q - (a + t * ab)).norm();
        if (d <= r) {
          Blend(x, y, c);
        } else if (d <= r + 1.0) {
          Blend(x, y, c, r + 1.0 - d);  // Anti-aliased rim.
        }
      }
    }
  }

  void Dashed(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double width, double dash,
              Rgb c) {
    const double len = (b - a).norm();
    if (len <= 0.0) return;
    for (double s = 0.0; s < len; s += 2.0 * dash) {
      Line(a + (b - a) * (s / len), a + (b - a) * (std::min(len, s + dash) / len), width, c);
    }
  }

  void Text(int x, int y, const std::string& text, Rgb c, int scale = kTextScale) {
    for (char ch : text) {
      const Glyph* g = FindGlyph(ch);
      if (g) {
        for (int row = 0; row < 7; ++row)
          for (int col = 0; col < 5; ++col)
            if (g->rows[row] & (0x10 >> col))
              FillRect(x + col * scale, y + row * scale, x + (col + 1) * scale,
                       y + (row + 1) * scale, c);
      }
      x += 6 * scale;
    }
  }

 private:
  RgbImage* img_;
};

void Arrow(Canvas& cv, const Eigen::Vector2d& from, const Eigen::Vector2d& to, double width,
           Rgb c) {
  cv.Line(from, to, width, c);
  const Eigen::Vector2d d = (to - from).normalized();
  const Eigen::Vector2d n(-d.y(), d.x());
  const double head = std::max(5.0, 3.0 * width);
  cv.FillConvex(
      {to + d * 0.5 * head, to - d * head + n * 0.6 * head, to - d * head - n * 0.6 * head}, c);
}

void PngWrite(png_structp png, png_bytep data, png_size_t length) {
  auto* out = static_cast<std::string*>(png_get_io_ptr(png));
  out->append(reinterpret_cast<const char*>(data), length);
}
void PngFlush(png_structp) {}

std::string XmlEscape(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '&':
        out += "&amp;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.2f", v);
  return buf;
}

}  // namespace

Status RenderOptions::Validate() const {
  if (!(pixels_per_m > 0.0) || !std::isfinite(pixels_per_m)) {
    return Status::InvalidArgument("pixels_per_m must be positive");
  }
  if (max_image_px < 64 || max_image_px > 20000) {
    return Status::InvalidArgument("max_image_px must be between 64 and 20000");
  }
  if (!(margin_m >= 0.0) || !std::isfinite(margin_m)) {
    return Status::InvalidArgument("margin_m must be finite and >= 0");
  }
  if (!(heat_cell_m > 0.0) || !std::isfinite(heat_cell_m)) {
    return Status::InvalidArgument("heat_cell_m must be positive");
  }
  if (!(thin_face_m >= 0.0) || !std::isfinite(thin_face_m)) {
    return Status::InvalidArgument("thin_face_m must be finite and >= 0");
  }
  if (!(band_max_z_m >= band_min_z_m)) {
    return Status::InvalidArgument("band_max_z_m must be >= band_min_z_m");
  }
  return Status::Ok();
}

RgbImage RenderTopDown(const RenderScene& scene, const RenderOptions& options) {
  const Layout l = MakeLayout(scene, options);
  RgbImage img;
  img.width = l.width;
  img.height = l.height;
  img.rgb.assign(static_cast<size_t>(img.width) * img.height * 3, 255);
  Canvas cv(&img);

  // Heat map, drawn light so that the geometry stays readable on top.
  const auto cells = HeatCells(scene, options.heat_cell_m);
  for (const auto& [key, cell] : cells) {
    const int seen = cell.covered + cell.uncovered;
    const Rgb c =
        seen > 0 ? Lighten(HeatColour(static_cast<double>(cell.covered) / seen), 0.75) : kExcluded;
    const Eigen::Vector2d a = l.Px(
        Eigen::Vector2d(key.first * options.heat_cell_m, (key.second + 1) * options.heat_cell_m));
    const Eigen::Vector2d b = l.Px(
        Eigen::Vector2d((key.first + 1) * options.heat_cell_m, key.second * options.heat_cell_m));
    cv.FillRect(a.x(), a.y(), b.x(), b.y(), c);
  }
  // Map: filled footprints of non-vertical triangles, edges of the vertical ones.
  for (int t : l.band_triangles) {
    const Eigen::Vector3i& tri = scene.map_triangles[t];
    std::vector<Eigen::Vector2d> poly;
    for (int k = 0; k < 3; ++k) poly.push_back(l.Px(scene.map_vertices_W[tri[k]]));
    const double area2 = std::abs((poly[1] - poly[0]).x() * (poly[2] - poly[0]).y() -
                                  (poly[1] - poly[0]).y() * (poly[2] - poly[0]).x());
    if (area2 > 1.0) cv.FillConvex(poly, kMap);
    for (int k = 0; k < 3; ++k) cv.Line(poly[k], poly[(k + 1) % 3], 1.5, kMap);
  }
  for (const auto& b : scene.static_boxes) {
    std::vector<Eigen::Vector2d> poly;
    for (const auto& c : Footprint(b.center_W, b.size_m, b.yaw_rad)) poly.push_back(l.Px(c));
    cv.FillConvex(poly, kBoxFill);
    for (int k = 0; k < 4; ++k) cv.Line(poly[k], poly[(k + 1) % 4], 2.0, kBoxEdge);
  }
  for (const auto& m : scene.moving_boxes) {
    const size_t n = m.waypoints_W.size();
    for (size_t i = 0; i + 1 < n; ++i) {
      cv.Dashed(l.Px(m.waypoints_W[i]), l.Px(m.waypoints_W[i + 1]), 2.0, 8.0, kTrack);
    }
    if (m.loop && n > 2)
      cv.Dashed(l.Px(m.waypoints_W[n - 1]), l.Px(m.waypoints_W[0]), 2.0, 8.0, kTrack);
    if (n > 0) {
      std::vector<Eigen::Vector2d> poly;
      for (const auto& c : Footprint(m.waypoints_W[0], m.size_m, 0.0)) poly.push_back(l.Px(c));
      cv.FillConvex(poly, kTrack);
    }
  }
  for (size_t i = 0; i + 1 < scene.planned_path_W.size(); ++i) {
    cv.Line(l.Px(scene.planned_path_W[i]), l.Px(scene.planned_path_W[i + 1]), 2.0, kPlanned);
  }
  const double arrow_px = std::max(10.0, 0.6 * l.ppm);
  for (const auto& v : scene.viewpoints) {
    const Eigen::Vector2d p = l.Px(v.p_W);
    const Eigen::Vector2d tip =
        p + arrow_px * Eigen::Vector2d(std::cos(v.yaw_rad), -std::sin(v.yaw_rad));
    Arrow(cv, p, tip, 1.5, kPlanned);
    cv.Line(p, p, 7.0, kPlanned);
  }
  for (size_t i = 0; i + 1 < scene.flown_path_W.size(); ++i) {
    cv.Line(l.Px(scene.flown_path_W[i]), l.Px(scene.flown_path_W[i + 1]), 2.0, kFlown);
  }
  // Mission review: old legs under, then unchanged, removed, added and moved viewpoints.
  for (size_t i = 0; i + 1 < scene.diff.old_path_W.size(); ++i) {
    cv.Dashed(l.Px(scene.diff.old_path_W[i]), l.Px(scene.diff.old_path_W[i + 1]), 2.0, 6.0,
              kOldPath);
  }
  auto pose = [&](const RenderViewpoint& v, Rgb c, double dot_px) {
    const Eigen::Vector2d p = l.Px(v.p_W);
    const Eigen::Vector2d tip =
        p + arrow_px * Eigen::Vector2d(std::cos(v.yaw_rad), -std::sin(v.yaw_rad));
    Arrow(cv, p, tip, 1.5, c);
    cv.Line(p, p, dot_px, c);
  };
  for (const auto& v : scene.diff.unchanged) pose(v, kUnchanged, 7.0);
  for (const auto& v : scene.diff.removed) pose(v, kRemoved, 11.0);
  for (const auto& v : scene.diff.added) pose(v, kAdded, 11.0);
  for (const auto& [from, to] : scene.diff.moved) {
    const Eigen::Vector2d a = l.Px(from.p_W), b = l.Px(to.p_W);
    // Hollow ring at the old pose, arrow to the new one.
    cv.Line(a, a, 11.0, kMoved);
    cv.Line(a, a, 6.0, kWhite);
    if ((b - a).norm() > 1.0) Arrow(cv, a, b, 2.5, kMoved);
    pose(to, kMoved, 11.0);
  }
  if (scene.has_start) {
    const Eigen::Vector2d p = l.Px(scene.start_W);
    cv.FillRect(p.x() - 6, p.y() - 6, p.x() + 6, p.y() + 6, kStart);
  }

  // Title band, legend panel, scale bar and north arrow.
  cv.FillRect(0, 0, l.width, kTitleBandPx, Rgb{235, 235, 235});
  cv.Text(10, 11, scene.title.empty() ? "VANTAGE TOP-DOWN VIEW" : scene.title, kBlack);
  const int lx = l.map_w + 10;
  cv.FillRect(l.map_w, kTitleBandPx, l.width, l.height, Rgb{248, 248, 248});
  cv.Line({static_cast<double>(l.map_w), static_cast<double>(kTitleBandPx)},
          {static_cast<double>(l.map_w), static_cast<double>(l.height)}, 1.0, Rgb{160, 160, 160});
  int ly = kTitleBandPx + 14;
  cv.Text(lx, ly, "LEGEND", kBlack);
  ly += 28;
  for (const auto& e : Legend(scene, l)) {
    const Eigen::Vector2d a(lx, ly + 7), b(lx + 36, ly + 7);
    switch (e.kind) {
      case 0:
        cv.Line(a, b, 3.0, e.colour);
        break;
      case 1:
        cv.FillRect(lx + 4, ly, lx + 32, ly + 14, e.colour);
        break;
      case 2:
        cv.Line(a + Eigen::Vector2d(6, 0), a + Eigen::Vector2d(6, 0), 7.0, e.colour);
        Arrow(cv, a + Eigen::Vector2d(6, 0), b, 1.5, e.colour);
        break;
      case 3:
        cv.Dashed(a, b, 2.0, 6.0, e.colour);
        break;
      case 5:
        cv.Line(a + Eigen::Vector2d(4, 0), a + Eigen::Vector2d(4, 0), 11.0, e.colour);
        cv.Line(a + Eigen::Vector2d(4, 0), a + Eigen::Vector2d(4, 0), 6.0, kWhite);
        Arrow(cv, a + Eigen::Vector2d(10, 0), b, 2.5, e.colour);
        break;
      default:
        cv.FillRect(lx + 12, ly + 1, lx + 24, ly + 13, e.colour);
        break;
    }
    cv.Text(lx + 46, ly, e.label, kBlack);
    ly += 26;
  }
  if (!scene.diff.notes.empty()) {
    ly += 6;
    cv.Text(lx, ly, "CHANGES", kBlack);
    ly += 24;
    for (const auto& n : scene.diff.notes) {
      cv.Text(lx, ly, n, kBlack);
      ly += 22;
    }
  }
  if (!cells.empty()) {
    ly += 6;
    cv.Text(lx, ly, "COVERAGE PER CELL", kBlack);
    ly += 22;
    for (int x = 0; x < 200; ++x) {
      cv.FillRect(lx + x, ly, lx + x + 1, ly + 16, Lighten(HeatColour(x / 199.0), 0.75));
    }
    ly += 20;
    cv.Text(lx, ly, "0%", kBlack);
    cv.Text(lx + 200 - 48, ly, "100%", kBlack);
    ly += 24;
    cv.FillRect(lx, ly, lx + 28, ly + 14, kExcluded);
    cv.Text(lx + 46, ly, "excluded only", kBlack);
    ly += 26;
  }
  // Scale bar, bottom left of the map area.
  const double bar_m = ScaleBarLength(l);
  const double x0 = 14, y0 = l.height - 22.0;
  cv.FillRect(x0 - 6, y0 - 22, x0 + bar_m * l.ppm + 6 + 60, y0 + 10, kWhite);
  cv.Line({x0, y0}, {x0 + bar_m * l.ppm, y0}, 4.0, kBlack);
  cv.Line({x0, y0 - 6}, {x0, y0 + 4}, 2.0, kBlack);
  cv.Line({x0 + bar_m * l.ppm, y0 - 6}, {x0 + bar_m * l.ppm, y0 + 4}, 2.0, kBlack);
  cv.Text(static_cast<int>(x0), static_cast<int>(y0 - 20), LengthLabel(bar_m), kBlack);
  // North arrow (+y up), top right of the map area.
  const double nx = l.map_w - 30.0, ny = kTitleBandPx + 70.0;
  cv.FillRect(nx - 18, ny - 56, nx + 18, ny + 6, kWhite);
  Arrow(cv, {nx, ny}, {nx, ny - 36}, 3.0, kBlack);
  cv.Text(static_cast<int>(nx) - 5, static_cast<int>(ny) - 56, "N", kBlack);
  return img;
}

std::string EncodePng(const RgbImage& image) {
  std::string out;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!png || !info) {
    png_destroy_write_struct(&png, &info);
    return out;
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return std::string();
  }
  png_set_write_fn(png, &out, PngWrite, PngFlush);
  png_set_IHDR(png, info, static_cast<png_uint_32>(image.width),
               static_cast<png_uint_32>(image.height), 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  for (int y = 0; y < image.height; ++y) {
    png_write_row(png, const_cast<png_bytep>(&image.rgb[static_cast<size_t>(y) * image.width * 3]));
  }
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return out;
}

std::string RenderTopDownSvg(const RenderScene& scene, const RenderOptions& options) {
  const Layout l = MakeLayout(scene, options);
  std::ostringstream s;
  auto pt = [&](const Eigen::Vector2d& p) { return Num(p.x()) + "," + Num(p.y()); };
  s << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << l.width << "\" height=\"" << l.height
    << "\" viewBox=\"0 0 " << l.width << " " << l.height
    << "\" font-family=\"sans-serif\" font-size=\"14\">\n";
  const std::string title = XmlEscape(scene.title.empty() ? "Vantage top-down view" : scene.title);
  s << "<title>" << title << "</title>\n";
  s << "<rect width=\"100%\" height=\"100%\" fill=\"#ffffff\"/>\n";
  const auto cells = HeatCells(scene, options.heat_cell_m);
  s << "<g id=\"coverage\" stroke=\"none\">\n";
  for (const auto& [key, cell] : cells) {
    const int seen = cell.covered + cell.uncovered;
    const Rgb c =
        seen > 0 ? Lighten(HeatColour(static_cast<double>(cell.covered) / seen), 0.75) : kExcluded;
    const Eigen::Vector2d a = l.Px(
        Eigen::Vector2d(key.first * options.heat_cell_m, (key.second + 1) * options.heat_cell_m));
    s << "<rect x=\"" << Num(a.x()) << "\" y=\"" << Num(a.y()) << "\" width=\""
      << Num(options.heat_cell_m * l.ppm) << "\" height=\"" << Num(options.heat_cell_m * l.ppm)
      << "\" fill=\"" << Hex(c) << "\"/>\n";
  }
  s << "</g>\n<g id=\"map\" fill=\"" << Hex(kMap) << "\" stroke=\"" << Hex(kMap)
    << "\" stroke-width=\"1.5\" stroke-linejoin=\"round\">\n";
  for (int t : l.band_triangles) {
    const Eigen::Vector3i& tri = scene.map_triangles[t];
    s << "<polygon points=\"" << pt(l.Px(scene.map_vertices_W[tri[0]])) << " "
      << pt(l.Px(scene.map_vertices_W[tri[1]])) << " " << pt(l.Px(scene.map_vertices_W[tri[2]]))
      << "\"/>\n";
  }
  s << "</g>\n<g id=\"static_obstacles\" fill=\"" << Hex(kBoxFill) << "\" stroke=\""
    << Hex(kBoxEdge) << "\" stroke-width=\"2\">\n";
  for (const auto& b : scene.static_boxes) {
    s << "<polygon points=\"";
    for (const auto& c : Footprint(b.center_W, b.size_m, b.yaw_rad)) s << pt(l.Px(c)) << " ";
    s << "\"/>\n";
  }
  s << "</g>\n<g id=\"dynamic_obstacles\" stroke=\"" << Hex(kTrack) << "\" fill=\"none\" "
    << "stroke-width=\"2\" stroke-dasharray=\"8,8\">\n";
  for (const auto& m : scene.moving_boxes) {
    if (m.waypoints_W.empty()) continue;
    s << "<" << (m.loop ? "polygon" : "polyline") << " points=\"";
    for (const auto& w : m.waypoints_W) s << pt(l.Px(w)) << " ";
    s << "\"/>\n<polygon fill=\"" << Hex(kTrack) << "\" stroke=\"none\" points=\"";
    for (const auto& c : Footprint(m.waypoints_W[0], m.size_m, 0.0)) s << pt(l.Px(c)) << " ";
    s << "\"/>\n";
  }
  s << "</g>\n";
  auto polyline = [&](const char* id, const std::vector<Eigen::Vector3d>& path, Rgb c) {
    if (path.size() < 2) return;
    s << "<polyline id=\"" << id << "\" fill=\"none\" stroke=\"" << Hex(c)
      << "\" stroke-width=\"2\" stroke-linejoin=\"round\" points=\"";
    for (const auto& p : path) s << pt(l.Px(p)) << " ";
    s << "\"/>\n";
  };
  polyline("planned_path", scene.planned_path_W, kPlanned);
  s << "<g id=\"viewpoints\" fill=\"" << Hex(kPlanned) << "\" stroke=\"" << Hex(kPlanned)
    << "\" stroke-width=\"1.5\">\n";
  const double arrow_px = std::max(10.0, 0.6 * l.ppm);
  for (const auto& v : scene.viewpoints) {
    const Eigen::Vector2d p = l.Px(v.p_W);
    const Eigen::Vector2d tip =
        p + arrow_px * Eigen::Vector2d(std::cos(v.yaw_rad), -std::sin(v.yaw_rad));
    s << "<circle cx=\"" << Num(p.x()) << "\" cy=\"" << Num(p.y()) << "\" r=\"3.5\"/>"
      << "<line x1=\"" << Num(p.x()) << "\" y1=\"" << Num(p.y()) << "\" x2=\"" << Num(tip.x())
      << "\" y2=\"" << Num(tip.y()) << "\"/>\n";
  }
  s << "</g>\n";
  polyline("flown_path", scene.flown_path_W, kFlown);
  if (!scene.diff.empty()) {
    if (scene.diff.old_path_W.size() >= 2) {
      s << "<polyline id=\"old_path\" fill=\"none\" stroke=\"" << Hex(kOldPath)
        << "\" stroke-width=\"2\" stroke-dasharray=\"6,6\" points=\"";
      for (const auto& p : scene.diff.old_path_W) s << pt(l.Px(p)) << " ";
      s << "\"/>\n";
    }
    auto group = [&](const char* id, const std::vector<RenderViewpoint>& vs, Rgb c, double r) {
      s << "<g id=\"" << id << "\" fill=\"" << Hex(c) << "\" stroke=\"" << Hex(c)
        << "\" stroke-width=\"1.5\">\n";
      for (const auto& v : vs) {
        const Eigen::Vector2d p = l.Px(v.p_W);
        const Eigen::Vector2d tip =
            p + arrow_px * Eigen::Vector2d(std::cos(v.yaw_rad), -std::sin(v.yaw_rad));
        s << "<circle cx=\"" << Num(p.x()) << "\" cy=\"" << Num(p.y()) << "\" r=\"" << Num(r)
          << "\"/><line x1=\"" << Num(p.x()) << "\" y1=\"" << Num(p.y()) << "\" x2=\""
          << Num(tip.x()) << "\" y2=\"" << Num(tip.y()) << "\"/>\n";
      }
      s << "</g>\n";
    };
    group("unchanged_viewpoints", scene.diff.unchanged, kUnchanged, 3.5);
    group("removed_viewpoints", scene.diff.removed, kRemoved, 5.5);
    group("added_viewpoints", scene.diff.added, kAdded, 5.5);
    s << "<defs><marker id=\"move_head\" viewBox=\"0 0 10 10\" refX=\"9\" refY=\"5\" "
      << "markerWidth=\"5\" markerHeight=\"5\" orient=\"auto\"><path d=\"M0,0 L10,5 L0,10 z\" "
      << "fill=\"" << Hex(kMoved) << "\"/></marker></defs>\n";
    s << "<g id=\"moved_viewpoints\" stroke=\"" << Hex(kMoved) << "\" stroke-width=\"2.5\">\n";
    for (const auto& [from, to] : scene.diff.moved) {
      const Eigen::Vector2d a = l.Px(from.p_W), b = l.Px(to.p_W);
      s << "<circle cx=\"" << Num(a.x()) << "\" cy=\"" << Num(a.y())
        << "\" r=\"4.5\" fill=\"#ffffff\"/><line x1=\"" << Num(a.x()) << "\" y1=\"" << Num(a.y())
        << "\" x2=\"" << Num(b.x()) << "\" y2=\"" << Num(b.y())
        << "\" marker-end=\"url(#move_head)\"/><circle cx=\"" << Num(b.x()) << "\" cy=\""
        << Num(b.y()) << "\" r=\"5.5\" fill=\"" << Hex(kMoved) << "\"/>\n";
    }
    s << "</g>\n";
  }
  if (scene.has_start) {
    const Eigen::Vector2d p = l.Px(scene.start_W);
    s << "<rect id=\"start\" x=\"" << Num(p.x() - 6) << "\" y=\"" << Num(p.y() - 6)
      << "\" width=\"12\" height=\"12\" fill=\"" << Hex(kStart) << "\"/>\n";
  }
  // Title, legend, scale bar, north arrow.
  s << "<rect width=\"" << l.width << "\" height=\"" << kTitleBandPx << "\" fill=\"#ebebeb\"/>\n";
  s << "<text x=\"10\" y=\"24\" font-size=\"18\">" << title << "</text>\n";
  s << "<g id=\"legend\"><rect x=\"" << l.map_w << "\" y=\"" << kTitleBandPx << "\" width=\""
    << kLegendWidthPx << "\" height=\"" << l.height - kTitleBandPx
    << "\" fill=\"#f8f8f8\" stroke=\"#a0a0a0\"/>\n";
  const int lx = l.map_w + 10;
  int ly = kTitleBandPx + 28;
  s << "<text x=\"" << lx << "\" y=\"" << ly << "\" font-weight=\"bold\">Legend</text>\n";
  ly += 26;
  for (const auto& e : Legend(scene, l)) {
    if (e.kind == 1 || e.kind == 4) {
      s << "<rect x=\"" << lx + 4 << "\" y=\"" << ly - 12 << "\" width=\"28\" height=\"14\" fill=\""
        << Hex(e.colour) << "\"/>";
    } else {
      s << "<line x1=\"" << lx << "\" y1=\"" << ly - 5 << "\" x2=\"" << lx + 36 << "\" y2=\""
        << ly - 5 << "\" stroke=\"" << Hex(e.colour) << "\" stroke-width=\"3\""
        << (e.kind == 3 ? " stroke-dasharray=\"6,6\"" : "") << "/>";
    }
    s << "<text x=\"" << lx + 46 << "\" y=\"" << ly << "\">" << e.label << "</text>\n";
    ly += 24;
  }
  if (!scene.diff.notes.empty()) {
    ly += 6;
    s << "<text x=\"" << lx << "\" y=\"" << ly << "\" font-weight=\"bold\">Changes</text>\n";
    ly += 22;
    for (const auto& n : scene.diff.notes) {
      s << "<text x=\"" << lx << "\" y=\"" << ly << "\">" << XmlEscape(n) << "</text>\n";
      ly += 20;
    }
  }
  if (!cells.empty()) {
    s << "<defs><linearGradient id=\"heat\">";
    for (int k = 0; k <= 4; ++k) {
      s << "<stop offset=\"" << k * 25 << "%\" stop-color=\""
        << Hex(Lighten(HeatColour(k / 4.0), 0.75)) << "\"/>";
    }
    s << "</linearGradient></defs>\n";
    s << "<text x=\"" << lx << "\" y=\"" << ly + 6 << "\">Coverage per cell</text>\n";
    s << "<rect x=\"" << lx << "\" y=\"" << ly + 14 << "\" width=\"200\" height=\"16\" "
      << "fill=\"url(#heat)\"/>\n";
    s << "<text x=\"" << lx << "\" y=\"" << ly + 46 << "\">0%</text><text x=\"" << lx + 166
      << "\" y=\"" << ly + 46 << "\">100%</text>\n";
    s << "<rect x=\"" << lx << "\" y=\"" << ly + 58 << "\" width=\"28\" height=\"14\" fill=\""
      << Hex(kExcluded) << "\"/><text x=\"" << lx + 46 << "\" y=\"" << ly + 70
      << "\">excluded only</text>\n";
  }
  s << "</g>\n";
  const double bar_m = ScaleBarLength(l);
  const double x0 = 14, y0 = l.height - 22.0;
  s << "<g id=\"scale_bar\" stroke=\"#000000\" stroke-width=\"4\"><line x1=\"" << Num(x0)
    << "\" y1=\"" << Num(y0) << "\" x2=\"" << Num(x0 + bar_m * l.ppm) << "\" y2=\"" << Num(y0)
    << "\"/></g><text x=\"" << Num(x0) << "\" y=\"" << Num(y0 - 8) << "\">" << LengthLabel(bar_m)
    << "</text>\n";
  const double nx = l.map_w - 30.0, ny = kTitleBandPx + 70.0;
  s << "<g id=\"north_arrow\"><line x1=\"" << Num(nx) << "\" y1=\"" << Num(ny) << "\" x2=\""
    << Num(nx) << "\" y2=\"" << Num(ny - 30) << "\" stroke=\"#000000\" stroke-width=\"3\"/>"
    << "<polygon points=\"" << Num(nx) << "," << Num(ny - 42) << " " << Num(nx - 7) << ","
    << Num(ny - 28) << " " << Num(nx + 7) << "," << Num(ny - 28) << "\" fill=\"#000000\"/>"
    << "<text x=\"" << Num(nx - 5) << "\" y=\"" << Num(ny - 46) << "\">N</text></g>\n";
  s << "</svg>\n";
  return s.str();
}

std::string CoveragePly(const std::vector<CoverageSample>& samples,
                        const std::vector<SampleState>& states) {
  const size_t n = std::min(samples.size(), states.size());
  std::ostringstream s;
  s << "ply\nformat ascii 1.0\ncomment vantage coverage samples: green covered, red uncovered, "
       "blue excluded, grey not a target\n";
  s << "element vertex " << n << "\n";
  s << "property float x\nproperty float y\nproperty float z\n";
  s << "property float nx\nproperty float ny\nproperty float nz\n";
  s << "property uchar red\nproperty uchar green\nproperty uchar blue\nproperty uchar state\n";
  s << "end_header\n";
  char buf[160];
  for (size_t i = 0; i < n; ++i) {
    Rgb c{180, 180, 180};
    if (states[i] == SampleState::kCovered) c = {0, 170, 60};
    if (states[i] == SampleState::kUncovered) c = {220, 20, 20};
    if (states[i] == SampleState::kExcluded) c = {40, 90, 255};
    const auto& p = samples[i].p_W;
    const auto& nn = samples[i].n_W;
    std::snprintf(buf, sizeof(buf), "%.4f %.4f %.4f %.4f %.4f %.4f %d %d %d %d\n", p.x(), p.y(),
                  p.z(), nn.x(), nn.y(), nn.z(), c.r, c.g, c.b, static_cast<int>(states[i]));
    s << buf;
  }
  return s.str();
}

RenderScene SceneFromMission(const Mission& mission, const std::vector<Eigen::Vector3d>& vertices_W,
                             const std::vector<Eigen::Vector3i>& triangles) {
  RenderScene scene;
  scene.title = mission.provenance.input_file.empty() ? "Vantage mission"
                                                      : "Mission " + mission.provenance.input_file;
  scene.map_vertices_W = vertices_W;
  scene.map_triangles = triangles;
  for (const Viewpoint& v : mission.viewpoints) scene.viewpoints.push_back({v.p_W, v.yaw_rad});
  for (const Leg& leg : mission.legs) {
    for (const auto& p : leg.path_W) {
      if (scene.planned_path_W.empty() || !scene.planned_path_W.back().isApprox(p)) {
        scene.planned_path_W.push_back(p);
      }
    }
  }
  scene.has_start = true;
  scene.start_W = mission.start_p_W;
  return scene;
}

}  // namespace vantage
