#pragma once

#include <functional>
#include <map>
#include <vector>

#include <Eigen/Core>

#include "core/common/dynamic_obstacle.h"
#include "core/common/status.h"
#include "core/flight/distance_field.h"

namespace vantage {

/// Settings of the executor's memory of people (docs/flight-control.md, "Tracks that
/// disappear"). A track that perception stops reporting is not a person who has gone: people
/// step behind each other, behind a box or round a corner. It is kept, coasting at its
/// low-passed velocity (turning back where it would walk into a wall, as people do at the end
/// of a corridor), with a footprint that grows with the time it has not been seen, until its
/// place is seen empty or it is too old to mean anything.
struct TrackMemoryOptions {
  /// Time constant of the low-pass filter on each track's velocity, seconds. Default 1 s.
  double velocity_filter_s = 1.0;
  /// A track not reported for longer than this is forgotten, seconds. Default 20 s.
  double max_coast_s = 20.0;
  /// The half footprint of a coasting track grows by this rate (the person may have turned
  /// or changed speed), up to `max_growth_m`. Defaults 0.3 m/s and 1.5 m.
  double growth_mps = 0.3;
  double max_growth_m = 1.5;
  /// A coasting track is dropped once its place is seen empty: its predicted centre is within
  /// this range of the sensor, the map's line of sight to it is free and passes no reported
  /// person, and nobody is reported there. The perception's own range is assumed to be at
  /// least this long. Default 8 m.
  double seen_empty_range_m = 8.0;
  /// A reported track (any id) whose centre is within this distance of a coasting track's
  /// predicted centre (plus its growth) is the same person seen again. Default 1 m.
  double reidentify_distance_m = 1.0;
  /// Coasting predictions turn back where the footprint would enter a wall (at most four
  /// times, then they stand); they are evaluated at this step, seconds. Default 0.25 s.
  double prediction_step_s = 0.25;
  /// Each remembered person's trail: where they were reported over the last `trail_s`,
  /// one point every `trail_step_s`. People walk routes (up and down a corridor, round a
  /// room), and one who is still about may come back along theirs: giving way keeps hover
  /// spots and refuges off the trails (GiveWayOptions::trail_distance_m). Defaults 60 s and
  /// 0.5 s; trail_s = 0 keeps none.
  double trail_s = 60.0;
  double trail_step_s = 0.5;

  /// OK, or names the first field that is out of range.
  Status Validate() const;
};

/// One remembered person.
struct RememberedTrack {
  DynamicObstacleTrack last;  ///< As last reported (centre, raw velocity, half size).
  Eigen::Vector3d filtered_velocity_W = Eigen::Vector3d::Zero();
  double last_seen_s = 0.0;  ///< Time of that report.
  bool coasting = false;     ///< Not in the latest report.
  /// Reported centres over the last trail_s, oldest first, with their times.
  std::vector<Eigen::Vector3d> trail_W;
  std::vector<double> trail_t_s;
};

/// The executor's tracks of moving obstacles: the latest report, plus the coasting ones.
/// Deterministic; never throws.
class TrackMemory {
 public:
  explicit TrackMemory(const TrackMemoryOptions& options = TrackMemoryOptions());

  /// A new perception report at time t_s (non-finite tracks must already be dropped).
  /// `line_of_sight(from, to)` says whether the segment is free of static obstacles (the
  /// onboard map); `sensor_p_W` is where the sensor was. Tracks missing from the report
  /// start (or keep) coasting; a coasting track whose place is seen empty is dropped.
  void Update(
      double t_s, const std::vector<DynamicObstacleTrack>& reported,
      const Eigen::Vector3d& sensor_p_W,
      const std::function<bool(const Eigen::Vector3d&, const Eigen::Vector3d&)>& line_of_sight,
      const DistanceField* field);

  /// Forgets everything (no report for a long time: the perception itself is gone).
  void Clear() { tracks_.clear(); }

  /// Every remembered track at time t_s: reported ones predicted at their raw velocity from
  /// their report time; coasting ones at their filtered velocity, turning back at walls, with
  /// their half footprint grown. `filtered` selects the low-passed velocities for the reported
  /// ones too (giving way predicts tens of seconds ahead with them).
  std::vector<DynamicObstacleTrack> At(double t_s, const DistanceField* field, bool filtered) const;

  int size() const { return static_cast<int>(tracks_.size()); }
  int coasting_count() const;
  /// Tracks dropped because their place was seen empty / because they grew too old.
  int seen_empty_drops() const { return seen_empty_drops_; }
  int age_drops() const { return age_drops_; }
  const std::map<int, RememberedTrack>& tracks() const { return tracks_; }
  const TrackMemoryOptions& options() const { return options_; }

 private:
  DynamicObstacleTrack Coasted(const RememberedTrack& r, double t_s,
                               const DistanceField* field) const;

  TrackMemoryOptions options_;
  std::map<int, RememberedTrack> tracks_;
  int seen_empty_drops_ = 0;
  int age_drops_ = 0;
};

}  // namespace vantage
