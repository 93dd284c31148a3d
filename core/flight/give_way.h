#pragma once

#include <functional>
#include <vector>

#include <Eigen/Core>

#include "core/common/dynamic_obstacle.h"
#include "core/common/status.h"
#include "core/flight/distance_field.h"

namespace vantage {

/// Giving way to people (docs/flight-control.md, "Giving way"). The MPC keeps its distance
/// from a person where there is room to do so; in a corridor about as wide as a person plus
/// the drone there is none, and a person walking towards the drone (or a leg leading through
/// them) ends in contact whatever the weights. The executor then gives way: it flies to the
/// nearest refuge off the person's predicted path (a doorway, a side room, the space beside
/// them in a hall), waits there until the person has gone by, and resumes its leg.
struct GiveWayOptions {
  /// Give way at all. Default true.
  bool enabled = true;
  /// Conflict: a track's predicted path comes within `trigger_distance_m` (distance from the
  /// drone's centre to the track's box, as a column from its floor up) of where the drone will
  /// be, within `conflict_horizon_s`, and closer than it is now. Defaults 0.8 m (the MPC's
  /// dynamic safety distance) and 5 s (a person and the drone closing at 1.5 m/s are then
  /// 7.5 m apart, time enough to reach a door).
  double trigger_distance_m = 0.8;
  double conflict_horizon_s = 5.0;
  /// Only in narrow places: where the drone is, or where it would meet the person, is closer
  /// than this to a static obstacle (a corridor or a door under 1.8 m wide). In the open the
  /// MPC keeps its distance by itself, and giving way there would only cost time. Default
  /// 0.9 m.
  double narrow_clearance_m = 0.9;
  /// Tracks slower than this are left to the MPC and the reference governor (a person who
  /// stands is waited for, not fled from), m/s. Default 0.15 m/s.
  double min_track_speed_mps = 0.15;
  /// A refuge is at least `refuge_distance_m` from every moving track's path predicted over
  /// `sweep_s` (long enough to reach the wall they walk towards), so off the person's way (a
  /// doorway, a side room) rather than ahead of them. Only when there is none within reach is
  /// the drone's retreat ahead of them accepted: a refuge clear of the path over
  /// `retreat_sweep_s`. Defaults 1.0 m, 60 s and 6 s.
  double refuge_distance_m = 1.0;
  double sweep_s = 60.0;
  double retreat_sweep_s = 6.0;
  /// The way to the refuge is timed at `refuge_speed_mps` (a cautious cruise; the executor
  /// uses at most the mission's speed limit), and each place on it keeps `pass_distance_m`
  /// from where every moving track is predicted from `pass_margin_s`/2 before the drone gets
  /// there to `pass_margin_s` after: the drone does not cut in front of a person, nor aim for
  /// a door the person reaches first. Defaults 0.6 m/s, 0.6 m and 1.5 s.
  double refuge_speed_mps = 0.6;
  double pass_distance_m = 0.6;
  double pass_margin_s = 1.5;
  /// The refuge search: breadth-first over a horizontal grid at the drone's height, with this
  /// spacing, up to this path length (at most 500 spacings). Defaults 0.2 m and 6 m.
  double resolution_m = 0.2;
  double search_radius_m = 6.0;
  /// Time step of the track predictions, seconds. Default 0.25 s.
  double prediction_step_s = 0.25;
  /// Longest wait at a refuge for one viewpoint: after it the viewpoint is skipped with a
  /// reason (and tried again at the end of the mission) instead of resuming into the person;
  /// on the way home the leg is retried. Seconds. Default 30 s.
  double max_wait_s = 30.0;
  /// Uncertainty of a person's prediction: the conflict distance grows by this rate with the
  /// prediction's horizon (a person may turn or change pace), m/s. Default 0.1 m/s.
  double uncertainty_growth_mps = 0.1;
  /// Leaving a refuge (or starting a leg from one) is a reservation of the way: the whole leg
  /// is checked for a conflict over this horizon, not only the next conflict_horizon_s, so the
  /// drone enters a corridor only when its traversal is clear from both ends. Seconds.
  /// Default 15 s.
  double resume_horizon_s = 15.0;
  /// When neither a refuge nor a retreat can be reached, the drone moves to the reachable
  /// place that keeps it farthest in time from contact (the earliest time a person's predicted
  /// path, with its uncertainty, comes within trigger_distance_m), scored over this horizon,
  /// seconds; it holds only when no place is better than where it is by `evade_gain_s`.
  /// Defaults 20 s and 1 s.
  double evade_horizon_s = 20.0;
  double evade_gain_s = 1.0;
  /// Passive safety (a measure, not a trigger): were the drone to brake now at its maximum
  /// deceleration, would it come to rest within `contact_distance_m` (plus the prediction's
  /// uncertainty) of a person's predicted column at some time up to `reaction_s` after it
  /// stopped? Such a tick counts as a violation in the summary. Defaults 0.3 m (the drone's
  /// radius) and 1 s (a person needs about that to notice a hovering drone and step aside).
  double contact_distance_m = 0.3;
  double reaction_s = 1.0;
  /// Once people have been seen in the flight, a leg that starts in the open and enters a
  /// narrow place within `peek_horizon_s` first stops in that place's entry (the narrowest
  /// point, a doorway) for `peek_s`, so that the LiDAR sees along the corridor before the
  /// drone enters it: from inside a room nobody in the corridor is in sight. Defaults 10 s and
  /// 1.5 s; peek_s = 0 disables it.
  double peek_horizon_s = 10.0;
  double peek_s = 1.5;
  /// When there is a conflict but no refuge (nor retreat) can be reached, hold the reference
  /// so that the drone brakes and the MPC keeps its distance from rest, for as long as the
  /// conflict is found. Default true. Before this, the drone flew on at cruise speed and left
  /// the MPC a last-moment dodge: in the office with people, one head-on contact in the 1.4 m
  /// corridor (seed 1).
  bool hold_without_refuge = true;
  /// The people guard, a hard filter on every setpoint after the MPC, whose person cost is
  /// soft and loses, now and then, to the pull of its reference (see GuardSetpointFromPeople):
  /// the drone never closes on a person's column faster than it could stop from at
  /// `guard_decel_mps2` before its clearance beyond its radius falls to `guard_clearance_m`,
  /// and backs away from a person who closes in faster than that, where there is room.
  /// Standing people count too (giving way looks only at people who walk). Defaults true,
  /// 0.3 m (issue 12's clearance target) and 1.5 m/s^2 (half the default acceleration limit,
  /// so that the vehicle's tracking lag fits in the other half).
  bool guard_enabled = true;
  double guard_clearance_m = 0.3;
  double guard_decel_mps2 = 1.5;
  /// Room to react, metres beyond guard_clearance_m: the barrier stops the drone at
  /// guard_clearance_m + guard_margin_m from a person, and backs it away (at up to
  /// guard_restore_gain_hz times the shortfall, m/s) when the person comes nearer, so that a
  /// person who starts walking, or turns round, toward the drone at up to
  /// `person_max_speed_mps` does not reach it: the drone needs about v^2 / (2 a) =
  /// 1.5^2 / (2 * 2.5) = 0.45 m to reach their speed at the evasion acceleration, 0.3 m for
  /// 0.2 s of latency (perception, then the vehicle's lag) at 1.5 m/s, and about 0.15 m for
  /// the track's position noise and the speed it may still be closing at. The margin fades
  /// out for a person walking away from the drone (gone at 0.5 m/s away), and is not kept
  /// from a person the drone is stepping aside from (below): backing away ahead of a walker
  /// leads to the end of their walk, a wall where they turn round. Defaults 0.9 m and 1.5 Hz.
  double guard_margin_m = 0.9;
  double guard_restore_gain_hz = 1.5;
  /// Evasion limits. The mission's limits (1 m/s, 1 m/s^2 by default) are the cruise of an
  /// inspection, not the airframe's: a person walks at up to `person_max_speed_mps`, and a
  /// drone that may not fly faster cannot back away from them. When the guard backs the drone
  /// away or steps it aside, its setpoint may reach `evasion_speed_mps` and
  /// `evasion_accel_mps2`, which the airframe must be able to fly (a small indoor quadrotor
  /// flies 3-5 m/s). evasion_speed_mps must exceed person_max_speed_mps. Defaults 1.8 m/s,
  /// 2.5 m/s^2 and 1.5 m/s (the world generator's fastest walker; docs/flight-control.md).
  double evasion_speed_mps = 1.8;
  double evasion_accel_mps2 = 2.5;
  double person_max_speed_mps = 1.5;
  /// Stepping aside: a person who walks toward the drone with the drone inside the band they
  /// sweep (their footprint across their heading, plus the drone's radius, plus
  /// guard_clearance_m + guard_margin_m) has the drone step out of it sideways, on the side it
  /// is on, at up to `guard_aside_gain_hz` times the distance still to go (m/s), where the
  /// distance field shows room there. Backing away alone loses to a person faster than the
  /// drone, and to a wall behind it. Default 2 Hz.
  double guard_aside_gain_hz = 2.0;
  /// Letting a walker by: where the drone is already out of a walking person's swept band
  /// (their footprint across their heading plus its radius plus 0.05 m) and a wall stops it
  /// from going further out (no room 0.3 m that way), the barrier keeps only
  /// `guard_pass_clearance_m` from that person instead of guard_clearance_m and its margin.
  /// Without it, a drone pressed against the wall of a tight corridor is pushed back by the
  /// barrier as the walker comes abeam, out of the place where they would pass it, and backs
  /// away ahead of them toward the corridor's end. Opt-in (`guard_let_pass`, default false);
  /// 0.1 m (docs/flight-control.md, "Letting a walker by").
  bool guard_let_pass = false;
  double guard_pass_clearance_m = 0.1;
  /// People's trails (TrackMemoryOptions::trail_s), opt-in (`trails`, default false;
  /// `vantage sim --people-trails`): a person still within `trail_range_m` of a place may come
  /// back along the way they walked. A viewpoint whose hover spot is nearer than
  /// `trail_distance_m` (from the drone's centre to the footprint, as a column) to such a
  /// trail is not flown to: it is put off to the end at once, and given up if it is still on
  /// one then; and a refuge keeps refuge_distance_m from the trails. Before, a person walking
  /// a loop round a small room had the drone hover, and find refuges, on the loop (generated
  /// offices 6 and 14: every contact). Off by default because it gives up viewpoints that
  /// people merely walk past in the open (the column hall with people: coverage 0.94 instead
  /// of 1.00; docs/results.md). Defaults 0.8 m (trigger_distance_m) and 6 m
  /// (search_radius_m).
  bool trails = false;
  double trail_distance_m = 0.8;
  double trail_range_m = 6.0;

  /// OK, or names the first field that is out of range.
  Status Validate() const;
};

/// The speed and acceleration limits while the people guard evades: the evasion limits, or the
/// cruise's where those are higher.
inline double EvasionSpeedLimitMps(const GiveWayOptions& options, double cruise_mps) {
  return cruise_mps > options.evasion_speed_mps ? cruise_mps : options.evasion_speed_mps;
}
inline double EvasionAccelLimitMps2(const GiveWayOptions& options, double cruise_mps2) {
  return cruise_mps2 > options.evasion_accel_mps2 ? cruise_mps2 : options.evasion_accel_mps2;
}

/// Centres of `track` at 0, step_s, 2 step_s, ... up to horizon_s, at constant velocity; the
/// prediction stops (the person stays) where the box's centre would come closer to a static
/// obstacle in `field` than half its footprint and than it is now, since people do not walk
/// through walls (the "than now" keeps the person's own trace in the map from stopping it).
/// `field` may be null.
std::vector<Eigen::Vector3d> PredictTrackPath(const DynamicObstacleTrack& track,
                                              const DistanceField* field, double horizon_s,
                                              double step_s);

/// Distance from p_W to the track's box centred at center_W, taken as a column from the floor
/// to the sky (the drone must never fly over or under a person; a track's height is noisy), so
/// the horizontal distance to its footprint, metres; 0 inside.
double DistanceToTrackColumn(const DynamicObstacleTrack& track, const Eigen::Vector3d& center_W,
                             const Eigen::Vector3d& p_W);

/// What the people guard did to one setpoint.
struct PeopleGuardResult {
  bool active = false;  ///< The setpoint was changed.
  /// The drone is backed away or stepped aside: the setpoint is held to the evasion limits
  /// (evasion_speed_mps, evasion_accel_mps2), not the mission's.
  bool evading = false;
  int track_id = -1;         ///< The person the last change was for.
  double clearance_m = 0.0;  ///< That person's clearance beyond the drone's radius [m].
  double removed_mps = 0.0;  ///< Largest closing speed taken off [m/s].
};

/// The people guard (GiveWayOptions::guard_*), a braking-distance barrier per person. With n
/// the horizontal unit vector from the drone at p_W toward the nearest point of a person's
/// column, c its clearance beyond `drone_radius_m` and c* = guard_clearance_m +
/// guard_margin_m (the margin faded or dropped as guard_margin_m says; guard_pass_clearance_m
/// for a walker let by, see guard_let_pass), the setpoint's own
/// closing speed v_sp . n is capped at
/// sqrt(2 guard_decel_mps2 (c - c*)) for c >= c*, else at guard_restore_gain_hz (c - c*)
/// (below zero: back away), minus the speed at which the person closes in (v_person . -n,
/// when positive); the excess is taken off v_sp along n, and so are the parts of the position
/// offset p_sp - p_W and of a_sp that point at the person. The drone backs away along -n only
/// where `field` (may be null) reads at least `wall_clearance_m` 0.3 m behind it; else it only
/// stops closing. A person walking at the drone, with the drone in the band they sweep, also
/// has it step aside (guard_aside_gain_hz), where there is room 0.3 m that way, with what
/// the evasion speed leaves after the backing away the barrier needs. Two passes
/// over the tracks, the second with the barriers only; then |v_sp| is capped at max_speed_mps
/// and each axis of a_sp at max_accel_mps2, or, while backing away or stepping aside, at the
/// evasion limits (the sideways part kept first) and at the speed from which the evasion
/// deceleration stops the drone 0.3 m short of where, along its way, `field` reads less than
/// wall_clearance_m (or than it reads here, if less). Pure; leaves non-finite inputs alone.
PeopleGuardResult GuardSetpointFromPeople(const GiveWayOptions& options, const Eigen::Vector3d& p_W,
                                          const std::vector<DynamicObstacleTrack>& tracks,
                                          const DistanceField* field, double drone_radius_m,
                                          double wall_clearance_m, double max_speed_mps,
                                          double max_accel_mps2, Eigen::Vector3d* sp_p_W,
                                          Eigen::Vector3d* sp_v_W, Eigen::Vector3d* sp_a_W);

/// Caps each axis of an evasion's setpoint velocity v_W so that, decelerating at `decel_mps2`,
/// the drone at p_W stops `margin_m` inside the geofence [min_W, max_W] (an evasion at up to
/// the evasion speed otherwise runs into the fence, where the executor can only hover). An
/// axis already past the margin may not move further out. Returns whether v_W changed.
bool CapSpeedInsideFence(const Eigen::Vector3d& p_W, const Eigen::Vector3d& min_W,
                         const Eigen::Vector3d& max_W, double decel_mps2, double margin_m,
                         Eigen::Vector3d* v_W);

/// The first conflict found, if any.
struct GiveWayConflict {
  bool conflict = false;
  int track_index = -1;         ///< Index into the tracks passed.
  double min_distance_m = 0.0;  ///< Closest predicted approach.
  double time_s = 0.0;          ///< When, from now.
};

/// Checks every moving track against `vehicle_at(t)`, where the drone is expected to be `t`
/// seconds from now (its reference trajectory, or where it holds). With a null `field` every
/// place counts as narrow.
/// Track velocities should be filtered (the executor's TrackMemory low-passes them per
/// track): the predictions here run for up to `sweep_s`.
/// `horizon_s` <= 0 takes options.conflict_horizon_s. The conflict distance is
/// trigger_distance_m + `stopping_distance_m` (the drone's own, v^2 / 2a) + the prediction's
/// uncertainty (uncertainty_growth_mps times the time ahead).
GiveWayConflict FindGiveWayConflict(const GiveWayOptions& options,
                                    const std::function<Eigen::Vector3d(double)>& vehicle_at,
                                    const std::vector<DynamicObstacleTrack>& tracks,
                                    const DistanceField* field, double horizon_s = 0.0,
                                    double stopping_distance_m = 0.0);

/// Whether braking now (from p_W at velocity v_W, decelerating at max_decel_mps2) would bring
/// the drone to rest inside a person's predicted occupancy before `reaction_s` after it has
/// stopped (see GiveWayOptions::contact_distance_m). Returns the index of the first such track,
/// or -1.
int BrakingRestViolation(const GiveWayOptions& options, const Eigen::Vector3d& p_W,
                         const Eigen::Vector3d& v_W, double max_decel_mps2,
                         const std::vector<DynamicObstacleTrack>& tracks);

/// Where a remembered person is now and where they walked recently (TrackMemory's trail).
struct PersonTrail {
  DynamicObstacleTrack now;               ///< The person as predicted now.
  std::vector<Eigen::Vector3d> points_W;  ///< Their centres over the trail, oldest first.
};

/// Distance from p_W to the nearest footprint (as a column; DistanceToTrackColumn) placed at
/// a trail point of a person now within range_m of p_W; infinity when there is none.
double DistanceToNearbyTrails(const std::vector<PersonTrail>& trails, const Eigen::Vector3d& p_W,
                              double range_m);

/// Result of FindRefuge.
struct RefugeSearch {
  /// OK when a refuge was found (or the start already is one); kNotFound otherwise.
  Status status;
  bool already_safe = false;  ///< The start itself is a refuge: nothing to do.
  bool retreat = false;       ///< Found only with retreat_sweep_s (ahead of the person).
  /// Neither a refuge nor a retreat: the reachable place farthest in time from contact
  /// (see evade_horizon_s). `time_to_contact_s` is its score, `start_time_to_contact_s` the
  /// start's.
  bool evade = false;
  double time_to_contact_s = 0.0;
  double start_time_to_contact_s = 0.0;
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();
  /// Grid path from the start to the refuge (start and refuge included), a guide for the
  /// static planner.
  std::vector<Eigen::Vector3d> path_W;
  int cells_searched = 0;
};

/// Searches the nearest refuge (by path length) from start_W at its height: cells with at
/// least `clearance_m` from static obstacles in `field`, inside [bounds_min_W, bounds_max_W],
/// reached without meeting a moving track on the way (see refuge_speed_mps), and at
/// least refuge_distance_m from every moving track's path over sweep_s (else, as a retreat,
/// over retreat_sweep_s; else, as an evasion, the reachable cell with the latest time to
/// contact, when it beats the start by evade_gain_s). A refuge (not a retreat or an evasion)
/// also keeps refuge_distance_m from the `trails` of the people within trail_range_m of it.
RefugeSearch FindRefuge(const GiveWayOptions& options, const Eigen::Vector3d& start_W,
                        const std::vector<DynamicObstacleTrack>& tracks, const DistanceField& field,
                        double clearance_m, const Eigen::Vector3d& bounds_min_W,
                        const Eigen::Vector3d& bounds_max_W,
                        const std::vector<PersonTrail>& trails = {});

}  // namespace vantage
