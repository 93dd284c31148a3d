#include "formats/mission_check.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <unordered_map>

#include <nlohmann/json.hpp>

#include "core/common/errors.h"
#include "formats/mission_json.h"
#include "formats/sha256.h"

namespace vantage {
namespace {

std::string Metres(double v) {
  char buf[48];
  std::snprintf(buf, sizeof(buf), "%.2f m", v);
  return buf;
}
std::string Millimetres(double v) {
  char buf[48];
  std::snprintf(buf, sizeof(buf), "%.3f m", v);
  return buf;
}
std::string Point(const Eigen::Vector3d& p) {
  char buf[96];
  std::snprintf(buf, sizeof(buf), "[%.2f, %.2f, %.2f]", p.x(), p.y(), p.z());
  return buf;
}
std::string Idx(const char* list, size_t i) {
  return std::string(list) + "[" + std::to_string(i) + "]";
}
std::string IdText(ViewpointId id) { return id.is_valid() ? std::to_string(id.value()) : "start"; }

const char* const kAxis[] = {"x", "y", "z"};

// Positions outside the bounds or the band: one problem per coordinate.
void CheckInside(const Eigen::Vector3d& p, const std::string& path, const Mission& m,
                 const AltitudeBand& band, double tol, std::vector<MissionProblem>* out) {
  for (int a = 0; a < 3; ++a) {
    const std::string pa = path + "[" + std::to_string(a) + "]";
    if (p[a] < m.bounds_min_W[a] - tol) {
      out->push_back({pa, Metres(p[a]) + " is below bounds.min " + kAxis[a] + " " +
                              Metres(m.bounds_min_W[a])});
    } else if (p[a] > m.bounds_max_W[a] + tol) {
      out->push_back({pa, Metres(p[a]) + " is above bounds.max " + kAxis[a] + " " +
                              Metres(m.bounds_max_W[a])});
    } else if (a == 2 && p.z() < band.min_z_m - tol) {
      out->push_back(
          {pa, Metres(p.z()) + " is below the altitude band's bottom " + Metres(band.min_z_m)});
    } else if (a == 2 && p.z() > band.max_z_m + tol) {
      out->push_back(
          {pa, Metres(p.z()) + " is above the altitude band's top " + Metres(band.max_z_m)});
    }
  }
}

// Triangles (or points) bucketed into cubic cells for "what is within r of p" queries.
class ReferenceIndex {
 public:
  ReferenceIndex(const ReferenceGeometry& g, double cell_m) : g_(g), cell_(cell_m) {
    if (g.triangles.empty()) {
      for (size_t i = 0; i < g.vertices_W.size(); ++i)
        cells_[Key(Cell(g.vertices_W[i]))].push_back(i);
      return;
    }
    for (size_t t = 0; t < g.triangles.size(); ++t) {
      const Eigen::Vector3i& tri = g.triangles[t];
      const Eigen::Vector3d a = g.vertices_W[tri[0]], b = g.vertices_W[tri[1]],
                            c = g.vertices_W[tri[2]];
      const Eigen::Vector3i lo = Cell(a.cwiseMin(b).cwiseMin(c));
      const Eigen::Vector3i hi = Cell(a.cwiseMax(b).cwiseMax(c));
      for (int x = lo.x(); x <= hi.x(); ++x)
        for (int y = lo.y(); y <= hi.y(); ++y)
          for (int z = lo.z(); z <= hi.z(); ++z) {
            // Only cells the triangle's plane passes near.
            const Eigen::Vector3d centre =
                (Eigen::Vector3d(x, y, z) + Eigen::Vector3d::Constant(0.5)) * cell_;
            if (PointTriangleDistance(centre, a, b, c) > 0.87 * cell_) continue;
            cells_[Key(Eigen::Vector3i(x, y, z))].push_back(t);
          }
    }
  }

  // Distance to the closest reference element, or +inf when none lies within one cell.
  double Distance(const Eigen::Vector3d& p) const {
    const Eigen::Vector3i c = Cell(p);
    double best = std::numeric_limits<double>::infinity();
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          auto it = cells_.find(Key(c + Eigen::Vector3i(dx, dy, dz)));
          if (it == cells_.end()) continue;
          for (size_t e : it->second) best = std::min(best, ElementDistance(p, e));
        }
    return best <= cell_ ? best : std::numeric_limits<double>::infinity();
  }

 private:
  double ElementDistance(const Eigen::Vector3d& p, size_t e) const {
    if (g_.triangles.empty()) return (g_.vertices_W[e] - p).norm();
    const Eigen::Vector3i& t = g_.triangles[e];
    return PointTriangleDistance(p, g_.vertices_W[t[0]], g_.vertices_W[t[1]], g_.vertices_W[t[2]]);
  }
  Eigen::Vector3i Cell(const Eigen::Vector3d& p) const {
    return Eigen::Vector3i(static_cast<int>(std::floor(p.x() / cell_)),
                           static_cast<int>(std::floor(p.y() / cell_)),
                           static_cast<int>(std::floor(p.z() / cell_)));
  }
  static int64_t Key(const Eigen::Vector3i& c) {
    return (static_cast<int64_t>(c.x() & 0x1fffff) << 42) |
           (static_cast<int64_t>(c.y() & 0x1fffff) << 21) | static_cast<int64_t>(c.z() & 0x1fffff);
  }

  const ReferenceGeometry& g_;
  double cell_;
  std::unordered_map<int64_t, std::vector<size_t>> cells_;
};

}  // namespace

Status MissionCheckOptions::Validate() const {
  auto bad = [](const char* f, const char* rule) {
    return Status::InvalidArgument(std::string(f) + " " + rule);
  };
  if (!(endpoint_tolerance_m >= 0)) return bad("endpoint_tolerance_m", "must be >= 0");
  if (!(length_tolerance_m >= 0)) return bad("length_tolerance_m", "must be >= 0");
  if (!(bounds_tolerance_m >= 0)) return bad("bounds_tolerance_m", "must be >= 0");
  if (!(viewpoint_clearance_tolerance_m >= 0))
    return bad("viewpoint_clearance_tolerance_m", "must be >= 0");
  if (!(leg_margin_fraction >= 0 && leg_margin_fraction <= 1))
    return bad("leg_margin_fraction", "must be in [0, 1]");
  if (!(leg_sample_step_m > 0)) return bad("leg_sample_step_m", "must be > 0");
  return Status::Ok();
}

AltitudeBand MissionAltitudeBand(const Mission& m) {
  const nlohmann::json o = nlohmann::json::parse(m.planner_options_json, nullptr, false);
  auto option = [&o](const char* key) -> const nlohmann::json* {
    if (!o.is_object() || !o.contains(key) || !o.at(key).is_number()) return nullptr;
    return &o.at(key);
  };
  AltitudeBand band;
  const nlohmann::json* floor_clearance = option("floor_clearance_m");
  band.min_z_m =
      option("altitude_min_m")
          ? option("altitude_min_m")->get<double>()
          : m.bounds_min_W.z() + (floor_clearance ? floor_clearance->get<double>() : 0.5);
  band.max_z_m = option("altitude_max_m") ? option("altitude_max_m")->get<double>()
                                          : m.bounds_max_W.z() - m.limits.clearance_m();
  return band;
}

std::vector<MissionProblem> CheckMissionSemantics(const Mission& m,
                                                  const MissionCheckOptions& options) {
  std::vector<MissionProblem> out;
  const double tol = options.bounds_tolerance_m;

  // Camera: the one cross-field rule the schema cannot state.
  if (!(m.camera.max_range_m > m.camera.min_range_m)) {
    out.push_back({"camera.max_range_m", Metres(m.camera.max_range_m) +
                                             " is not greater than camera.min_range_m " +
                                             Metres(m.camera.min_range_m)});
  }
  // Bounds.
  for (int a = 0; a < 3; ++a) {
    if (!(m.bounds_max_W[a] > m.bounds_min_W[a])) {
      out.push_back({"bounds.max[" + std::to_string(a) + "]",
                     Metres(m.bounds_max_W[a]) + " is not above bounds.min " + kAxis[a] + " " +
                         Metres(m.bounds_min_W[a]) + ": the geofence is empty"});
    }
  }
  const AltitudeBand band = MissionAltitudeBand(m);
  if (!(band.max_z_m > band.min_z_m)) {
    out.push_back({"planner_options", "the altitude band [" + Metres(band.min_z_m) + ", " +
                                          Metres(band.max_z_m) + "] is empty"});
  }
  CheckInside(m.start_p_W, "start.position", m, band, tol, &out);

  // Segments: unique ids, opposite faces that exist.
  std::map<int, size_t> segment_index;
  for (size_t i = 0; i < m.segments.size(); ++i) {
    const Segment& s = m.segments[i];
    auto [it, inserted] = segment_index.emplace(s.id.value(), i);
    if (!inserted) {
      out.push_back(
          {Idx("segments", i) + ".id",
           std::to_string(s.id.value()) + " is already the id of " + Idx("segments", it->second)});
    }
  }
  for (size_t i = 0; i < m.segments.size(); ++i) {
    const Segment& s = m.segments[i];
    if (s.opposite && !segment_index.count(s.opposite->value())) {
      out.push_back({Idx("segments", i) + ".opposite",
                     "segment " + std::to_string(s.opposite->value()) + " does not exist"});
    } else if (s.opposite && *s.opposite == s.id) {
      out.push_back({Idx("segments", i) + ".opposite", "a segment cannot be its own opposite"});
    }
  }

  // Viewpoints: unique ids, existing segments, inside the volume.
  std::map<int, size_t> viewpoint_index;
  int repair = 0;
  for (size_t i = 0; i < m.viewpoints.size(); ++i) {
    const Viewpoint& v = m.viewpoints[i];
    const std::string p = Idx("viewpoints", i);
    auto [it, inserted] = viewpoint_index.emplace(v.id.value(), i);
    if (!inserted) {
      out.push_back({p + ".id", std::to_string(v.id.value()) + " is already the id of " +
                                    Idx("viewpoints", it->second) +
                                    " (each viewpoint is flown once)"});
    }
    if (!segment_index.count(v.segment.value())) {
      out.push_back(
          {p + ".segment", "segment " + std::to_string(v.segment.value()) + " does not exist"});
    }
    if (v.repair) ++repair;
    CheckInside(v.p_W, p + ".position", m, band, tol, &out);
  }

  // Legs: legs[i] ends at viewpoints[i] and starts where legs[i-1] ended, so the flight order
  // is the viewpoint list, each flown once.
  const size_t expected_legs = m.viewpoints.size() + (m.return_to_start ? 1 : 0);
  if (m.legs.size() != expected_legs) {
    out.push_back({"legs", std::to_string(m.legs.size()) + " legs for " +
                               std::to_string(m.viewpoints.size()) + " viewpoints" +
                               (m.return_to_start ? " and the way home" : "") + "; expected " +
                               std::to_string(expected_legs)});
  }
  double length_sum = 0.0;
  for (size_t i = 0; i < m.legs.size(); ++i) {
    const Leg& l = m.legs[i];
    const std::string p = Idx("legs", i);
    length_sum += l.length_m;
    // Where this leg should go.
    const bool home = i == m.viewpoints.size();
    const ViewpointId want_to = i < m.viewpoints.size() ? m.viewpoints[i].id : ViewpointId();
    const ViewpointId want_from =
        i == 0 ? ViewpointId()
               : (i - 1 < m.viewpoints.size() ? m.viewpoints[i - 1].id : ViewpointId());
    if (i <= m.viewpoints.size()) {
      if (l.from != want_from) {
        out.push_back({p + ".from", IdText(l.from) + ", but the flight order says " +
                                        IdText(want_from) +
                                        (i == 0 ? " (the first leg leaves the start)"
                                                : " (legs[i] starts at viewpoints[i-1])")});
      }
      if (l.to != want_to) {
        out.push_back({p + ".to", IdText(l.to) + ", but " +
                                      (home ? std::string("the last leg returns to start")
                                            : Idx("viewpoints", i) + " is " + IdText(want_to) +
                                                  " (legs[i] ends at viewpoints[i])")});
      }
    }
    // The polyline joins the poses it names.
    auto pose_of = [&](ViewpointId id, Eigen::Vector3d* q) {
      if (!id.is_valid()) {
        *q = m.start_p_W;
        return true;
      }
      auto it = viewpoint_index.find(id.value());
      if (it == viewpoint_index.end()) return false;
      *q = m.viewpoints[it->second].p_W;
      return true;
    };
    Eigen::Vector3d q;
    if (!l.path_W.empty()) {
      if (!pose_of(l.from, &q)) {
        out.push_back({p + ".from", "viewpoint " + IdText(l.from) + " does not exist"});
      } else if ((l.path_W.front() - q).norm() > options.endpoint_tolerance_m) {
        out.push_back(
            {p + ".path[0]",
             Point(l.path_W.front()) + " is " + Metres((l.path_W.front() - q).norm()) + " from " +
                 (l.from.is_valid() ? "viewpoint " + IdText(l.from) : std::string("the start")) +
                 " at " + Point(q) + "; a leg starts at its pose"});
      }
      if (!pose_of(l.to, &q)) {
        out.push_back({p + ".to", "viewpoint " + IdText(l.to) + " does not exist"});
      } else if ((l.path_W.back() - q).norm() > options.endpoint_tolerance_m) {
        out.push_back(
            {p + ".path[" + std::to_string(l.path_W.size() - 1) + "]",
             Point(l.path_W.back()) + " is " + Metres((l.path_W.back() - q).norm()) + " from " +
                 (l.to.is_valid() ? "viewpoint " + IdText(l.to) : std::string("the start")) +
                 " at " + Point(q) + "; a leg ends at its pose"});
      }
    }
    double polyline = 0.0;
    for (size_t k = 1; k < l.path_W.size(); ++k) polyline += (l.path_W[k] - l.path_W[k - 1]).norm();
    if (std::abs(polyline - l.length_m) > options.length_tolerance_m + 1e-4 * l.path_W.size()) {
      out.push_back(
          {p + ".length", Metres(l.length_m) + " but the path is " + Metres(polyline) + " long"});
    }
    for (size_t k = 0; k < l.path_W.size(); ++k) {
      CheckInside(l.path_W[k], p + ".path[" + std::to_string(k) + "]", m, band, tol, &out);
    }
  }

  // Stats agree with the lists.
  const MissionStats& s = m.stats;
  if (s.covered_samples > s.target_samples) {
    out.push_back({"stats.covered_samples", std::to_string(s.covered_samples) +
                                                " is more than stats.target_samples " +
                                                std::to_string(s.target_samples)});
  } else if (s.target_samples > 0 &&
             std::abs(s.predicted_coverage - double(s.covered_samples) / s.target_samples) > 2e-6) {
    char buf[160];
    std::snprintf(buf, sizeof(buf), "%.6f but covered / target samples is %.6f",
                  s.predicted_coverage, double(s.covered_samples) / s.target_samples);
    out.push_back({"stats.predicted_coverage", buf});
  }
  if (s.viewpoints_repair != repair) {
    out.push_back({"stats.viewpoints_repair", std::to_string(s.viewpoints_repair) + " but " +
                                                  std::to_string(repair) +
                                                  " viewpoints are marked repair"});
  }
  if (std::abs(s.path_length_m - length_sum) > options.length_tolerance_m + 1e-4 * m.legs.size()) {
    out.push_back({"stats.path_length",
                   Metres(s.path_length_m) + " but the legs add up to " + Metres(length_sum)});
  }
  if (s.target_samples < 0 || s.covered_samples < 0) {
    out.push_back({"stats", "sample counts must be >= 0"});
  }
  return out;
}

std::vector<MissionProblem> CheckReferenceOctomap(const Mission& m,
                                                  const std::string& mission_file) {
  std::vector<MissionProblem> out;
  if (!m.reference_octomap) return out;
  const std::filesystem::path file =
      std::filesystem::path(mission_file).parent_path() / m.reference_octomap->file;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) {
    out.push_back({"reference_octomap.file", "\"" + file.string() +
                                                 "\" is missing; keep it beside the mission "
                                                 "(vantage plan writes it there)"});
    return out;
  }
  std::string sha;
  try {
    sha = Sha256OfFile(file.string());
  } catch (const std::exception& e) {
    out.push_back({"reference_octomap.file", "\"" + file.string() + "\" cannot be read"});
    return out;
  }
  if (sha != m.reference_octomap->sha256) {
    out.push_back({"reference_octomap.sha256",
                   "\"" + file.string() + "\" has SHA-256 " + sha.substr(0, 12) +
                       "..., not the recorded " + m.reference_octomap->sha256.substr(0, 12) +
                       "...: the OctoMap was changed or belongs to another plan"});
  }
  return out;
}

double PointTriangleDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                             const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  // Closest point by Voronoi regions of the triangle (vertices, edges, face).
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return ap.norm();
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return bp.norm();
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double denom = d1 - d3;
    const double v = denom > 0 ? d1 / denom : 0.0;
    return (p - (a + v * ab)).norm();
  }
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return cp.norm();
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double denom = d2 - d6;
    const double w = denom > 0 ? d2 / denom : 0.0;
    return (p - (a + w * ac)).norm();
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double denom = (d4 - d3) + (d5 - d6);
    const double w = denom > 0 ? (d4 - d3) / denom : 0.0;
    return (p - (b + w * (c - b))).norm();
  }
  const double sum = va + vb + vc;
  if (!(std::abs(sum) > 0)) return std::min({ap.norm(), bp.norm(), cp.norm()});  // degenerate
  const double v = vb / sum, w = vc / sum;
  return (p - (a + ab * v + ac * w)).norm();
}

std::vector<MissionProblem> CheckMissionClearance(const Mission& m,
                                                  const ReferenceGeometry& reference,
                                                  const MissionCheckOptions& options) {
  std::vector<MissionProblem> out;
  const double viewpoint_needed = m.limits.clearance_m() - options.viewpoint_clearance_tolerance_m;
  const double leg_needed =
      m.limits.drone_radius_m + options.leg_margin_fraction * m.limits.safety_margin_m;
  const ReferenceIndex index(reference, std::max({viewpoint_needed, leg_needed, 0.05}));
  for (size_t i = 0; i < m.viewpoints.size(); ++i) {
    const double d = index.Distance(m.viewpoints[i].p_W);
    if (d < viewpoint_needed) {
      out.push_back({Idx("viewpoints", i) + ".position",
                     Millimetres(d) +
                         " from the reference surface; it needs the drone radius plus "
                         "margin " +
                         Metres(m.limits.clearance_m())});
    }
  }
  for (size_t i = 0; i < m.legs.size(); ++i) {
    const Leg& l = m.legs[i];
    double worst = std::numeric_limits<double>::infinity();
    size_t worst_piece = 0;
    Eigen::Vector3d worst_p = Eigen::Vector3d::Zero();
    for (size_t k = 1; k < l.path_W.size(); ++k) {
      const Eigen::Vector3d a = l.path_W[k - 1], b = l.path_W[k];
      const int n =
          std::max(1, static_cast<int>(std::ceil((b - a).norm() / options.leg_sample_step_m)));
      for (int s = 0; s <= n; ++s) {
        const Eigen::Vector3d q = a + (b - a) * (double(s) / n);
        const double d = index.Distance(q);
        if (d < worst) {
          worst = d;
          worst_piece = k;
          worst_p = q;
        }
      }
    }
    if (worst < leg_needed) {
      out.push_back({Idx("legs", i) + ".path[" + std::to_string(worst_piece) + "]",
                     "the piece from path[" + std::to_string(worst_piece - 1) + "] passes " +
                         Millimetres(worst) + " from the reference surface at " + Point(worst_p) +
                         (worst < 1e-6 ? " (through it)" : "") + "; a leg needs the drone radius " +
                         Metres(m.limits.drone_radius_m) + " plus " +
                         (options.leg_margin_fraction == 1.0 ? std::string("the margin")
                                                             : "part of the margin") +
                         ", " + Metres(leg_needed)});
    }
  }
  return out;
}

MissionValidation ValidateMissionText(const std::string& text, const std::string& mission_file,
                                      const ReferenceGeometry* reference,
                                      const MissionCheckOptions& options) {
  MissionValidation v;
  v.problems = CheckMissionStructure(text);
  if (!v.problems.empty()) return v;
  Mission m;
  try {
    m = MissionFromJson(text, mission_file);
  } catch (const InputError& e) {
    v.problems.push_back({"", e.what()});
    return v;
  }
  v.structure_ok = true;
  v.viewpoints = static_cast<int>(m.viewpoints.size());
  v.legs = static_cast<int>(m.legs.size());
  // The counts in stats are not kept by the reader: compare them on the document.
  const nlohmann::json j = nlohmann::json::parse(text);
  const auto& stats = j.at("stats");
  if (stats.at("viewpoints").get<double>() != double(m.viewpoints.size())) {
    v.problems.push_back(
        {"stats.viewpoints", stats.at("viewpoints").dump() + " but the mission has " +
                                 std::to_string(m.viewpoints.size()) + " viewpoints"});
  }
  if (stats.at("segments").get<double>() != double(m.segments.size())) {
    v.problems.push_back({"stats.segments", stats.at("segments").dump() + " but the mission has " +
                                                std::to_string(m.segments.size()) + " segments"});
  }
  for (auto& p : CheckMissionSemantics(m, options)) v.problems.push_back(std::move(p));
  for (auto& p : CheckReferenceOctomap(m, mission_file)) v.problems.push_back(std::move(p));
  if (reference) {
    v.map_checked = true;
    for (auto& p : CheckMissionClearance(m, *reference, options))
      v.problems.push_back(std::move(p));
  }
  return v;
}

std::string InconsistencyMessage(const Mission& mission, const std::string& file) {
  const std::vector<MissionProblem> problems = CheckMissionSemantics(mission);
  if (problems.empty()) return "";
  std::string list;
  for (size_t i = 0; i < problems.size() && i < 3; ++i) {
    list += (i == 0 ? "" : "; ") + problems[i].ToString();
  }
  return "the mission is inconsistent (" + std::to_string(problems.size()) + " problem" +
         (problems.size() == 1 ? "" : "s") + ": " + list + (problems.size() > 3 ? "; ..." : "") +
         "); run 'vantage validate " + file + "' for the list, and plan it again";
}

void RefuseInconsistentMission(const Mission& mission, const std::string& file) {
  const std::string message = InconsistencyMessage(mission, file);
  if (!message.empty()) throw InputError(file, message);
}

}  // namespace vantage
