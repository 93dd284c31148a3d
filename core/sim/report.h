#pragma once

#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/common/typed_id.h"
#include "core/sim/coverage.h"
#include "core/sim/vehicle.h"
#include "core/sim/world.h"

namespace vantage {

/// The drone's body touched the world: its centre came closer than the body radius.
struct CollisionEvent {
  double t_s = 0.0;
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();
  WorldObject object = WorldObject::kNone;
  int index = -1;
  /// Distance from the drone's centre to the surface at the event [m].
  double distance_m = 0.0;
};

/// What the body touched or came near, for the report: a person (a moving obstacle), an
/// unforeseen static box, or the structure (the reference map, the floor and the ceiling).
enum class ContactKind { kPerson, kBox, kWall };

/// "person", "box" or "wall".
const char* ContactKindName(ContactKind kind);

/// The kind of a world object; kWall for kReferenceMap, kFloor, kCeiling (and kNone).
ContactKind ContactKindOf(WorldObject object);

/// Smallest clearance (distance to the surface minus the body radius) per kind of object [m];
/// +inf for a kind the flight never measured (a world without people has no person clearance).
struct ClearanceByKind {
  double person_m = std::numeric_limits<double>::infinity();
  double box_m = std::numeric_limits<double>::infinity();
  double wall_m = std::numeric_limits<double>::infinity();
};

/// Watches the flown states; reports a new event each time the body enters contact with the
/// world (staying in contact is one collision; leaving and touching again is another).
class CollisionMonitor {
 public:
  /// `layers` selects what counts. The floor and the ceiling share one flag: pass
  /// kLayerAll & ~kLayerFloorCeiling to ignore both (for example around take-off and landing).
  /// Default everything.
  explicit CollisionMonitor(double body_radius_m, unsigned layers = kLayerAll)
      : body_radius_m_(body_radius_m), layers_(layers) {}

  /// Checks p_W at time t_s. Returns true when a new collision starts (and appends it to
  /// events()). Also tracks the minimum clearance (distance to the world minus body radius).
  bool Update(const World& world, double t_s, const Eigen::Vector3d& p_W);

  const std::vector<CollisionEvent>& events() const { return events_; }
  /// Smallest distance to the world minus the body radius seen so far [m]; +inf before any
  /// Update.
  double min_clearance_m() const { return min_clearance_m_; }
  /// The same minimum split by kind of object (the smallest of the three is min_clearance_m()).
  const ClearanceByKind& min_clearance_by_kind() const { return by_kind_; }

 private:
  double body_radius_m_;
  unsigned layers_;
  bool in_contact_ = false;
  double min_clearance_m_ = std::numeric_limits<double>::infinity();
  ClearanceByKind by_kind_;
  std::vector<CollisionEvent> events_;
};

/// A viewpoint the executor skipped, and why (MissionExecutorSummary::viewpoints).
struct SkippedViewpoint {
  ViewpointId id;
  std::string reason;
};

/// How a simulated flight ended, one per flight, in this order of precedence: any collision
/// makes it kCollision; otherwise a flight stopped by the time limit is kTimeOut; otherwise a
/// finished mission that skipped a viewpoint is kCompletedWithSkips, else kCompleted.
enum class SimOutcome { kCompleted, kCompletedWithSkips, kCollision, kTimeOut };

/// "completed", "completed_with_skips", "collision" or "time_out".
const char* SimOutcomeName(SimOutcome outcome);

/// The outcome rule above.
SimOutcome ClassifySimOutcome(int collisions, bool timed_out, int viewpoints_skipped);

/// What a simulated flight recorded.
struct SimRecord {
  /// Camera frames at the camera's frame rate.
  std::vector<CameraFrame> frames;
  /// True vehicle states, in time order (empty with SimulatorOptions::keep_states off).
  std::vector<SimVehicleState> states;
  /// Time from the first to the last state [s] and the length of the true path [m], kept as
  /// the flight goes (also without `states`).
  double flight_time_s = 0.0;
  double path_length_m = 0.0;
  std::vector<CollisionEvent> collisions;
  /// Minimum clearance seen during the flight [m] (from CollisionMonitor), overall and by kind.
  double min_clearance_m = 0.0;
  ClearanceByKind min_clearance_by_kind;
  /// The flight was stopped by the time limit before the mission finished.
  bool timed_out = false;
  std::vector<ViewpointId> viewpoints_visited;
  std::vector<ViewpointId> viewpoints_blocked;
  std::vector<ViewpointId> viewpoints_skipped;
  /// The skipped viewpoints with the executor's reasons, in the order they were skipped.
  std::vector<SkippedViewpoint> skipped;
  /// Times the executor gave way to a person, and the seconds spent so (MissionExecutorSummary).
  int give_ways = 0;
  double give_way_s = 0.0;
  /// Wall-clock durations of the onboard planner's cycles [ms].
  std::vector<double> planner_cycle_ms;
  /// Wall-clock time the simulation took [s].
  double wall_time_s = 0.0;
};

struct TimingPercentiles {
  int count = 0;
  double p50_ms = 0.0;
  double p90_ms = 0.0;
  double p99_ms = 0.0;
  double max_ms = 0.0;
};

/// Nearest-rank percentiles (core/common/percentiles.h) of `values_ms`; zeros when empty.
TimingPercentiles ComputePercentiles(std::vector<double> values_ms);

struct SimReport {
  double coverage = 0.0;
  int coverage_target_samples = 0;
  int coverage_excluded_samples = 0;
  int coverage_covered_samples = 0;
  double zbuffer_coverage = 0.0;
  int collisions = 0;
  /// Collisions split by ContactKind of the object touched (they sum to `collisions`).
  int collisions_person = 0;
  int collisions_box = 0;
  int collisions_wall = 0;
  double min_clearance_m = 0.0;
  ClearanceByKind min_clearance_by_kind;
  /// Stopped by the time limit (SimRecord::timed_out), and the outcome of the flight.
  bool timed_out = false;
  SimOutcome outcome = SimOutcome::kCompleted;
  double flight_time_s = 0.0;
  double path_length_m = 0.0;
  /// Mean of |wrap(yaw_k - yaw_k-1)| over consecutive camera frames [rad].
  double mean_abs_yaw_change_rad = 0.0;
  int viewpoints_visited = 0;
  int viewpoints_blocked = 0;
  int viewpoints_skipped = 0;
  /// The skipped viewpoints with their reasons (SimRecord::skipped).
  std::vector<SkippedViewpoint> skipped;
  int give_ways = 0;
  double give_way_s = 0.0;
  TimingPercentiles planner_timing;
  /// flight_time_s / wall_time_s; 0 when the wall time is 0.
  double real_time_factor = 0.0;
};

/// Fills the report. flight_time_s is the time span of the states (or, without states, of the
/// frames); path_length_m sums the distances between consecutive states; the collisions are
/// counted by kind and the outcome follows ClassifySimOutcome.
SimReport MakeSimReport(const SimRecord& record, const CoverageResult& coverage);

}  // namespace vantage
