#include "core/flight/track_memory.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

namespace vantage {
namespace {

// A coasting person turns back at most this often (at walls) before they are taken to stand.
constexpr int kMaxTurns = 4;

// Whether the horizontal segment a-b passes through the footprint of `track` (a person
// reported now hides what is behind them).
bool SegmentCrossesFootprint(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                             const DynamicObstacleTrack& track) {
  const Eigen::Vector2d half = track.half_size_m.head<2>().cwiseAbs();
  const Eigen::Vector2d d = (b - a).head<2>();
  const double length = d.norm();
  const int n = std::max(1, static_cast<int>(std::ceil(length / 0.05)));
  for (int k = 0; k <= n; ++k) {
    const Eigen::Vector2d p = a.head<2>() + d * (static_cast<double>(k) / n);
    const Eigen::Vector2d rel = (p - track.center_W.head<2>()).cwiseAbs();
    if (rel.x() <= half.x() && rel.y() <= half.y()) return true;
  }
  return false;
}

}  // namespace

Status TrackMemoryOptions::Validate() const {
  auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  auto bad = [](const char* field, const char* what) {
    return Status::InvalidArgument(std::string(field) + " " + what);
  };
  if (!positive(velocity_filter_s)) return bad("velocity_filter_s", "must be > 0");
  if (!(std::isfinite(max_coast_s) && max_coast_s >= 0.0)) {
    return bad("max_coast_s", "must be >= 0");
  }
  if (!(std::isfinite(growth_mps) && growth_mps >= 0.0)) return bad("growth_mps", "must be >= 0");
  if (!(std::isfinite(max_growth_m) && max_growth_m >= 0.0)) {
    return bad("max_growth_m", "must be >= 0");
  }
  if (!(std::isfinite(seen_empty_range_m) && seen_empty_range_m >= 0.0)) {
    return bad("seen_empty_range_m", "must be >= 0");
  }
  if (!(std::isfinite(reidentify_distance_m) && reidentify_distance_m >= 0.0)) {
    return bad("reidentify_distance_m", "must be >= 0");
  }
  if (!positive(prediction_step_s)) return bad("prediction_step_s", "must be > 0");
  if (!(std::isfinite(trail_s) && trail_s >= 0.0)) return bad("trail_s", "must be >= 0");
  if (!positive(trail_step_s)) return bad("trail_step_s", "must be > 0");
  return Status::Ok();
}

TrackMemory::TrackMemory(const TrackMemoryOptions& options) : options_(options) {}

int TrackMemory::coasting_count() const {
  int n = 0;
  for (const auto& [id, r] : tracks_) n += r.coasting ? 1 : 0;
  return n;
}

DynamicObstacleTrack TrackMemory::Coasted(const RememberedTrack& r, double t_s,
                                          const DistanceField* field) const {
  DynamicObstacleTrack track = r.last;
  const double age_s = std::max(0.0, t_s - r.last_seen_s);
  const double growth_m = std::min(options_.max_growth_m, options_.growth_mps * age_s);
  track.half_size_m.x() = std::abs(track.half_size_m.x()) + growth_m;
  track.half_size_m.y() = std::abs(track.half_size_m.y()) + growth_m;
  track.velocity_W = r.filtered_velocity_W;
  // Walk the filtered velocity forward, stopping where the (reported) footprint would come
  // nearer a wall than it was when last seen (people do not walk through walls; the "than
  // then" keeps the person's own trace in the map from stopping them).
  const double footprint_m =
      std::min(std::abs(r.last.half_size_m.x()), std::abs(r.last.half_size_m.y()));
  const double start_d = field != nullptr ? field->Distance(r.last.center_W, nullptr) : 0.0;
  // A person who reaches a wall they walk towards (the end of a corridor, a dead end) is taken
  // to turn back, not to stand there: unseen, they may be coming back.
  Eigen::Vector3d c = r.last.center_W;
  Eigen::Vector3d v = r.filtered_velocity_W;
  v.z() = 0.0;
  const int steps = static_cast<int>(std::ceil(age_s / options_.prediction_step_s - 1e-9));
  int turns = 0;
  for (int k = 1; k <= steps; ++k) {
    const double dt = std::min(k * options_.prediction_step_s, age_s) -
                      std::min((k - 1) * options_.prediction_step_s, age_s);
    const Eigen::Vector3d next = c + v * dt;
    if (field != nullptr) {
      const double d = field->Distance(next, nullptr);
      if (std::isfinite(d) && d < footprint_m && d < start_d) {
        if (++turns > kMaxTurns) {
          v.setZero();
          break;
        }
        v = -v;
        continue;
      }
    }
    c = next;
  }
  track.center_W = c;
  track.velocity_W = v;
  return track;
}

void TrackMemory::Update(
    double t_s, const std::vector<DynamicObstacleTrack>& reported,
    const Eigen::Vector3d& sensor_p_W,
    const std::function<bool(const Eigen::Vector3d&, const Eigen::Vector3d&)>& line_of_sight,
    const DistanceField* field) {
  if (!std::isfinite(t_s)) return;
  // Coasting tracks that a reported one (under another id) is close to: the same person, whose
  // trail the new id takes over.
  std::map<int, RememberedTrack> inherited;
  for (const DynamicObstacleTrack& r : reported) {
    if (tracks_.count(r.track_id) != 0) continue;
    for (auto it = tracks_.begin(); it != tracks_.end();) {
      bool same = false;
      if (it->second.coasting) {
        const DynamicObstacleTrack c = Coasted(it->second, t_s, field);
        const double growth_m =
            std::abs(c.half_size_m.x()) - std::abs(it->second.last.half_size_m.x());
        same =
            (c.center_W - r.center_W).head<2>().norm() <= options_.reidentify_distance_m + growth_m;
      }
      if (same) {
        RememberedTrack& heir = inherited[r.track_id];
        heir.trail_W.insert(heir.trail_W.end(), it->second.trail_W.begin(),
                            it->second.trail_W.end());
        heir.trail_t_s.insert(heir.trail_t_s.end(), it->second.trail_t_s.begin(),
                              it->second.trail_t_s.end());
      }
      it = same ? tracks_.erase(it) : std::next(it);
    }
  }
  // Appends a reported centre to a trail (every trail_step_s) and forgets what is older than
  // trail_s.
  auto extend_trail = [&](RememberedTrack* m, const Eigen::Vector3d& c) {
    if (options_.trail_s <= 0.0) return;
    if (m->trail_t_s.empty() || t_s - m->trail_t_s.back() >= options_.trail_step_s - 1e-9) {
      m->trail_W.push_back(c);
      m->trail_t_s.push_back(t_s);
    }
    size_t old = 0;
    while (old < m->trail_t_s.size() && m->trail_t_s[old] < t_s - options_.trail_s) ++old;
    if (old > 0) {
      m->trail_W.erase(m->trail_W.begin(), m->trail_W.begin() + static_cast<std::ptrdiff_t>(old));
      m->trail_t_s.erase(m->trail_t_s.begin(),
                         m->trail_t_s.begin() + static_cast<std::ptrdiff_t>(old));
    }
  };
  std::map<int, bool> in_report;
  for (const DynamicObstacleTrack& r : reported) {
    in_report[r.track_id] = true;
    auto it = tracks_.find(r.track_id);
    if (it == tracks_.end()) {
      RememberedTrack m;
      auto heir = inherited.find(r.track_id);
      if (heir != inherited.end()) {
        // Merged trails stay in time order.
        std::vector<size_t> order(heir->second.trail_t_s.size());
        for (size_t i = 0; i < order.size(); ++i) order[i] = i;
        std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
          return heir->second.trail_t_s[a] < heir->second.trail_t_s[b];
        });
        for (size_t i : order) {
          m.trail_W.push_back(heir->second.trail_W[i]);
          m.trail_t_s.push_back(heir->second.trail_t_s[i]);
        }
      }
      m.last = r;
      m.filtered_velocity_W = r.velocity_W;
      m.last_seen_s = t_s;
      extend_trail(&m, r.center_W);
      tracks_[r.track_id] = m;
      continue;
    }
    RememberedTrack& m = it->second;
    // The filter's step is the time since the previous report of this track.
    const double dt_s = std::max(0.0, t_s - m.last_seen_s);
    const double alpha = 1.0 - std::exp(-dt_s / options_.velocity_filter_s);
    m.filtered_velocity_W += alpha * (r.velocity_W - m.filtered_velocity_W);
    m.last = r;
    m.last_seen_s = t_s;
    m.coasting = false;
    extend_trail(&m, r.center_W);
  }
  for (auto it = tracks_.begin(); it != tracks_.end();) {
    if (in_report.count(it->first) != 0) {
      ++it;
      continue;
    }
    RememberedTrack& m = it->second;
    m.coasting = true;
    if (t_s - m.last_seen_s > options_.max_coast_s) {
      ++age_drops_;
      it = tracks_.erase(it);
      continue;
    }
    const Eigen::Vector3d c = Coasted(m, t_s, field).center_W;
    bool seen_empty =
        (c - sensor_p_W).head<2>().norm() <= options_.seen_empty_range_m && sensor_p_W.allFinite();
    if (seen_empty && line_of_sight) {
      const Eigen::Vector3d target(c.x(), c.y(), sensor_p_W.z());
      seen_empty = line_of_sight(sensor_p_W, target);
    }
    for (const DynamicObstacleTrack& r : reported) {
      if (!seen_empty) break;
      if (SegmentCrossesFootprint(sensor_p_W, c, r)) seen_empty = false;
    }
    if (seen_empty) {
      ++seen_empty_drops_;
      it = tracks_.erase(it);
      continue;
    }
    ++it;
  }
}

std::vector<DynamicObstacleTrack> TrackMemory::At(double t_s, const DistanceField* field,
                                                  bool filtered) const {
  std::vector<DynamicObstacleTrack> out;
  out.reserve(tracks_.size());
  for (const auto& [id, m] : tracks_) {
    if (m.coasting) {
      out.push_back(Coasted(m, t_s, field));  // Coasting: the filtered velocity either way.
      continue;
    }
    DynamicObstacleTrack p = m.last;
    p.center_W = m.last.PredictCenter(t_s - m.last_seen_s);
    if (filtered) p.velocity_W = m.filtered_velocity_W;
    out.push_back(p);
  }
  return out;
}

}  // namespace vantage
