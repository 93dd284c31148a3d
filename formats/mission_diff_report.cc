// The mission diff's reports: the text a reviewer reads and the JSON a tool reads (the
// comparison itself is in mission_diff.cc).
#include "formats/mission_diff.h"

#include <sstream>
#include <string>
#include <vector>

#include "core/common/angles.h"
#include "formats/internal/diff_text.h"
#include "formats/internal/json_util.h"

namespace vantage {

using diff_internal::Deg;
using diff_internal::Fmt;
using diff_internal::Id;
using diff_internal::P;
using diff_internal::Signed;
using internal::Json;
using internal::Round;

namespace {

std::string StatLine(const StatChange& s) {
  std::ostringstream o;
  auto v = [&s](double x) {
    if (s.name == "predicted_coverage") return Fmt("%.2f %%", 100.0 * x);
    if (s.unit == std::string("m")) return Fmt("%.2f m", x);
    if (s.unit == std::string("s")) return Fmt("%.1f s", x);
    return Fmt("%.0f", x);
  };
  o << v(s.old_value);
  if (s.old_value == s.new_value) {
    o << " (unchanged)";
  } else {
    o << " -> " << v(s.new_value) << " (";
    if (s.name == "predicted_coverage")
      o << Signed("%.2f", 100.0 * (s.new_value - s.old_value)) << " points";
    else if (s.unit == std::string("m"))
      o << Signed("%.2f", s.new_value - s.old_value) << " m";
    else if (s.unit == std::string("s"))
      o << Signed("%.1f", s.new_value - s.old_value) << " s";
    else
      o << Signed("%.0f", s.new_value - s.old_value);
    o << ")";
  }
  return o.str();
}

std::string Ids(const std::vector<ViewpointId>& ids) {
  std::string s;
  for (size_t i = 0; i < ids.size(); ++i) s += (i ? ", " : "") + std::to_string(ids[i].value());
  return s;
}

}  // namespace

std::string MissionDiffText(const MissionDiff& d, const std::string& old_label,
                            const std::string& new_label) {
  std::ostringstream o;
  o << "--- " << old_label << "\n+++ " << new_label << "\n";
  if (d.equivalent()) {
    o << "equivalent: no change beyond the tolerances\n";
    return o.str();
  }
  // Summary, like git diff --stat: one line per part, then the numbers that matter.
  auto count = [](const char* name, double old_n, double new_n) {
    std::string s = std::string(" ") + name;
    s.resize(13, ' ');
    char buf[48];
    std::snprintf(buf, sizeof(buf), "%.0f -> %.0f", old_n, new_n);
    std::string c = buf;
    c.resize(12, ' ');
    return s + c + "| ";
  };
  int seg_added = 0, seg_removed = 0, seg_changed = 0;
  for (const auto& s : d.segment_changes) {
    if (s.kind == SegmentChange::Kind::kAdded) ++seg_added;
    if (s.kind == SegmentChange::Kind::kRemoved) ++seg_removed;
    if (s.kind == SegmentChange::Kind::kChanged) ++seg_changed;
  }
  const int field_changed = d.changed_fields_count();
  o << count("viewpoints", d.stats[0].old_value, d.stats[0].new_value) << d.added.size()
    << " added, " << d.removed.size() << " removed, " << d.moved_count() << " moved, "
    << d.renumbered_count() << " renumbered, " << d.order_moves.size() << " order move"
    << (d.order_moves.size() == 1 ? "" : "s");
  if (field_changed) o << ", " << field_changed << " with other fields changed";
  o << "\n";
  o << count("segments", d.stats[1].old_value, d.stats[1].new_value) << seg_added << " added, "
    << seg_removed << " removed, " << seg_changed << " changed, " << d.coverage_losses.size()
    << " may have lost coverage\n";
  o << count("legs", d.legs.old_count, d.legs.new_count) << d.legs.rerouted << " rerouted, "
    << d.legs.new_pairs << " new, " << d.legs.gone_pairs << " gone\n";
  auto label = [](const char* name) {
    std::string s = std::string(" ") + name;
    s.resize(25, ' ');
    return s + "| ";
  };
  o << label("options") << d.option_changes.size() << " changed\n";
  o << label("provenance") << d.provenance_changes.size() << " changed\n";
  for (const StatChange& s : d.stats) {
    std::string name = s.name == "flight_time_estimate" ? "flight time"
                       : s.name == "predicted_coverage" ? "coverage"
                       : s.name == "path_length"        ? "path length"
                                                        : "";
    if (name.empty()) continue;
    name.resize(12, ' ');
    o << " " << name << StatLine(s) << "\n";
  }

  // Details.
  if (!d.added.empty()) {
    o << "\nadded viewpoints:\n";
    for (const auto& v : d.added)
      o << "+ viewpoint " << v.id << " (segment " << v.segment << (v.repair ? ", repair" : "")
        << ") at " << P(v.p_W) << " yaw " << Deg(v.yaw_rad) << " deg, flown #" << v.index << "\n";
  }
  if (!d.removed.empty()) {
    o << "\nremoved viewpoints:\n";
    for (const auto& v : d.removed)
      o << "- viewpoint " << v.id << " (segment " << v.segment << (v.repair ? ", repair" : "")
        << ") at " << P(v.p_W) << " yaw " << Deg(v.yaw_rad) << " deg, was flown #" << v.index
        << "\n";
  }
  bool header = false;
  for (const auto& m : d.matches) {
    if (!m.moved && !m.by_position && m.field_changes.empty()) continue;
    if (!header) o << "\nchanged viewpoints:\n";
    header = true;
    o << "~ viewpoint " << m.new_id;
    if (m.by_position) o << " (was " << m.old_id << ", matched by pose)";
    o << ":";
    std::string sep = " ";
    if (m.moved) {
      o << " moved " << Fmt("%.2f", m.distance_m) << " m " << P(m.old_p_W) << " -> " << P(m.new_p_W)
        << ", yaw "
        << (m.yaw_change_rad == 0.0 ? std::string("unchanged")
                                    : Signed("%.1f", m.yaw_change_rad * 180.0 / kPi) + " deg");
      sep = "; ";
    }
    for (const auto& f : m.field_changes) {
      o << sep << f;
      sep = ", ";
    }
    o << "\n";
  }
  if (!d.order_moves.empty()) {
    o << "\nflight order:\n";
    for (const auto& mv : d.order_moves) {
      o << "> viewpoint" << (mv.ids.size() == 1 ? " " : "s ") << Ids(mv.ids);
      if (mv.ids.size() > 1) o << " (" << mv.ids.size() << ")";
      o << " moved from #" << mv.old_first_index << " to #" << mv.new_first_index << ", now after "
        << (mv.new_after.is_valid() ? "viewpoint " + std::to_string(mv.new_after.value())
                                    : std::string("the start"))
        << "\n";
    }
  }
  if (!d.option_changes.empty()) {
    o << "\nchanged options:\n";
    for (const auto& f : d.option_changes)
      o << "~ " << f.path << ": " << f.old_value << " -> " << f.new_value << "\n";
  }
  if (!d.provenance_changes.empty()) {
    o << "\nchanged provenance:\n";
    for (const auto& f : d.provenance_changes)
      o << "~ " << f.path << ": " << f.old_value << " -> " << f.new_value << "\n";
  }
  if (!d.segment_changes.empty()) {
    o << "\nsegments:\n";
    for (const auto& s : d.segment_changes) {
      const char* mark = s.kind == SegmentChange::Kind::kAdded     ? "+ segment "
                         : s.kind == SegmentChange::Kind::kRemoved ? "- segment "
                                                                   : "~ segment ";
      o << mark << s.id << ": ";
      for (size_t i = 0; i < s.details.size(); ++i) o << (i ? ", " : "") << s.details[i];
      o << "\n";
    }
  }
  if (!d.coverage_losses.empty()) {
    o << "\nsegments that may have lost predicted coverage:\n";
    for (const auto& l : d.coverage_losses) {
      o << "! segment " << l.id << ": viewpoints " << l.old_viewpoints << " -> " << l.new_viewpoints
        << ", uncovered samples " << l.old_uncovered_samples << " -> " << l.new_uncovered_samples
        << "\n";
    }
  }
  if (!d.legs.rerouted_details.empty()) {
    o << "\nrerouted legs:\n";
    for (const auto& s : d.legs.rerouted_details) o << "~ leg " << s << "\n";
  }
  return o.str();
}

std::string MissionDiffJson(const MissionDiff& d, const std::string& old_label,
                            const std::string& new_label, const MissionDiffOptions& options) {
  using internal::Vec;
  Json j = Json::object();
  j["format"] = "vantage.mission_diff";
  j["version"] = 1;
  j["old"] = old_label;
  j["new"] = new_label;
  j["position_tolerance_m"] = Round(options.position_tolerance_m, 6);
  j["yaw_tolerance_rad"] = Round(options.yaw_tolerance_rad, 6);
  j["equivalent"] = d.equivalent();
  Json summary = Json::object();
  summary["viewpoints_added"] = d.added.size();
  summary["viewpoints_removed"] = d.removed.size();
  summary["viewpoints_moved"] = d.moved_count();
  summary["viewpoints_renumbered"] = d.renumbered_count();
  summary["order_moves"] = d.order_moves.size();
  summary["options_changed"] = d.option_changes.size();
  summary["provenance_changed"] = d.provenance_changes.size();
  summary["segments_changed"] = d.segment_changes.size();
  summary["segments_losing_coverage"] = d.coverage_losses.size();
  summary["legs_rerouted"] = d.legs.rerouted;
  j["summary"] = summary;
  Json stats = Json::object();
  for (const auto& s : d.stats) {
    if (s.unit.empty() && s.name != "predicted_coverage") {
      const auto o = static_cast<int64_t>(s.old_value), n = static_cast<int64_t>(s.new_value);
      stats[s.name] = Json{{"old", o}, {"new", n}, {"change", n - o}};
      continue;
    }
    const int dec = s.name == "predicted_coverage" ? 6 : 4;
    stats[s.name] = Json{{"old", Round(s.old_value, dec)},
                         {"new", Round(s.new_value, dec)},
                         {"change", Round(s.new_value - s.old_value, dec)}};
  }
  j["stats"] = stats;
  auto side = [](const ViewpointSide& v) {
    return Json{{"id", v.id.value()},     {"segment", v.segment.value()}, {"index", v.index},
                {"position", Vec(v.p_W)}, {"yaw", Round(v.yaw_rad, 5)},   {"repair", v.repair}};
  };
  j["added"] = Json::array();
  for (const auto& v : d.added) j["added"].push_back(side(v));
  j["removed"] = Json::array();
  for (const auto& v : d.removed) j["removed"].push_back(side(v));
  j["changed"] = Json::array();
  for (const auto& m : d.matches) {
    if (!m.moved && !m.by_position && m.field_changes.empty()) continue;
    j["changed"].push_back(Json{{"old_id", m.old_id.value()},
                                {"new_id", m.new_id.value()},
                                {"old_position", Vec(m.old_p_W)},
                                {"new_position", Vec(m.new_p_W)},
                                {"distance", Round(m.distance_m, 4)},
                                {"yaw_change", Round(m.yaw_change_rad, 5)},
                                {"moved", m.moved},
                                {"matched_by_pose", m.by_position},
                                {"fields", m.field_changes}});
  }
  j["order_moves"] = Json::array();
  for (const auto& mv : d.order_moves) {
    Json ids = Json::array();
    for (auto id : mv.ids) ids.push_back(id.value());
    j["order_moves"].push_back(
        Json{{"ids", ids},
             {"old_index", mv.old_first_index},
             {"new_index", mv.new_first_index},
             {"after", mv.new_after.is_valid() ? Json(mv.new_after.value()) : Json("start")}});
  }
  auto fields = [](const std::vector<FieldChange>& v) {
    Json a = Json::array();
    for (const auto& f : v)
      a.push_back(Json{{"path", f.path}, {"old", f.old_value}, {"new", f.new_value}});
    return a;
  };
  j["options"] = fields(d.option_changes);
  j["provenance"] = fields(d.provenance_changes);
  j["segments"] = Json::array();
  for (const auto& s : d.segment_changes) {
    j["segments"].push_back(Json{{"id", s.id.value()},
                                 {"kind", s.kind == SegmentChange::Kind::kAdded     ? "added"
                                          : s.kind == SegmentChange::Kind::kRemoved ? "removed"
                                                                                    : "changed"},
                                 {"details", s.details}});
  }
  j["coverage_losses"] = Json::array();
  for (const auto& l : d.coverage_losses) {
    j["coverage_losses"].push_back(Json{{"segment", l.id.value()},
                                        {"old_viewpoints", l.old_viewpoints},
                                        {"new_viewpoints", l.new_viewpoints},
                                        {"old_uncovered_samples", l.old_uncovered_samples},
                                        {"new_uncovered_samples", l.new_uncovered_samples}});
  }
  j["legs"] = Json{{"old", d.legs.old_count},         {"new", d.legs.new_count},
                   {"rerouted", d.legs.rerouted},     {"new_pairs", d.legs.new_pairs},
                   {"gone_pairs", d.legs.gone_pairs}, {"rerouted_legs", d.legs.rerouted_details}};
  return internal::PrettyDump(j);
}

}  // namespace vantage
