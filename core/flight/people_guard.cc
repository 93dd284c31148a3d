// The people guard (GuardSetpointFromPeople), the hard filter on every setpoint after the MPC,
// and the geofence cap on an evasion's speed (declared in give_way.h; the rest of giving way is
// in give_way.cc).
#include "core/flight/give_way.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace vantage {

namespace {

// Horizontal vector from the nearest point of the track's footprint (centred at center_W) to
// p_W; zero inside. Horizontal only: a person's column reaches from the floor to the sky,
// whatever height the (noisy) track puts the box at.
Eigen::Vector2d FromFootprint(const DynamicObstacleTrack& track, const Eigen::Vector3d& center_W,
                              const Eigen::Vector3d& p_W) {
  const Eigen::Vector3d half = track.half_size_m.cwiseAbs();
  const Eigen::Vector2d rel = (p_W - center_W).head<2>();
  const Eigen::Vector2d nearest(std::clamp(rel.x(), -half.x(), half.x()),
                                std::clamp(rel.y(), -half.y(), half.y()));
  return rel - nearest;
}

// A walker's frame: the horizontal unit vector across their heading (to its left), the
// half-width of their footprint across it, and p_W's offset from their line along it.
struct WalkerFrame {
  Eigen::Vector2d across;
  double half_width_m;
  double offset_m;
};

// For a track moving at `speed_mps` > 0; `rel` is p_W - center_W, horizontal.
WalkerFrame FrameOfWalker(const DynamicObstacleTrack& track, double speed_mps,
                          const Eigen::Vector2d& rel) {
  const Eigen::Vector2d heading = track.velocity_W.head<2>() / speed_mps;
  WalkerFrame f;
  f.across = Eigen::Vector2d(-heading.y(), heading.x());
  const Eigen::Vector3d half = track.half_size_m.cwiseAbs();
  f.half_width_m = std::abs(half.x() * f.across.x()) + std::abs(half.y() * f.across.y());
  f.offset_m = rel.dot(f.across);
  return f;
}

}  // namespace

double DistanceToTrackColumn(const DynamicObstacleTrack& track, const Eigen::Vector3d& center_W,
                             const Eigen::Vector3d& p_W) {
  return FromFootprint(track, center_W, p_W).norm();
}

PeopleGuardResult GuardSetpointFromPeople(const GiveWayOptions& options, const Eigen::Vector3d& p_W,
                                          const std::vector<DynamicObstacleTrack>& tracks,
                                          const DistanceField* field, double drone_radius_m,
                                          double wall_clearance_m, double max_speed_mps,
                                          double max_accel_mps2, Eigen::Vector3d* sp_p_W,
                                          Eigen::Vector3d* sp_v_W, Eigen::Vector3d* sp_a_W) {
  PeopleGuardResult result;
  if (!options.enabled || !options.guard_enabled || !p_W.allFinite() || !sp_p_W->allFinite() ||
      !sp_v_W->allFinite() || !sp_a_W->allFinite()) {
    return result;
  }
  const double decel = options.guard_decel_mps2;
  const double target_m = options.guard_clearance_m + options.guard_margin_m;
  // How far back (or aside) the drone looks before it backs away from (steps aside from) a
  // person [m]; how fast it may then go is set by the room along its way, below.
  constexpr double kBackOffCheckM = 0.3;
  constexpr double kMinSlideOpening = 0.3;
  constexpr double kWallGiveM = 0.1;
  constexpr double kWallFloorM = 0.15;
  // The margin fades out for a person walking away from the drone, gone at this speed [m/s].
  constexpr double kAwayNoMarginMps = 0.5;
  // Stepping aside: within kHeadOnM of a person's line (about twice their position noise) the
  // drone takes the side with more room kSideLookM across, unless the two differ by less than
  // kSideRoomTieM [m].
  constexpr double kHeadOnM = 0.25;
  constexpr double kSideLookM = 0.8;
  constexpr double kSideRoomTieM = 0.1;
  // Letting a walker by: the drone is out of their band when it is this much clear of their
  // footprint's sweep [m].
  constexpr double kPassSlackM = 0.05;
  // Room to evade into: the field reads at least wall_clearance_m there, or, where the drone
  // is already nearer a wall than that (a doorway, a narrow corridor), no less than here
  // minus kWallGiveM, and never less than the drone's radius plus kWallFloorM. Trapped
  // between a person and a wall, the drone gives up some of its wall clearance.
  const double here_m =
      field != nullptr ? field->Distance(p_W, nullptr) : std::numeric_limits<double>::infinity();
  const double wall_keep_m =
      std::min(wall_clearance_m, std::max(drone_radius_m + kWallFloorM, here_m - kWallGiveM));
  auto room_at = [&](const Eigen::Vector3d& q) {
    return field == nullptr || field->Distance(q, nullptr) >= wall_keep_m;
  };
  // Drops the parts of the setpoint's position offset and acceleration that point along `d`.
  auto drop_toward = [&](const Eigen::Vector3d& d) {
    const double pull = (*sp_p_W - p_W).dot(d);
    if (pull > 0.0) *sp_p_W -= pull * d;
    const double push = sp_a_W->dot(d);
    if (push > 0.0) *sp_a_W -= push * d;
  };
  // The strongest stepping aside: kept first when the speed is capped.
  Eigen::Vector3d aside_dir = Eigen::Vector3d::Zero();
  double aside_speed = 0.0;
  // Per track, decided in the first pass: the side the drone steps to and how fast.
  std::vector<Eigen::Vector3d> side_of(tracks.size(), Eigen::Vector3d::Zero());
  std::vector<double> aside_of(tracks.size(), 0.0);
  // While the drone steps out of a walker's way, it keeps only guard_clearance_m from
  // everyone: the margin is for a person who may start walking at it, the walker is one who
  // does, and the margin of a person standing beside the walker's path must not hold the drone
  // in it.
  bool any_aside = false;
  // Pass 0 decides who the drone steps aside from (and to which side); pass 1 applies the
  // barriers and the stepping aside; pass 2 applies the barriers only, so that a change for
  // one person is checked against the others and stepping aside from one never closes on
  // another.
  for (int pass = 0; pass < 3; ++pass) {
    for (size_t k = 0; k < tracks.size(); ++k) {
      const DynamicObstacleTrack& track = tracks[k];
      if (!track.center_W.allFinite() || !track.half_size_m.allFinite() ||
          !track.velocity_W.allFinite()) {
        continue;
      }
      Eigen::Vector2d away = FromFootprint(track, track.center_W, p_W);
      double dist = away.norm();
      if (dist < 1e-9) {
        // Inside the footprint: away from its centre (or, at the centre, a fixed way).
        const Eigen::Vector2d rel = (p_W - track.center_W).head<2>();
        away = rel.norm() > 1e-9 ? Eigen::Vector2d(rel / rel.norm()) : Eigen::Vector2d::UnitX();
        dist = 0.0;
      } else {
        away /= dist;
      }
      const double clearance = dist - drone_radius_m;
      const Eigen::Vector3d n(-away.x(), -away.y(), 0.0);  // Toward the person.
      const Eigen::Vector2d u = track.velocity_W.head<2>();
      const double person_speed = u.norm();
      const double person_closing = std::max(0.0, -track.velocity_W.dot(n));
      // Stepping aside, out of the band a person walking at the drone sweeps (first pass
      // only): the side it is on, or, nearly head-on, the side with more room.
      Eigen::Vector3d side = Eigen::Vector3d::Zero();
      double aside_want = 0.0;
      const Eigen::Vector2d rel = (p_W - track.center_W).head<2>();
      if (pass == 0 && person_speed >= options.min_track_speed_mps && person_closing > 0.0 &&
          rel.dot(u) > 0.0) {
        const WalkerFrame walker = FrameOfWalker(track, person_speed, rel);
        const Eigen::Vector2d& across = walker.across;
        const double band_m = walker.half_width_m + drone_radius_m + target_m;
        const double offset = walker.offset_m;
        const double to_go = band_m - std::abs(offset);
        if (to_go > 0.0) {
          side = Eigen::Vector3d(across.x(), across.y(), 0.0);
          if (std::abs(offset) < kHeadOnM && field != nullptr) {
            // Nearly head-on: the side with more room, measured from the drone (within the
            // track's position noise the side the drone is on flips from one tick to the
            // next). On a tie it is still the drone's side, which can flip: the known fault
            // of docs/flight-control.md, "Stepping aside".
            const double room_left = field->Distance(p_W + kSideLookM * side, nullptr);
            const double room_right = field->Distance(p_W - kSideLookM * side, nullptr);
            if (room_right > room_left + kSideRoomTieM ||
                (std::abs(room_right - room_left) <= kSideRoomTieM && offset < 0.0)) {
              side = -side;
            }
          } else if (offset < 0.0) {
            side = -side;
          }
          if (room_at(p_W + kBackOffCheckM * side)) {
            aside_want = std::min(options.evasion_speed_mps, options.guard_aside_gain_hz * to_go);
          } else {
            side.setZero();
          }
        }
      }
      if (pass == 0) {
        side_of[k] = side;
        aside_of[k] = aside_want;
        if (aside_want > 0.0) any_aside = true;
        continue;
      }
      if (pass == 1) {
        side = side_of[k];
        aside_want = aside_of[k];
      }
      // The barrier. While the drone steps out of someone's way it need not also keep the
      // margin ahead of them, only guard_clearance_m: backing away ahead of a person leads to
      // the end of their walk, a wall where they turn round (see any_aside for the others).
      // Nor from a person walking away from it: the margin is for one who may turn toward
      // the drone, and fades out as they walk away faster (gone at kAwayNoMarginMps).
      const double walking_away = std::max(0.0, track.velocity_W.dot(n));
      const double margin_m =
          options.guard_margin_m * std::max(0.0, 1.0 - walking_away / kAwayNoMarginMps);
      double keep_m = options.guard_clearance_m + (any_aside ? 0.0 : margin_m);
      if (options.guard_let_pass && person_speed >= options.min_track_speed_mps) {
        // Out of a walker's band with a wall beside: let them by (guard_let_pass).
        const WalkerFrame walker = FrameOfWalker(track, person_speed, rel);
        const double body_m = walker.half_width_m + drone_radius_m + kPassSlackM;
        const Eigen::Vector3d out = std::copysign(1.0, walker.offset_m) *
                                    Eigen::Vector3d(walker.across.x(), walker.across.y(), 0.0);
        if (std::abs(walker.offset_m) >= body_m && !room_at(p_W + kBackOffCheckM * out)) {
          keep_m = std::min(keep_m, options.guard_pass_clearance_m);
        }
      }
      const double slack = clearance - keep_m;
      const double cap =
          slack >= 0.0 ? std::sqrt(2.0 * decel * slack) : options.guard_restore_gain_hz * slack;
      // The drone's own speed toward the person may be at most cap - person_closing: below
      // zero it backs away, where there is room behind it.
      double own_cap = cap - person_closing;
      bool evading = false;
      // The way to back away: straight away from the person (-n), or, with a wall behind,
      // along the wall (-n without its part into the wall), which still opens the distance.
      Eigen::Vector3d back = -n;
      if (own_cap < 0.0) {
        if (room_at(p_W + kBackOffCheckM * back)) {
          evading = true;
        } else {
          Eigen::Vector3d g = Eigen::Vector3d::Zero();
          if (field != nullptr) field->Distance(p_W, &g);
          g.z() = 0.0;
          Eigen::Vector3d slide = back;
          if (g.allFinite() && g.norm() > 1e-6) {
            g.normalize();
            const double into = slide.dot(g);
            if (into < 0.0) slide -= into * g;
          }
          // Worth it only while it opens the distance by at least kMinSlideOpening per m.
          if (slide.norm() > 1e-6 && -slide.normalized().dot(n) >= kMinSlideOpening &&
              room_at(p_W + kBackOffCheckM * slide.normalized())) {
            back = slide.normalized();
            evading = true;
          } else {
            own_cap = 0.0;
          }
        }
      }
      const double closing = sp_v_W->dot(n);
      if (closing > own_cap + 1e-9) {
        const double removed = closing - own_cap;
        // Taken off along `back`: for -n exactly `removed`, for a slide along a wall more,
        // since only its part along -n opens the distance (at most the evasion speed).
        const double along = std::min(removed / -back.dot(n), options.evasion_speed_mps);
        *sp_v_W += along * back;
        if (sp_v_W->dot(n) > own_cap + 1e-9) *sp_v_W -= (sp_v_W->dot(n) - own_cap) * n;
        drop_toward(n);
        result.active = true;
        result.track_id = track.track_id;
        result.clearance_m = clearance;
        result.removed_mps = std::max(result.removed_mps, removed);
        if (evading) result.evading = true;
      }
      if (aside_want <= 0.0) continue;
      // Backing away as the barrier needs comes first; stepping aside gets the rest of the
      // evasion speed.
      const double backing = std::min(0.0, own_cap);
      aside_want =
          std::min(aside_want,
                   std::sqrt(std::max(0.0, options.evasion_speed_mps * options.evasion_speed_mps -
                                               backing * backing)));
      const double have = sp_v_W->dot(side);
      if (have < aside_want) {
        *sp_v_W += (aside_want - have) * side;
        drop_toward(-side);
        result.active = true;
        result.evading = true;
        result.track_id = track.track_id;
        result.clearance_m = clearance;
      }
      if (aside_want > aside_speed) {
        aside_speed = aside_want;
        aside_dir = side;
      }
    }
  }
  if (result.active) {
    const double v_max =
        result.evading ? EvasionSpeedLimitMps(options, max_speed_mps) : max_speed_mps;
    const double a_max =
        result.evading ? EvasionAccelLimitMps2(options, max_accel_mps2) : max_accel_mps2;
    double speed = sp_v_W->norm();
    if (speed > v_max && speed > 0.0) {
      // Out of a walking person's way first: the sideways part is kept (up to v_max), the
      // rest scaled into what is left.
      const double lateral = std::clamp(sp_v_W->dot(aside_dir), 0.0, v_max);
      const Eigen::Vector3d rest = *sp_v_W - lateral * aside_dir;
      const double rest_max = std::sqrt(std::max(0.0, v_max * v_max - lateral * lateral));
      const double rest_norm = rest.norm();
      *sp_v_W = lateral * aside_dir + (rest_norm > rest_max && rest_norm > 0.0
                                           ? Eigen::Vector3d(rest * (rest_max / rest_norm))
                                           : rest);
      speed = sp_v_W->norm();
    }
    if (result.evading && field != nullptr && speed > 1e-6) {
      // Never faster than the drone can stop from, at the evasion deceleration, short of the
      // walls along its way (a wall is no better to hit than a person).
      const Eigen::Vector3d dir = *sp_v_W / speed;
      const double stop_m = speed * speed / (2.0 * a_max) + kBackOffCheckM;
      const double keep_m = std::min(wall_keep_m, here_m - 0.02);
      constexpr double kStepM = 0.1;
      double free_m = stop_m;
      for (double s = kStepM; s <= stop_m + 1e-9; s += kStepM) {
        if (field->Distance(p_W + s * dir, nullptr) < keep_m) {
          free_m = s - kStepM;
          break;
        }
      }
      const double v_room = std::sqrt(2.0 * a_max * std::max(0.0, free_m - kBackOffCheckM));
      if (v_room < speed) *sp_v_W *= v_room / speed;
    }
    *sp_a_W = sp_a_W->cwiseMax(-a_max).cwiseMin(a_max);
  }
  return result;
}

bool CapSpeedInsideFence(const Eigen::Vector3d& p_W, const Eigen::Vector3d& min_W,
                         const Eigen::Vector3d& max_W, double decel_mps2, double margin_m,
                         Eigen::Vector3d* v_W) {
  if (!p_W.allFinite() || !min_W.allFinite() || !max_W.allFinite() || !v_W->allFinite() ||
      !(std::isfinite(decel_mps2) && decel_mps2 > 0.0)) {
    return false;
  }
  bool changed = false;
  for (int k = 0; k < 3; ++k) {
    double& v = (*v_W)[k];
    const double room_m = v > 0.0 ? max_W[k] - margin_m - p_W[k] : p_W[k] - min_W[k] - margin_m;
    const double v_max = std::sqrt(2.0 * decel_mps2 * std::max(0.0, room_m));
    if (std::abs(v) > v_max) {
      v = std::copysign(v_max, v);
      changed = true;
    }
  }
  return changed;
}

}  // namespace vantage
