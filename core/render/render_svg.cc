// The renderer, part: the SVG picture (RenderTopDownSvg).
#include "core/render/render.h"

#include <sstream>

#include "core/render/internal/render_parts.h"

namespace vantage {

using render_internal::Footprint;
using render_internal::HeatCells;
using render_internal::HeatColour;
using render_internal::Hex;
using render_internal::kAdded;
using render_internal::kBoxEdge;
using render_internal::kBoxFill;
using render_internal::kExcluded;
using render_internal::kFlown;
using render_internal::kLegendWidthPx;
using render_internal::kMap;
using render_internal::kMoved;
using render_internal::kOldPath;
using render_internal::kPlanned;
using render_internal::kRemoved;
using render_internal::kStart;
using render_internal::kTitleBandPx;
using render_internal::kTrack;
using render_internal::kUnchanged;
using render_internal::Layout;
using render_internal::Legend;
using render_internal::LengthLabel;
using render_internal::Lighten;
using render_internal::MakeLayout;
using render_internal::Rgb;
using render_internal::ScaleBarLength;

namespace {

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
