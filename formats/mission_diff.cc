#include "formats/mission_diff.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <sstream>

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

void Flatten(const Json& j, const std::string& path, std::vector<MissionField>* out) {
  // Objects are walked; arrays of numbers (positions) and scalars are leaves.
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it) Flatten(it.value(), path + "." + it.key(), out);
    return;
  }
  out->push_back({path, j.dump()});
}

// Longest common subsequence of two sequences of keys: which elements keep their relative
// order. Returns a flag per element of `b`.
std::vector<bool> InCommonOrder(const std::vector<int>& a, const std::vector<int>& b) {
  const size_t n = a.size(), m = b.size();
  std::vector<std::vector<int>> L(n + 1, std::vector<int>(m + 1, 0));
  for (size_t i = n; i-- > 0;)
    for (size_t k = m; k-- > 0;)
      L[i][k] = a[i] == b[k] ? L[i + 1][k + 1] + 1 : std::max(L[i + 1][k], L[i][k + 1]);
  std::vector<bool> keep(m, false);
  size_t i = 0, k = 0;
  while (i < n && k < m) {
    if (a[i] == b[k]) {
      keep[k] = true;
      ++i;
      ++k;
    } else if (L[i + 1][k] >= L[i][k + 1]) {
      ++i;
    } else {
      ++k;
    }
  }
  return keep;
}

bool InsideBox(const Segment& s, const Eigen::Vector3d& p, double pad) {
  const Eigen::Vector3d local = s.axes_W.transpose() * (p - s.center_W);
  for (int a = 0; a < 3; ++a)
    if (std::abs(local[a]) > 0.5 * s.extent_m[a] + pad) return false;
  return true;
}

// Uncovered samples per segment: each stats.uncovered region goes to the first segment (by id)
// whose box, padded by 0.5 m (the regions are 1 m cells), holds its centre.
std::map<int, int> UncoveredBySegment(const Mission& m) {
  std::map<int, int> out;
  for (const UncoveredRegion& u : m.stats.uncovered) {
    const Segment* best = nullptr;
    for (const Segment& s : m.segments) {
      if (InsideBox(s, u.center_W, 0.5) && (!best || s.id < best->id)) best = &s;
    }
    if (best) out[best->id.value()] += u.sample_count;
  }
  return out;
}

}  // namespace

Status MissionDiffOptions::Validate() const {
  if (!(position_tolerance_m >= 0 && position_tolerance_m < 1e6))
    return Status::InvalidArgument("position_tolerance_m must be >= 0 m");
  if (!(yaw_tolerance_rad >= 0 && yaw_tolerance_rad <= kPi))
    return Status::InvalidArgument("yaw_tolerance_rad must be in [0, pi] (0 to 180 degrees)");
  return Status::Ok();
}

std::vector<MissionField> MissionScalarFields(const Mission& m) {
  std::vector<MissionField> out;
  out.push_back({"provenance.input_file", Json(m.provenance.input_file).dump()});
  out.push_back({"provenance.input_sha256", Json(m.provenance.input_sha256).dump()});
  out.push_back({"provenance.tool_version", Json(m.provenance.tool_version).dump()});
  const CameraModel& c = m.camera;
  out.push_back({"camera.horizontal_fov_rad", Json(Round(c.horizontal_fov_rad, 6)).dump()});
  out.push_back({"camera.vertical_fov_rad", Json(Round(c.vertical_fov_rad, 6)).dump()});
  out.push_back({"camera.min_range_m", Json(Round(c.min_range_m, 4)).dump()});
  out.push_back({"camera.max_range_m", Json(Round(c.max_range_m, 4)).dump()});
  out.push_back({"camera.pitch_rad", Json(Round(c.pitch_rad, 6)).dump()});
  out.push_back({"camera.max_incidence_rad", Json(Round(c.max_incidence_rad, 6)).dump()});
  out.push_back({"camera.frame_rate_hz", Json(Round(c.frame_rate_hz, 4)).dump()});
  const VehicleLimits& l = m.limits;
  out.push_back({"limits.drone_radius_m", Json(Round(l.drone_radius_m, 4)).dump()});
  out.push_back({"limits.safety_margin_m", Json(Round(l.safety_margin_m, 4)).dump()});
  out.push_back({"limits.max_speed_mps", Json(Round(l.max_speed_mps, 4)).dump()});
  out.push_back({"limits.max_accel_mps2", Json(Round(l.max_accel_mps2, 4)).dump()});
  out.push_back({"limits.max_yaw_rate_radps", Json(Round(l.max_yaw_rate_radps, 6)).dump()});
  const Json options = Json::parse(m.planner_options_json, nullptr, false);
  if (options.is_object()) Flatten(options, "planner_options", &out);
  out.push_back({"start.position", internal::Vec(m.start_p_W).dump()});
  out.push_back({"start.yaw", Json(Round(m.start_yaw_rad, 5)).dump()});
  out.push_back({"return_to_start", Json(m.return_to_start).dump()});
  out.push_back({"bounds.min", internal::Vec(m.bounds_min_W).dump()});
  out.push_back({"bounds.max", internal::Vec(m.bounds_max_W).dump()});
  if (m.reference_octomap) {
    out.push_back({"reference_octomap.file", Json(m.reference_octomap->file).dump()});
    out.push_back({"reference_octomap.sha256", Json(m.reference_octomap->sha256).dump()});
    out.push_back(
        {"reference_octomap.resolution", Json(Round(m.reference_octomap->resolution_m, 4)).dump()});
  } else {
    out.push_back({"reference_octomap", "null"});
  }
  return out;
}

int MissionDiff::moved_count() const {
  return static_cast<int>(std::count_if(matches.begin(), matches.end(),
                                        [](const ViewpointMatch& v) { return v.moved; }));
}
int MissionDiff::renumbered_count() const {
  return static_cast<int>(std::count_if(matches.begin(), matches.end(),
                                        [](const ViewpointMatch& v) { return v.by_position; }));
}
int MissionDiff::changed_fields_count() const {
  return static_cast<int>(
      std::count_if(matches.begin(), matches.end(),
                    [](const ViewpointMatch& v) { return !v.field_changes.empty(); }));
}
bool MissionDiff::equivalent() const {
  if (!added.empty() || !removed.empty() || !order_moves.empty() || !option_changes.empty() ||
      !provenance_changes.empty() || !segment_changes.empty() || legs.rerouted > 0 ||
      legs.new_pairs > 0 || legs.gone_pairs > 0 || legs.old_count != legs.new_count)
    return false;
  if (moved_count() > 0 || renumbered_count() > 0 || changed_fields_count() > 0) return false;
  for (const StatChange& s : stats)
    if (s.old_value != s.new_value) return false;
  return true;
}

MissionDiff DiffMissions(const Mission& a, const Mission& b, const MissionDiffOptions& options) {
  MissionDiff d;
  const double pos_tol = options.position_tolerance_m;
  const double yaw_tol = options.yaw_tolerance_rad;

  // ---- Viewpoints: by id, then by pose.
  std::map<int, int> a_by_id, b_by_id;
  for (size_t i = 0; i < a.viewpoints.size(); ++i)
    a_by_id.emplace(a.viewpoints[i].id.value(), int(i));
  for (size_t i = 0; i < b.viewpoints.size(); ++i)
    b_by_id.emplace(b.viewpoints[i].id.value(), int(i));
  std::vector<int> a_match(a.viewpoints.size(), -1), b_match(b.viewpoints.size(), -1);
  std::vector<bool> b_by_pose(b.viewpoints.size(), false);
  for (size_t i = 0; i < a.viewpoints.size(); ++i) {
    auto it = b_by_id.find(a.viewpoints[i].id.value());
    if (it != b_by_id.end() && b_match[it->second] < 0 &&
        a_by_id[a.viewpoints[i].id.value()] == int(i)) {
      a_match[i] = it->second;
      b_match[it->second] = int(i);
    }
  }
  for (size_t i = 0; i < a.viewpoints.size(); ++i) {
    if (a_match[i] >= 0) continue;
    int best = -1;
    double best_d = 0;
    for (size_t k = 0; k < b.viewpoints.size(); ++k) {
      if (b_match[k] >= 0) continue;
      const double dist = (a.viewpoints[i].p_W - b.viewpoints[k].p_W).norm();
      const double dyaw = std::abs(WrapAngle(b.viewpoints[k].yaw_rad - a.viewpoints[i].yaw_rad));
      if (dist <= pos_tol && dyaw <= yaw_tol && (best < 0 || dist < best_d)) {
        best = int(k);
        best_d = dist;
      }
    }
    if (best >= 0) {
      a_match[i] = best;
      b_match[best] = int(i);
      b_by_pose[best] = true;
    }
  }
  for (size_t k = 0; k < b.viewpoints.size(); ++k) {
    const Viewpoint& nv = b.viewpoints[k];
    if (b_match[k] < 0) {
      d.added.push_back({nv.id, nv.segment, int(k), nv.p_W, nv.yaw_rad, nv.repair});
      continue;
    }
    const Viewpoint& ov = a.viewpoints[b_match[k]];
    ViewpointMatch mt;
    mt.old_id = ov.id;
    mt.new_id = nv.id;
    mt.old_index = b_match[k];
    mt.new_index = int(k);
    mt.old_p_W = ov.p_W;
    mt.new_p_W = nv.p_W;
    mt.old_yaw_rad = ov.yaw_rad;
    mt.new_yaw_rad = nv.yaw_rad;
    mt.distance_m = (nv.p_W - ov.p_W).norm();
    mt.yaw_change_rad = WrapAngle(nv.yaw_rad - ov.yaw_rad);
    mt.moved = mt.distance_m > pos_tol || std::abs(mt.yaw_change_rad) > yaw_tol;
    mt.by_position = b_by_pose[k];
    if (ov.segment != nv.segment)
      mt.field_changes.push_back("segment " + std::to_string(ov.segment.value()) + " -> " +
                                 std::to_string(nv.segment.value()));
    if (ov.repair != nv.repair)
      mt.field_changes.push_back(std::string("repair ") + (ov.repair ? "true" : "false") + " -> " +
                                 (nv.repair ? "true" : "false"));
    if (ov.cluster != nv.cluster)
      mt.field_changes.push_back("cluster " + std::to_string(ov.cluster.value()) + " -> " +
                                 std::to_string(nv.cluster.value()));
    d.matches.push_back(mt);
  }
  for (size_t i = 0; i < a.viewpoints.size(); ++i) {
    if (a_match[i] >= 0) continue;
    const Viewpoint& ov = a.viewpoints[i];
    d.removed.push_back({ov.id, ov.segment, int(i), ov.p_W, ov.yaw_rad, ov.repair});
  }

  // ---- Flight order: the matched viewpoints off the longest common subsequence moved;
  // consecutive runs that were also consecutive before are one move.
  std::vector<int> old_seq, new_seq;  // keys: old indices
  std::vector<int> new_index_of;      // new_seq[r] is flown at b.viewpoints[new_index_of[r]]
  for (size_t i = 0; i < a.viewpoints.size(); ++i)
    if (a_match[i] >= 0) old_seq.push_back(int(i));
  for (size_t k = 0; k < b.viewpoints.size(); ++k) {
    if (b_match[k] < 0) continue;
    new_seq.push_back(b_match[k]);
    new_index_of.push_back(int(k));
  }
  const std::vector<bool> keep = InCommonOrder(old_seq, new_seq);
  std::map<int, int> rank_in_old;  // old index -> rank among the matched
  for (size_t r = 0; r < old_seq.size(); ++r) rank_in_old[old_seq[r]] = int(r);
  for (size_t r = 0; r < new_seq.size();) {
    if (keep[r]) {
      ++r;
      continue;
    }
    OrderMove mv;
    mv.new_first_index = new_index_of[r];
    mv.old_first_index = new_seq[r];
    mv.new_after = mv.new_first_index > 0 ? b.viewpoints[mv.new_first_index - 1].id : ViewpointId();
    size_t e = r;
    while (e < new_seq.size() && !keep[e] &&
           (e == r || rank_in_old[new_seq[e]] == rank_in_old[new_seq[e - 1]] + 1)) {
      mv.ids.push_back(b.viewpoints[new_index_of[e]].id);
      ++e;
    }
    d.order_moves.push_back(mv);
    r = e;
  }

  // ---- Scalar fields: options and provenance.
  const std::vector<MissionField> fa = MissionScalarFields(a), fb = MissionScalarFields(b);
  std::map<std::string, std::string> va, vb;
  for (const auto& f : fa) va[f.path] = f.value;
  for (const auto& f : fb) vb[f.path] = f.value;
  std::vector<std::string> paths;  // document order: new's, then old-only ones
  std::set<std::string> seen;
  for (const auto& f : fb)
    if (seen.insert(f.path).second) paths.push_back(f.path);
  for (const auto& f : fa)
    if (seen.insert(f.path).second) paths.push_back(f.path);
  for (const std::string& p : paths) {
    const std::string ov = va.count(p) ? va[p] : "(absent)";
    const std::string nv = vb.count(p) ? vb[p] : "(absent)";
    if (ov == nv) continue;
    const bool provenance = p.rfind("provenance.", 0) == 0 || p.rfind("reference_octomap", 0) == 0;
    (provenance ? d.provenance_changes : d.option_changes).push_back({p, ov, nv});
  }

  // ---- Segments.
  std::map<int, const Segment*> sa, sb;
  for (const Segment& s : a.segments) sa.emplace(s.id.value(), &s);
  for (const Segment& s : b.segments) sb.emplace(s.id.value(), &s);
  std::set<int> segment_ids;
  for (const auto& [id, s] : sa) segment_ids.insert(id);
  for (const auto& [id, s] : sb) segment_ids.insert(id);
  std::map<int, int> vp_a, vp_b;
  for (const Viewpoint& v : a.viewpoints) ++vp_a[v.segment.value()];
  for (const Viewpoint& v : b.viewpoints) ++vp_b[v.segment.value()];
  std::map<int, int> unc_a = UncoveredBySegment(a), unc_b = UncoveredBySegment(b);
  for (int id : segment_ids) {
    const Segment* os = sa.count(id) ? sa[id] : nullptr;
    const Segment* ns = sb.count(id) ? sb[id] : nullptr;
    SegmentChange ch;
    ch.id = SegmentId(id);
    if (!os || !ns) {
      const Segment& s = os ? *os : *ns;
      ch.kind = os ? SegmentChange::Kind::kRemoved : SegmentChange::Kind::kAdded;
      ch.details.push_back("centre " + P(s.center_W) + ", normal " + P(s.normal_W) + ", " +
                           Fmt("%.2f", s.area_m2) + " m^2, " + std::to_string(s.sample_count) +
                           " samples");
      d.segment_changes.push_back(ch);
    } else {
      const double moved = (ns->center_W - os->center_W).norm();
      if (moved > pos_tol)
        ch.details.push_back("centre moved " + Fmt("%.2f", moved) + " m " + P(os->center_W) +
                             " -> " + P(ns->center_W));
      const double turn = std::acos(std::clamp(os->normal_W.dot(ns->normal_W), -1.0, 1.0));
      if (turn > yaw_tol) ch.details.push_back("normal turned " + Deg(turn) + " deg");
      if ((ns->extent_m - os->extent_m).cwiseAbs().maxCoeff() > pos_tol)
        ch.details.push_back("extent " + P(os->extent_m) + " -> " + P(ns->extent_m));
      if (os->sample_count != ns->sample_count)
        ch.details.push_back("samples " + std::to_string(os->sample_count) + " -> " +
                             std::to_string(ns->sample_count));
      if (std::abs(os->area_m2 - ns->area_m2) > 1e-3)
        ch.details.push_back("area " + Fmt("%.2f", os->area_m2) + " -> " +
                             Fmt("%.2f", ns->area_m2) + " m^2");
      if (std::abs(os->reachable_fraction - ns->reachable_fraction) > 1e-4)
        ch.details.push_back("reachable fraction " + Fmt("%.4f", os->reachable_fraction) + " -> " +
                             Fmt("%.4f", ns->reachable_fraction));
      if (os->opposite != ns->opposite)
        ch.details.push_back(
            "opposite " + (os->opposite ? std::to_string(os->opposite->value()) : "null") + " -> " +
            (ns->opposite ? std::to_string(ns->opposite->value()) : "null"));
      if (!ch.details.empty()) d.segment_changes.push_back(ch);
    }
    // Coverage evidence, for segments in the old mission.
    if (os) {
      SegmentCoverageLoss loss;
      loss.id = SegmentId(id);
      loss.old_viewpoints = vp_a[id];
      loss.new_viewpoints = ns ? vp_b[id] : 0;
      loss.old_uncovered_samples = unc_a[id];
      loss.new_uncovered_samples = ns ? unc_b[id] : os->sample_count;
      if (loss.new_viewpoints < loss.old_viewpoints ||
          loss.new_uncovered_samples > loss.old_uncovered_samples)
        d.coverage_losses.push_back(loss);
    }
  }

  // ---- Stats.
  auto stat = [&d](const char* name, const char* unit, double o, double n) {
    d.stats.push_back({name, unit, o, n});
  };
  stat("viewpoints", "", double(a.viewpoints.size()), double(b.viewpoints.size()));
  stat("segments", "", double(a.segments.size()), double(b.segments.size()));
  stat("path_length", "m", a.stats.path_length_m, b.stats.path_length_m);
  stat("flight_time_estimate", "s", a.stats.flight_time_s, b.stats.flight_time_s);
  stat("predicted_coverage", "", a.stats.predicted_coverage, b.stats.predicted_coverage);
  stat("target_samples", "", a.stats.target_samples, b.stats.target_samples);
  stat("covered_samples", "", a.stats.covered_samples, b.stats.covered_samples);
  stat("unreachable_samples", "", a.stats.unreachable_samples, b.stats.unreachable_samples);
  stat("viewpoints_repair", "", a.stats.viewpoints_repair, b.stats.viewpoints_repair);
  stat("legs_through_walls", "", a.stats.legs_through_walls, b.stats.legs_through_walls);

  // ---- Legs, by their from/to pair.
  auto key = [](const Leg& l) { return std::make_pair(l.from.value(), l.to.value()); };
  std::map<std::pair<int, int>, const Leg*> la, lb;
  for (const Leg& l : a.legs) la.emplace(key(l), &l);
  for (const Leg& l : b.legs) lb.emplace(key(l), &l);
  d.legs.old_count = int(a.legs.size());
  d.legs.new_count = int(b.legs.size());
  for (const Leg& l : b.legs) {
    auto it = la.find(key(l));
    if (it == la.end()) {
      ++d.legs.new_pairs;
      continue;
    }
    const Leg& o = *it->second;
    bool same = o.path_W.size() == l.path_W.size();
    for (size_t k = 0; same && k < l.path_W.size(); ++k)
      same = (o.path_W[k] - l.path_W[k]).norm() <= pos_tol;
    if (!same) {
      ++d.legs.rerouted;
      d.legs.rerouted_details.push_back(
          Id(l.from) + " -> " + Id(l.to) + ": " + Fmt("%.2f", o.length_m) + " m (" +
          std::to_string(o.path_W.size()) + " points) -> " + Fmt("%.2f", l.length_m) + " m (" +
          std::to_string(l.path_W.size()) + " points)");
    }
  }
  for (const Leg& l : a.legs)
    if (!lb.count(key(l))) ++d.legs.gone_pairs;
  return d;
}

}  // namespace vantage
