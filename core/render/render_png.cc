// The renderer, part: the raster picture (RenderTopDown) and its PNG encoding.
#include "core/render/render.h"

#include <png.h>

#include <sstream>

#include "core/render/internal/render_parts.h"

namespace vantage {

using render_internal::FindGlyph;
using render_internal::Footprint;
using render_internal::Glyph;
using render_internal::HeatCells;
using render_internal::HeatColour;
using render_internal::kAdded;
using render_internal::kBlack;
using render_internal::kBoxEdge;
using render_internal::kBoxFill;
using render_internal::kExcluded;
using render_internal::kFlown;
using render_internal::kMap;
using render_internal::kMoved;
using render_internal::kOldPath;
using render_internal::kPlanned;
using render_internal::kRemoved;
using render_internal::kStart;
using render_internal::kTextScale;
using render_internal::kTitleBandPx;
using render_internal::kTrack;
using render_internal::kUnchanged;
using render_internal::kWhite;
using render_internal::Layout;
using render_internal::Legend;
using render_internal::LengthLabel;
using render_internal::Lighten;
using render_internal::MakeLayout;
using render_internal::Rgb;
using render_internal::ScaleBarLength;

namespace {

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

}  // namespace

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

}  // namespace vantage
