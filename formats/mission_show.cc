#include "formats/mission_show.h"

#include <cstdio>
#include <sstream>

#include "core/common/angles.h"
#include "formats/mission_diff.h"

namespace vantage {
namespace {

std::string F(const char* format, double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), format, v == 0.0 ? 0.0 : v);
  return buf;
}
std::string P(const Eigen::Vector3d& p) {
  return "[" + F("%.4f", p.x()) + ", " + F("%.4f", p.y()) + ", " + F("%.4f", p.z()) + "]";
}
std::string Short(const Eigen::Vector3d& p) {
  return "[" + F("%.2f", p.x()) + ", " + F("%.2f", p.y()) + ", " + F("%.2f", p.z()) + "]";
}
std::string Yaw(double rad) {
  return F("%.5f", rad) + " rad (" + F("%.2f", rad * 180 / kPi) + " deg)";
}
std::string End(ViewpointId id) { return id.is_valid() ? std::to_string(id.value()) : "start"; }

}  // namespace

std::string MissionShowText(const Mission& m) {
  std::ostringstream o;
  o << "vantage mission, version 1 (frame ENU; metres, radians, seconds)\n";
  for (const MissionField& f : MissionScalarFields(m)) o << f.path << " = " << f.value << "\n";
  const MissionStats& s = m.stats;
  o << "stats.viewpoints = " << m.viewpoints.size() << "\n";
  o << "stats.segments = " << m.segments.size() << "\n";
  o << "stats.path_length = " << F("%.3f", s.path_length_m) << " m\n";
  o << "stats.flight_time_estimate = " << F("%.2f", s.flight_time_s) << " s\n";
  o << "stats.predicted_coverage = " << F("%.6f", s.predicted_coverage) << "\n";
  o << "stats.target_samples = " << s.target_samples << "\n";
  o << "stats.covered_samples = " << s.covered_samples << "\n";
  o << "stats.unreachable_samples = " << s.unreachable_samples << "\n";
  o << "stats.viewpoints_moved = " << s.viewpoints_moved << "\n";
  o << "stats.viewpoints_repair = " << s.viewpoints_repair << "\n";
  o << "stats.legs_through_walls = " << s.legs_through_walls << "\n";
  for (const DroppedViewpoint& d : s.dropped) {
    o << "dropped: segment " << d.segment << " at " << P(d.p_W) << " yaw " << Yaw(d.yaw_rad) << ": "
      << d.reason << "\n";
  }
  for (const UncoveredRegion& u : s.uncovered) {
    o << "uncovered: " << u.sample_count << " samples, " << F("%.3f", u.area_m2) << " m^2 around "
      << Short(u.center_W) << "\n";
  }
  for (const Segment& g : m.segments) {
    o << "segment " << g.id << ": centre " << P(g.center_W) << " normal " << Short(g.normal_W)
      << " extent " << Short(g.extent_m) << " area " << F("%.3f", g.area_m2) << " m^2 samples "
      << g.sample_count << " reachable " << F("%.4f", g.reachable_fraction) << " opposite "
      << (g.opposite ? std::to_string(g.opposite->value()) : "none") << "\n";
  }
  for (const Viewpoint& v : m.viewpoints) {
    o << "viewpoint " << v.id << ": segment " << v.segment << " at " << P(v.p_W) << " yaw "
      << Yaw(v.yaw_rad) << (v.repair ? " repair" : "") << "\n";
  }
  for (const Leg& l : m.legs) {
    o << "leg " << End(l.from) << " -> " << End(l.to) << ": " << F("%.4f", l.length_m) << " m";
    if (l.path_W.size() > 2) {
      o << " via";
      for (size_t k = 1; k + 1 < l.path_W.size(); ++k) o << " " << Short(l.path_W[k]);
    } else {
      o << " straight";
    }
    o << "\n";
  }
  return o.str();
}

}  // namespace vantage
