// Giving way: the options, person paths, conflicts, braking rests and refuges. The people
// guard, declared in give_way.h too, is in people_guard.cc.
#include "core/flight/give_way.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <deque>
#include <limits>

#include "core/geometry/grid_search.h"

namespace vantage {
namespace {

// Bound of search_radius_m / resolution_m: the refuge grid stays below a million cells.
constexpr double kMaxSearchCellsPerSide = 500.0;

bool Moving(const GiveWayOptions& options, const DynamicObstacleTrack& track) {
  return track.velocity_W.head<2>().norm() >= options.min_track_speed_mps;
}

// Smallest distance from p_W to the track's column along a predicted path.
double DistanceToPath(const DynamicObstacleTrack& track, const std::vector<Eigen::Vector3d>& path,
                      const Eigen::Vector3d& p_W) {
  double d = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3d& c : path) d = std::min(d, DistanceToTrackColumn(track, c, p_W));
  return d;
}

}  // namespace

Status GiveWayOptions::Validate() const {
  auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  auto bad = [](const char* field, const char* what) {
    return Status::InvalidArgument(std::string(field) + " " + what);
  };
  if (!positive(trigger_distance_m)) return bad("trigger_distance_m", "must be > 0");
  if (!positive(conflict_horizon_s)) return bad("conflict_horizon_s", "must be > 0");
  if (!(std::isfinite(narrow_clearance_m) && narrow_clearance_m >= 0.0)) {
    return bad("narrow_clearance_m", "must be >= 0");
  }
  if (!(std::isfinite(min_track_speed_mps) && min_track_speed_mps >= 0.0)) {
    return bad("min_track_speed_mps", "must be >= 0");
  }
  if (!(std::isfinite(refuge_distance_m) && refuge_distance_m >= trigger_distance_m)) {
    return bad("refuge_distance_m", "must be >= trigger_distance_m");
  }
  if (!positive(retreat_sweep_s)) return bad("retreat_sweep_s", "must be > 0");
  if (!(std::isfinite(sweep_s) && sweep_s >= retreat_sweep_s)) {
    return bad("sweep_s", "must be >= retreat_sweep_s");
  }
  if (!positive(pass_distance_m)) return bad("pass_distance_m", "must be > 0");
  if (!positive(pass_margin_s)) return bad("pass_margin_s", "must be > 0");
  if (!positive(refuge_speed_mps)) return bad("refuge_speed_mps", "must be > 0");
  if (!positive(resolution_m)) return bad("resolution_m", "must be > 0");
  if (!(std::isfinite(search_radius_m) && search_radius_m >= resolution_m)) {
    return bad("search_radius_m", "must be >= resolution_m");
  }
  if (search_radius_m / resolution_m > kMaxSearchCellsPerSide) {
    return bad("search_radius_m", "must be at most 500 * resolution_m (the grid's size)");
  }
  if (!positive(prediction_step_s)) return bad("prediction_step_s", "must be > 0");
  if (!(std::isfinite(guard_clearance_m) && guard_clearance_m >= 0.0)) {
    return bad("guard_clearance_m", "must be >= 0");
  }
  if (!positive(guard_decel_mps2)) return bad("guard_decel_mps2", "must be > 0");
  if (!(std::isfinite(guard_margin_m) && guard_margin_m >= 0.0)) {
    return bad("guard_margin_m", "must be >= 0");
  }
  if (!positive(guard_restore_gain_hz)) return bad("guard_restore_gain_hz", "must be > 0");
  if (!positive(guard_aside_gain_hz)) return bad("guard_aside_gain_hz", "must be > 0");
  if (!(std::isfinite(guard_pass_clearance_m) && guard_pass_clearance_m >= 0.0 &&
        guard_pass_clearance_m <= guard_clearance_m)) {
    return bad("guard_pass_clearance_m", "must be >= 0 and at most guard_clearance_m");
  }
  if (!(std::isfinite(trail_distance_m) && trail_distance_m >= 0.0)) {
    return bad("trail_distance_m", "must be >= 0");
  }
  if (!(std::isfinite(trail_range_m) && trail_range_m >= 0.0)) {
    return bad("trail_range_m", "must be >= 0");
  }
  if (!positive(person_max_speed_mps)) return bad("person_max_speed_mps", "must be > 0");
  if (!(std::isfinite(evasion_speed_mps) && evasion_speed_mps > person_max_speed_mps)) {
    return bad("evasion_speed_mps",
               "must be > person_max_speed_mps (the drone must outrun a "
               "person to back away from them)");
  }
  if (!positive(evasion_accel_mps2)) return bad("evasion_accel_mps2", "must be > 0");
  if (!positive(max_wait_s)) return bad("max_wait_s", "must be > 0");
  if (!(std::isfinite(uncertainty_growth_mps) && uncertainty_growth_mps >= 0.0)) {
    return bad("uncertainty_growth_mps", "must be >= 0");
  }
  if (!positive(resume_horizon_s)) return bad("resume_horizon_s", "must be > 0");
  if (!positive(evade_horizon_s)) return bad("evade_horizon_s", "must be > 0");
  if (!positive(contact_distance_m)) return bad("contact_distance_m", "must be > 0");
  if (!positive(peek_horizon_s)) return bad("peek_horizon_s", "must be > 0");
  if (!(std::isfinite(peek_s) && peek_s >= 0.0)) return bad("peek_s", "must be >= 0");
  if (!(std::isfinite(reaction_s) && reaction_s >= 0.0)) return bad("reaction_s", "must be >= 0");
  if (!(std::isfinite(evade_gain_s) && evade_gain_s >= 0.0)) {
    return bad("evade_gain_s", "must be >= 0");
  }
  return Status::Ok();
}

std::vector<Eigen::Vector3d> PredictTrackPath(const DynamicObstacleTrack& track,
                                              const DistanceField* field, double horizon_s,
                                              double step_s) {
  std::vector<Eigen::Vector3d> path{track.center_W};
  if (!(step_s > 0.0) || !(horizon_s > 0.0)) return path;
  const double footprint_m =
      std::min(std::abs(track.half_size_m.x()), std::abs(track.half_size_m.y()));
  // Where the person stands now may read as occupied (LiDAR returns of the person that fell
  // outside their tracked box), so only an obstacle nearer than the one at the start stops
  // the prediction: a wall ahead, not the person's own trace.
  const double start_d = field != nullptr ? field->Distance(track.center_W, nullptr) : 0.0;
  const int steps = static_cast<int>(std::ceil(horizon_s / step_s - 1e-9));
  // People walk along walls, not into them: where the next step would bring the footprint
  // nearer a wall than it is now, the horizontal part of the velocity towards the wall is
  // dropped (a corridor's side wall turns the walk along the corridor; velocity noise across
  // it would otherwise stop the prediction after a few metres) and the prediction stops only
  // when nothing is left of it, or when the field gives no gradient.
  Eigen::Vector3d c = track.center_W;
  Eigen::Vector3d v = track.velocity_W;
  v.z() = 0.0;
  const double speed = v.norm();
  for (int k = 1; k <= steps; ++k) {
    const double dt = std::min(k * step_s, horizon_s) - std::min((k - 1) * step_s, horizon_s);
    Eigen::Vector3d next = c + v * dt;
    if (field != nullptr) {
      const double d = field->Distance(next, nullptr);
      if (std::isfinite(d) && d < footprint_m && d < start_d) {
        Eigen::Vector3d g = Eigen::Vector3d::Zero();
        field->Distance(c, &g);
        g.z() = 0.0;
        if (!g.allFinite() || g.norm() < 1e-6) break;  // Stops at the wall.
        g.normalize();
        const double into = v.dot(g);
        if (into < 0.0) v -= into * g;
        if (v.norm() < 0.2 * speed || v.norm() < 1e-6) break;
        next = c + v * dt;
        const double d2 = field->Distance(next, nullptr);
        if (std::isfinite(d2) && d2 < footprint_m && d2 < start_d && d2 < d - 1e-9) break;
      }
    }
    c = next;
    path.push_back(c);
  }
  return path;
}

GiveWayConflict FindGiveWayConflict(const GiveWayOptions& options,
                                    const std::function<Eigen::Vector3d(double)>& vehicle_at,
                                    const std::vector<DynamicObstacleTrack>& tracks,
                                    const DistanceField* field, double horizon_s,
                                    double stopping_distance_m) {
  GiveWayConflict result;
  if (!options.enabled) return result;
  const double step = options.prediction_step_s;
  const double horizon = horizon_s > 0.0 ? horizon_s : options.conflict_horizon_s;
  const double stop_m =
      std::isfinite(stopping_distance_m) ? std::max(0.0, stopping_distance_m) : 0.0;
  for (size_t i = 0; i < tracks.size(); ++i) {
    const DynamicObstacleTrack& track = tracks[i];
    if (!Moving(options, track)) continue;
    const std::vector<Eigen::Vector3d> path = PredictTrackPath(track, field, horizon, step);
    const double now = DistanceToTrackColumn(track, path.front(), vehicle_at(0.0));
    // Distances are compared net of the conflict distance at their time: the uncertainty of
    // the prediction grows with it.
    double best = now;
    double best_t = 0.0;
    double best_net = now - options.trigger_distance_m - stop_m;
    // Past the wall stop the person is taken to stand at the last predicted centre.
    const int steps = static_cast<int>(std::ceil(horizon / step - 1e-9));
    for (int k = 1; k <= steps; ++k) {
      const double t = std::min(k * step, horizon);
      const Eigen::Vector3d& c = path[std::min<size_t>(k, path.size() - 1)];
      const double d = DistanceToTrackColumn(track, c, vehicle_at(t));
      const double net =
          d - options.trigger_distance_m - stop_m - options.uncertainty_growth_mps * t;
      if (net < best_net) {
        best = d;
        best_t = t;
        best_net = net;
      }
    }
    // Closing in: the approach gets nearer than now (a person walking away is no conflict).
    auto narrow = [&](const Eigen::Vector3d& p) {
      return field == nullptr || field->Distance(p, nullptr) < options.narrow_clearance_m;
    };
    if (best_net < 0.0 && best < now - 0.05 &&
        (narrow(vehicle_at(0.0)) || narrow(vehicle_at(best_t))) &&
        (!result.conflict || best < result.min_distance_m)) {
      result.conflict = true;
      result.track_index = static_cast<int>(i);
      result.min_distance_m = best;
      result.time_s = best_t;
    }
  }
  return result;
}

int BrakingRestViolation(const GiveWayOptions& options, const Eigen::Vector3d& p_W,
                         const Eigen::Vector3d& v_W, double max_decel_mps2,
                         const std::vector<DynamicObstacleTrack>& tracks) {
  if (!p_W.allFinite() || !v_W.allFinite() || !(max_decel_mps2 > 0.0)) return -1;
  const double speed = v_W.norm();
  const double stop_s = speed / max_decel_mps2;
  const double step = options.prediction_step_s;
  const int steps = static_cast<int>(std::ceil((stop_s + options.reaction_s) / step - 1e-9));
  for (size_t i = 0; i < tracks.size(); ++i) {
    const DynamicObstacleTrack& track = tracks[i];
    for (int k = 0; k <= steps; ++k) {
      const double t = std::min(k * step, stop_s + options.reaction_s);
      // On the braking path until rest, then at rest.
      const double tb = std::min(t, stop_s);
      const Eigen::Vector3d p =
          p_W + v_W * tb - 0.5 * max_decel_mps2 * tb * tb * (speed > 0.0 ? v_W / speed : v_W);
      const double d = DistanceToTrackColumn(track, track.PredictCenter(t), p);
      if (d < options.contact_distance_m + options.uncertainty_growth_mps * t) {
        return static_cast<int>(i);
      }
    }
  }
  return -1;
}

namespace {

// One refuge search, with refuges clear of the tracks' paths over sweep_s.
// With `evade`, it also scores every reachable cell by its time to contact (see
// GiveWayOptions::evade_horizon_s) and, when no refuge is found, returns the best one.
RefugeSearch SearchRefuge(const GiveWayOptions& options, double sweep_s, bool evade,
                          const Eigen::Vector3d& start_W,
                          const std::vector<DynamicObstacleTrack>& tracks,
                          const DistanceField& field, double clearance_m,
                          const Eigen::Vector3d& bounds_min_W, const Eigen::Vector3d& bounds_max_W,
                          const std::vector<PersonTrail>* trails) {
  RefugeSearch result;
  struct Swept {
    const DynamicObstacleTrack* track;
    std::vector<Eigen::Vector3d> timed;  // Centres at k * prediction_step_s: not to be met.
    std::vector<Eigen::Vector3d> sweep;  // Over sweep_s: a refuge keeps clear of it.
    std::vector<Eigen::Vector3d> evade;  // Over evade_horizon_s, at prediction_step_s.
  };
  const double step = options.prediction_step_s;
  const double speed = options.refuge_speed_mps;
  const double timed_horizon_s = options.search_radius_m / speed + options.pass_margin_s;
  std::vector<Swept> swept;
  for (const DynamicObstacleTrack& track : tracks) {
    if (!Moving(options, track)) continue;
    swept.push_back({&track, PredictTrackPath(track, &field, timed_horizon_s, step),
                     PredictTrackPath(track, &field, sweep_s, step),
                     evade ? PredictTrackPath(track, &field, options.evade_horizon_s, step)
                           : std::vector<Eigen::Vector3d>()});
  }
  // Earliest time at which a person's predicted path, with its growing uncertainty, comes
  // within trigger_distance_m of p; evade_horizon_s when never. Past a prediction's end (a
  // wall) the person stands where it ends.
  const int evade_steps = static_cast<int>(std::ceil(options.evade_horizon_s / step - 1e-9));
  auto time_to_contact = [&](const Eigen::Vector3d& p) {
    double ttc = options.evade_horizon_s;
    for (const Swept& s : swept) {
      if (s.evade.empty()) continue;
      for (int k = 0; k <= evade_steps; ++k) {
        const double t = std::min(k * step, options.evade_horizon_s);
        if (t >= ttc) break;
        const Eigen::Vector3d& c = s.evade[std::min<size_t>(k, s.evade.size() - 1)];
        if (DistanceToTrackColumn(*s.track, c, p) <
            options.trigger_distance_m + options.uncertainty_growth_mps * t) {
          ttc = t;
          break;
        }
      }
    }
    return ttc;
  };
  auto is_refuge = [&](const Eigen::Vector3d& p) {
    for (const Swept& s : swept) {
      if (DistanceToPath(*s.track, s.sweep, p) < options.refuge_distance_m) return false;
    }
    return trails == nullptr || !options.trails || options.trail_range_m <= 0.0 ||
           DistanceToNearbyTrails(*trails, p, options.trail_range_m) >= options.refuge_distance_m;
  };
  if (is_refuge(start_W)) {
    result.status = Status::Ok();
    result.already_safe = true;
    result.p_W = start_W;
    result.path_W = {start_W};
    return result;
  }
  const double r = options.resolution_m;
  const int half = static_cast<int>(std::ceil(options.search_radius_m / r));
  const int side = 2 * half + 1;
  auto index_of = [&](int ix, int iy) {
    return static_cast<int64_t>(iy + half) * side + ix + half;
  };
  auto point_of = [&](int ix, int iy) {
    return Eigen::Vector3d(start_W.x() + ix * r, start_W.y() + iy * r, start_W.z());
  };
  auto inside = [&](const Eigen::Vector3d& p) {
    return (p.array() >= bounds_min_W.array()).all() && (p.array() <= bounds_max_W.array()).all();
  };
  auto static_free = [&](const Eigen::Vector3d& p) {
    return inside(p) && field.Distance(p, nullptr) >= clearance_m;
  };
  // The drone, flying at refuge_speed_mps, is at p after path length `along_m`; it must then
  // keep pass_distance_m from every person over [arrival - pass_margin_s/2, arrival +
  // pass_margin_s] (past the prediction's end a person stands where it ends).
  auto clear_of_people = [&](const Eigen::Vector3d& p, double along_m) {
    const double t = along_m / speed;
    const int k0 =
        std::max(0, static_cast<int>(std::floor((t - 0.5 * options.pass_margin_s) / step)));
    const int k1 = static_cast<int>(std::ceil((t + options.pass_margin_s) / step));
    for (const Swept& s : swept) {
      const int last = static_cast<int>(s.timed.size()) - 1;
      for (int k = std::min(k0, last); k <= std::min(k1, last); ++k) {
        if (DistanceToTrackColumn(*s.track, s.timed[k], p) < options.pass_distance_m) return false;
      }
    }
    return true;
  };
  const int64_t cells = static_cast<int64_t>(side) * side;
  std::vector<int64_t> parent(cells, -2);  // -2 unvisited, -1 the start.
  std::vector<double> cost(cells, std::numeric_limits<double>::infinity());
  const int64_t start_idx = index_of(0, 0);
  cost[start_idx] = 0.0;
  parent[start_idx] = -1;
  std::vector<uint8_t> state(cells, 0);  // Static test: 0 unknown, 1 free, 2 not.
  int64_t found = -1;
  // Evasion: the best cell by time to contact net of the time to get there.
  const double start_ttc = evade ? time_to_contact(start_W) : 0.0;
  int64_t best_evade = -1;
  double best_evade_score = start_ttc + options.evade_gain_s;
  double best_evade_ttc = 0.0;
  // Dijkstra over the 8-connected grid.
  BestFirstSearch(
      start_idx, 0.0,
      [&](double c, int64_t idx) {
        if (c > cost[idx] + 1e-12) return SearchStep::kSkip;
        ++result.cells_searched;
        const int ix = static_cast<int>(idx % side) - half;
        const int iy = static_cast<int>(idx / side) - half;
        if (idx != start_idx && is_refuge(point_of(ix, iy))) {
          found = idx;
          return SearchStep::kStop;
        }
        if (evade && idx != start_idx) {
          const double ttc = time_to_contact(point_of(ix, iy));
          const double score = ttc - c / speed;
          if (score > best_evade_score + 1e-9) {
            best_evade_score = score;
            best_evade = idx;
            best_evade_ttc = ttc;
          }
        }
        return SearchStep::kExpand;
      },
      [&](int64_t idx, const auto& push) {
        const double c = cost[idx];
        const int ix = static_cast<int>(idx % side) - half;
        const int iy = static_cast<int>(idx / side) - half;
        for (int dy = -1; dy <= 1; ++dy) {
          for (int dx = -1; dx <= 1; ++dx) {
            if (dx == 0 && dy == 0) continue;
            const int nx = ix + dx;
            const int ny = iy + dy;
            if (std::abs(nx) > half || std::abs(ny) > half) continue;
            const int64_t nidx = index_of(nx, ny);
            const double nc = c + r * std::sqrt(static_cast<double>(dx * dx + dy * dy));
            if (nc > options.search_radius_m || nc + 1e-12 >= cost[nidx]) continue;
            if (state[nidx] == 0) state[nidx] = static_free(point_of(nx, ny)) ? 1 : 2;
            if (state[nidx] != 1 || !clear_of_people(point_of(nx, ny), nc)) continue;
            cost[nidx] = nc;
            parent[nidx] = idx;
            push(nc, nidx);
          }
        }
      });
  result.start_time_to_contact_s = start_ttc;
  if (found < 0 && best_evade >= 0) {
    found = best_evade;
    result.evade = true;
    result.time_to_contact_s = best_evade_ttc;
  }
  if (found < 0) {
    result.status = Status::NotFound(
        "no refuge within " + std::to_string(options.search_radius_m) +
        " m: every reachable place stays within refuge_distance_m of a person's predicted path");
    return result;
  }
  std::vector<Eigen::Vector3d> path;
  std::vector<double> along;
  for (int64_t idx = found; idx >= 0; idx = parent[idx]) {
    const int ix = static_cast<int>(idx % side) - half;
    const int iy = static_cast<int>(idx / side) - half;
    path.push_back(point_of(ix, iy));
    along.push_back(cost[idx]);
  }
  std::reverse(path.begin(), path.end());
  std::reverse(along.begin(), along.end());
  path.front() = start_W;
  // Greedy shortcut: from each kept point, on to the farthest one reached in a straight line
  // through free space and clear of people (the start itself may be too close to a person).
  auto segment_passable = [&](size_t a, size_t b) {
    const Eigen::Vector3d delta = path[b] - path[a];
    const int n = std::max(1, static_cast<int>(std::ceil(delta.norm() / (0.5 * r))));
    for (int k = 1; k <= n; ++k) {
      const double f = static_cast<double>(k) / n;
      const Eigen::Vector3d p = path[a] + delta * f;
      if (!static_free(p) || !clear_of_people(p, along[a] + f * delta.norm())) return false;
    }
    return true;
  };
  result.path_W.push_back(path.front());
  size_t i = 0;
  while (i + 1 < path.size()) {
    size_t j = path.size() - 1;
    while (j > i + 1 && !segment_passable(i, j)) --j;
    result.path_W.push_back(path[j]);
    i = j;
  }
  result.status = Status::Ok();
  result.p_W = path.back();
  return result;
}

}  // namespace

double DistanceToNearbyTrails(const std::vector<PersonTrail>& trails, const Eigen::Vector3d& p_W,
                              double range_m) {
  double best = std::numeric_limits<double>::infinity();
  for (const PersonTrail& trail : trails) {
    if (!trail.now.center_W.allFinite() || (trail.now.center_W - p_W).head<2>().norm() > range_m) {
      continue;
    }
    for (const Eigen::Vector3d& c : trail.points_W) {
      best = std::min(best, DistanceToTrackColumn(trail.now, c, p_W));
    }
  }
  return best;
}

RefugeSearch FindRefuge(const GiveWayOptions& options, const Eigen::Vector3d& start_W,
                        const std::vector<DynamicObstacleTrack>& tracks, const DistanceField& field,
                        double clearance_m, const Eigen::Vector3d& bounds_min_W,
                        const Eigen::Vector3d& bounds_max_W,
                        const std::vector<PersonTrail>& trails) {
  RefugeSearch result = SearchRefuge(options, options.sweep_s, false, start_W, tracks, field,
                                     clearance_m, bounds_min_W, bounds_max_W, &trails);
  if (result.status.ok()) return result;
  const int searched = result.cells_searched;
  result = SearchRefuge(options, options.retreat_sweep_s, true, start_W, tracks, field, clearance_m,
                        bounds_min_W, bounds_max_W, nullptr);
  result.retreat = result.status.ok() && !result.already_safe && !result.evade;
  result.cells_searched += searched;
  return result;
}

}  // namespace vantage
