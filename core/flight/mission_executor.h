#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/common/mission.h"
#include "core/common/status.h"
#include "core/common/typed_id.h"
#include "core/flight/bspline.h"
#include "core/flight/bspline_planner.h"
#include "core/flight/flight_log.h"
#include "core/flight/give_way.h"
#include "core/flight/mpc_controller.h"
#include "core/flight/occupancy_map.h"
#include "core/flight/track_memory.h"
#include "core/flight/vehicle_interface.h"
#include "core/flight/view_angle_planner.h"

namespace vantage {

/// Settings of the mission executor. The vehicle limits come from the mission.
struct MissionExecutorOptions {
  /// Position tolerance for "at the goal", metres. Default 0.15 m.
  double goal_tolerance_m = 0.15;
  /// Speed below which the vehicle counts as stopped, m/s. Default 0.1 m/s.
  double stop_speed_mps = 0.1;
  /// Yaw tolerance for "aligned", radians. Default 3 deg.
  double yaw_tolerance_rad = 0.05235987755982988;
  /// Time held at each viewpoint for the capture, seconds; at least one camera frame is taken.
  /// Default 1 s.
  double capture_hold_s = 1.0;
  /// Reference governor: when the vehicle lags the reference trajectory by more than
  /// `reference_slow_error_m` (held back by an obstacle the reference does not know, such as a
  /// person), the reference slows down, and it waits altogether from
  /// `reference_stop_error_m` on, so that the MPC is not pulled into the obstacle by a
  /// reference running away. Defaults 0.3 m and 0.8 m.
  double reference_slow_error_m = 0.3;
  double reference_stop_error_m = 0.8;
  /// The static planner starts from the vehicle's velocity and the last setpoint's
  /// acceleration, the latter capped at this fraction of the mission's acceleration limit. At
  /// the limit itself a spline cannot bend without breaking it, and the time scaling stretched
  /// such plans without end (docs/flight-control.md, "Feasibility"). The MPC tracks the
  /// reference's position and velocity, so a cut in its acceleration should not reach the
  /// vehicle as a jump (not measured separately). In (0, 1].
  /// Default 0.5.
  double plan_start_accel_fraction = 0.5;
  /// Rate of the MPC solves (setpoints are sampled from its plan in between), Hz. Default 10.
  double mpc_rate_hz = 10.0;
  /// Rate of the replan / blocked-viewpoint checks, Hz. Default 5.
  double check_rate_hz = 5.0;
  /// Rate of "state" and "setpoint" log records, Hz. Default 10.
  double log_rate_hz = 10.0;
  /// Take-off climb above the first state, metres, when the vehicle starts below the
  /// mission's start pose; the climb ends at the start pose's height. Default 0 (the start
  /// height alone decides).
  double takeoff_extra_height_m = 0.0;
  /// Blocked viewpoint: free poses are searched within this distance of it, metres. Default 1 m.
  double relocate_radius_m = 1.0;
  /// Spacing of the relocation candidates, metres. Default 0.1 m.
  double relocate_step_m = 0.1;
  /// Resolution of the A* guide search, metres. Default 0.2 m.
  double astar_resolution_m = 0.2;
  /// A* node budget before a goal counts as unreachable. Default 300000.
  int astar_max_expansions = 300000;
  /// A viewpoint leg is given up after this many consecutive failed plans. Default 3.
  int max_plan_failures = 3;
  /// A leg is given up when it takes longer than this factor times its planned duration plus
  /// `leg_timeout_extra_s`. Defaults 4 and 30 s.
  double leg_timeout_factor = 4.0;
  double leg_timeout_extra_s = 30.0;
  /// No state for this long is a state dropout (hold with the last good setpoint), seconds.
  /// Default 0.2 s.
  double state_timeout_s = 0.2;
  /// No LiDAR scan for this long, once scans have been seen, is a LiDAR dropout: the vehicle
  /// brakes and hovers until scans return, seconds. Default 0.5 s.
  double scan_timeout_s = 0.5;
  /// A position estimate that lands farther than this from where the last one and the mean
  /// velocity put it is a jump (an estimator reset, a bad fix): the vehicle brakes for
  /// `state_jump_settle_s`, then re-plans its leg from the new estimate. Defaults 0.25 m, 1 s.
  double state_jump_m = 0.25;
  double state_jump_settle_s = 1.0;
  /// Scan-to-map consistency (docs/flight-executor.md): a return between the geofence's floor
  /// and top is explained when it lands within scan_explained_m of an occupied voxel of the
  /// onboard map (the reference and what was seen since) or of a tracked person's box. Two
  /// scores per scan: the fraction of returns explained, and the fraction of the sensor's 12
  /// azimuth sectors whose returns are mostly explained. When both fall below
  /// scan_consistency_ratio times their medians over the last 20 accepted scans, the scan is
  /// registered at a wrong pose (a bad extrinsic or time stamp, a pose in another frame) and
  /// is refused whole, like a scan of unusable returns; a run of them is a LiDAR dropout. A
  /// new obstacle lowers the first score but few sectors, so it is mapped. The medians need
  /// 5 accepted scans first. Defaults 0.3 m and 0.7; ratio 0 disables the check.
  double scan_explained_m = 0.3;
  double scan_consistency_ratio = 0.7;
  /// Refusing scans blinds the map, so a disagreement that lasts this long is taken as the
  /// world's or the estimate's (scans are taken again, from a new baseline), and a detected
  /// jump of the estimate starts a new baseline at once. Seconds; default 3.
  double scan_max_refusal_s = 3.0;
  /// Watchdog: no progress for this long (no viewpoint captured or skipped, no phase change,
  /// and the goal never 0.5 m nearer than the nearest it has been) lands the vehicle where it
  /// is, with an event that says so. Every wait of the executor is bounded by itself; this
  /// catches a state nobody foresaw. 0 disables. Default 300 s.
  double watchdog_s = 300.0;
  /// A setpoint is out of limits when its speed exceeds max_speed_mps times this, or an axis
  /// of its acceleration exceeds max_accel_mps2 times this. Default 1.25 (MPC limits are soft).
  double limit_tolerance = 1.25;
  /// Lift the wall-time caps of the B-spline planner and the MPC (iteration caps remain), so
  /// that the result does not depend on machine speed. For simulation and tests. Default false.
  bool deterministic = false;
  /// Land at the end (after returning to start when the mission says so). Default true.
  bool land_at_end = true;
  /// Height above the first state's height at which the landing ends, metres. Default 0.
  double land_height_m = 0.0;

  /// Sub-component settings. Speed and acceleration limits are overwritten from the mission.
  BsplinePlannerOptions bspline;
  ReplanOptions replan;
  MpcControllerOptions mpc;
  ViewAnglePlannerOptions view_angle;
  /// Giving way to people in narrow places (core/flight/give_way.h).
  GiveWayOptions give_way;
  /// Memory of people that perception stops reporting (core/flight/track_memory.h).
  TrackMemoryOptions tracks;
  /// Viewpoints skipped because people kept the way blocked (give_way.max_wait_s) are tried
  /// once more after the last viewpoint, before going home. Default true.
  bool revisit_blocked = true;

  /// OK, or names the first field that is out of range.
  Status Validate() const;
};

/// Phases of the state machine, in mission order.
enum class ExecutorPhase {
  kIdle,        ///< Before the first Step().
  kTakeoff,     ///< Climbing to the start pose.
  kTransit,     ///< Flying the B-spline/MPC route to the current goal.
  kAlignYaw,    ///< Stopped at the goal, turning to the capture yaw.
  kCapture,     ///< Holding for the capture.
  kReturnHome,  ///< Flying back to the start pose.
  kLand,        ///< Descending.
  kDone,        ///< Finished; the setpoint holds the final position.
};

const char* ExecutorPhaseName(ExecutorPhase phase);

/// What happened to one viewpoint.
enum class ViewpointOutcome { kPending, kVisited, kAdapted, kRelocated, kSkipped };

const char* ViewpointOutcomeName(ViewpointOutcome outcome);

/// Whether a setpoint's acceleration is within limits: every axis within max_accel_mps2, or,
/// for braking, the part against the setpoint's velocity within max(max_accel_mps2,
/// brake_decel_mps2) and every axis of the rest within max_accel_mps2 (all times `tolerance`).
bool SetpointAccelerationWithin(const FlightSetpoint& sp, double max_accel_mps2,
                                double brake_decel_mps2, double tolerance);

struct ViewpointRecord {
  ViewpointId id;
  ViewpointOutcome outcome = ViewpointOutcome::kPending;
  /// Pose actually used for the capture (valid unless skipped).
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();
  double yaw_rad = 0.0;
  /// Why it was blocked or skipped; empty otherwise.
  std::string reason;
};

/// The status line that tells the operator a viewpoint's outcome, as vantage-fly sends it to
/// the ground station (MAVLink STATUSTEXT) and `vantage sim --sitl` reads it back into its
/// report: "vantage: viewpoint <id> <outcome>[: <reason>]", e.g. "vantage: viewpoint 12
/// skipped: leg timed out". "" for a pending record.
std::string ViewpointStatusLine(const ViewpointRecord& record);
/// Reads such a line into the record's id, outcome and reason (not the pose, which the line
/// does not carry). False, and `record` unchanged, for any other line.
bool ParseViewpointStatusLine(const std::string& line, ViewpointRecord* record);

/// Percentiles of wall-time measurements, milliseconds (informational, not deterministic).
struct TimingStats {
  int count = 0;
  double median_ms = 0.0;
  double p99_ms = 0.0;
  double max_ms = 0.0;
};

/// The run so far.
struct MissionExecutorSummary {
  /// OK while flying and when the mission completed; otherwise why the executor could not
  /// start (invalid options/mission, map failure) or why it ended early.
  Status status;
  ExecutorPhase phase = ExecutorPhase::kIdle;
  int viewpoints_total = 0;
  int viewpoints_visited = 0;    ///< Captured (nominal, adapted or relocated).
  int viewpoints_blocked = 0;    ///< Found blocked (then adapted, relocated or skipped).
  int viewpoints_adapted = 0;    ///< Captured with a yaw chosen by the view-angle planner.
  int viewpoints_relocated = 0;  ///< Captured from a moved pose.
  int viewpoints_skipped = 0;
  int replans = 0;
  int plan_failures = 0;
  int fallbacks = 0;  ///< Setpoints replaced by braking or hover.
  /// Seconds by which the reference governor delayed the reference trajectories in total.
  double reference_wait_s = 0.0;
  /// Times the executor gave way to a person (flew to a refuge), and the seconds it spent so.
  int give_ways = 0;
  double give_way_s = 0.0;
  /// Of the give ways: evasions (no refuge nor retreat: to the place farthest in time from
  /// contact), and holds (not even that: the reference stopped).
  int evasions = 0;
  int give_way_holds = 0;
  /// Viewpoints skipped because people blocked the way, and of those, the ones captured when
  /// tried again at the end.
  int viewpoints_blocked_by_people = 0;
  int viewpoints_revisited = 0;
  /// Tracks that perception stopped reporting and the executor kept (coasting) until their
  /// place was seen empty, or forgot when too old.
  int tracks_seen_empty = 0;
  int tracks_forgotten = 0;
  /// Check ticks (check_rate_hz) at which braking at once would have brought the drone to rest
  /// inside a person's predicted occupancy (give_way.contact_distance_m, reaction_s), and their
  /// time in seconds: the passive-safety measure of docs/flight-control.md.
  int passive_safety_violations = 0;
  /// Legs that stopped at the entry of a narrow place to look before entering it.
  int peeks = 0;
  /// Times the people guard (give_way.guard_*) took over from the MPC (an episode starts when
  /// it acts after a second without), and the setpoint time it acted [s].
  int people_guards = 0;
  double people_guard_s = 0.0;
  double passive_safety_violation_s = 0.0;
  int mpc_fallbacks = 0;  ///< MPC solves that kept the previous plan or braked.
  int sensor_dropouts = 0;
  int scans_rejected = 0;      ///< LiDAR scans refused (unusable returns, or inconsistent).
  int scans_inconsistent = 0;  ///< Of those, refused by the scan-to-map consistency check.
  int watchdog_landings = 0;   ///< Landings ordered by the watchdog (watchdog_s).
  int state_jumps = 0;  ///< Jumps of the position estimate (MissionExecutorOptions::state_jump_m).
  int scans_inserted = 0;
  int camera_frames = 0;
  int steps = 0;
  /// Smallest distance-field value at the vehicle's reported positions, metres.
  double min_clearance_m = 0.0;
  double flight_time_s = 0.0;
  double path_length_m = 0.0;
  TimingStats mpc_ms, bspline_ms, view_angle_ms, map_insert_ms;
  std::vector<ViewpointRecord> viewpoints;
};

/// Inputs of one Step(). `cloud` and `obstacles` are null when nothing new arrived.
struct ExecutorInputs {
  /// Null (or `valid` false) when no state estimate arrived this tick.
  const VehicleState* state = nullptr;
  const PointCloudInput* cloud = nullptr;
  const DynamicObstacleInput* obstacles = nullptr;
};

/// The mission executor (issue 4, part 5): a single-threaded, deterministic state machine that
/// the caller drives at a fixed setpoint rate (50-100 Hz) with Step(). Take-off, then for each
/// viewpoint in flight order: check it against the live map (blocked -> relocate to the
/// nearest reachable free pose within `relocate_radius_m` and/or adapt the yaw with the
/// view-angle planner, or skip with a reason), plan an A*-guided B-spline to it, track it with
/// the MPC (replanning when CheckReplan says so), align the yaw, hold for the capture; finally
/// return to start (when the mission says so) and land.
///
/// Every setpoint is checked (finite, speed, acceleration, yaw rate, geofence = mission
/// bounds); a failing one is replaced by braking or hover and logged. Step() never throws and
/// never returns a non-finite value. See docs/flight-executor.md.
class MissionExecutor {
 public:
  /// `map` is the onboard map, already seeded (from the mission's reference OctoMap, or from
  /// points in tests); the executor updates it with the scans it is given. `log` may be null.
  /// Problems (invalid options or mission) are reported by status(); Step() then hovers.
  MissionExecutor(const MissionExecutorOptions& options, const Mission& mission,
                  std::unique_ptr<OccupancyMap> map, FlightLogWriter* log);
  ~MissionExecutor();
  MissionExecutor(const MissionExecutor&) = delete;
  MissionExecutor& operator=(const MissionExecutor&) = delete;

  const Status& status() const { return status_; }

  /// One tick at time `t_s` (seconds, non-decreasing; a smaller or non-finite time is taken as
  /// the last one). Returns the setpoint to send. The first valid state is home and starts the
  /// mission; before it the setpoint is a zero-velocity one at the mission start, which an
  /// adapter must not forward. An executor with a bad status() holds the vehicle's position.
  FlightSetpoint Step(double t_s, const ExecutorInputs& inputs);

  bool done() const { return phase_ == ExecutorPhase::kDone; }
  ExecutorPhase phase() const { return phase_; }
  /// Index into mission.viewpoints of the current goal (== count when past the last).
  int current_viewpoint_index() const { return viewpoint_index_; }

  /// The viewpoints' outcomes so far, in flight order (Summary().viewpoints, without the
  /// copy).
  const std::vector<ViewpointRecord>& viewpoint_records() const { return summary_.viewpoints; }
  /// Summary of the run so far, with timing percentiles.
  MissionExecutorSummary Summary() const;
  /// Writes the "summary" record to the log (deterministic fields) and a "timing_summary".
  void WriteSummaryToLog(double t_s) const;

  const OccupancyMap& map() const { return *map_; }
  OccupancyMap* mutable_map() { return map_.get(); }
  /// The reference trajectory in use (empty when none).
  const UniformBSpline& trajectory() const { return trajectory_; }
  /// Where the reference will be `ahead_s` after `t_s` (clamped to its end), and its velocity
  /// there [m, m/s, W]; false without a reference.
  bool ReferenceAhead(double t_s, double ahead_s, Eigen::Vector3d* p_W, Eigen::Vector3d* v_W) const;

  /// Fault injection (the simulator's `mpc-fail` and `planner-fail`, tests; never used in
  /// flight): the next `count` MPC solves, or static-planner runs, fail as a solver failure
  /// would, and the executor takes its usual fallback.
  enum class InjectedFailure { kMpc, kPlanner };
  void InjectFailures(InjectedFailure what, int count);

 private:
  struct Goal {
    Eigen::Vector3d p_W = Eigen::Vector3d::Zero();
    double yaw_rad = 0.0;
    ViewpointId viewpoint;  // Invalid for take-off, home and landing goals.
  };

  void SetPhase(double t_s, ExecutorPhase phase);
  // The parts of a tick (Step), in the order Step calls them.
  // The state estimate: whether this tick's is usable; a jump of it brakes and re-plans
  // (mission_executor_sensors.cc).
  bool IntakeState(double t_s, const ExecutorInputs& inputs);
  // The first usable tick starts the flight (home, take-off); false, with the setpoint to
  // send in `hold`, while the executor cannot start.
  bool Start(double t_s, bool state_ok, const VehicleState* in, FlightSetpoint* hold);
  // State dropouts, clearance and path length (mission_executor_sensors.cc).
  void AccountState(double t_s, bool state_ok, const VehicleState& state);
  // The people's tracks into the track memory (mission_executor_sensors.cc).
  void IntakeTracks(double t_s, const ExecutorInputs& inputs, const VehicleState& state);
  // The LiDAR scan into the map, unless it is refused; LiDAR dropouts
  // (mission_executor_sensors.cc).
  void IntakeScan(double t_s, const ExecutorInputs& inputs);
  // Scan-to-map consistency: false when the scan is refused as taken from a wrong pose
  // (options_.scan_consistency_ratio).
  bool ScanMatchesMap(double t_s, const PointCloudInput& cloud,
                      const std::vector<DynamicObstacleTrack>& scan_tracks);
  // No progress for options_.watchdog_s lands the vehicle.
  void CheckWatchdog(double t_s, const VehicleState& state);
  // The give-way check at its rate, in the phases that give way
  // (mission_executor_give_way.cc).
  void GiveWayTick(double t_s, const VehicleState& state);
  // Blocked goal, leg time-out and replan trigger, at the check rate, in the moving phases.
  void PeriodicChecks(double t_s, const VehicleState& state);
  // The state machine's progress: goal reached, yaw aligned, capture complete.
  void AdvancePhase(double t_s, const VehicleState& state);
  // After the capture at a blocked viewpoint: turns to one more view when the view-angle
  // planner finds one that adds enough (Alg. 2); at most once per viewpoint. False when the
  // capture is complete.
  bool TakeExtraView(double t_s);
  void Event(double t_s, FlightEventType type, ViewpointId id, const std::string& detail);
  void BeginNextViewpoint(double t_s, const VehicleState& state);
  // Skips the current viewpoint; one that people kept blocked is tried again at the end.
  void SkipViewpoint(double t_s, const std::string& reason, bool blocked_by_people = false);
  // On to the next viewpoint index (the flight order, then the second round of revisits).
  void AdvanceViewpoint();
  // Starts the second round over the viewpoints that people blocked; false when none is left.
  bool StartRevisit(double t_s);
  void PrepareRevisit();
  bool ResolveBlocked(double t_s, const VehicleState& state, Goal* goal, std::string* reason);
  bool PlanTo(double t_s, const VehicleState& state, const Goal& goal, const char* why);
  bool FindEscape(const Eigen::Vector3d& p_W, Eigen::Vector3d* free_W) const;
  // Makes `trajectory` the reference from t_s on and logs the replan (why, then duration).
  void Adopt(double t_s, const UniformBSpline& trajectory, ViewpointId viewpoint,
             const std::string& why);
  bool PlanTrajectory(double t_s, const VehicleState& state, const Goal& goal, UniformBSpline* out,
                      std::string* failure);
  bool FindGuide(const Eigen::Vector3d& from_W, const Eigen::Vector3d& to_W,
                 std::vector<Eigen::Vector3d>* guide) const;
  bool InFence(const Eigen::Vector3d& p_W, double margin_m) const;
  FlightSetpoint Track(double t_s, const VehicleState& state, const char** source);
  FlightSetpoint Hover(double t_s, const Eigen::Vector3d& p_W, double yaw_rad) const;
  FlightSetpoint Brake(double t_s, const VehicleState& state) const;
  // The airframe's braking deceleration: the people guard's evasion limit (or the cruise's,
  // where that is higher) [m/s^2].
  double BrakeDecelMps2() const;
  bool CheckSetpoint(const FlightSetpoint& sp, std::string* why) const;
  FlightSetpoint Finish(double t_s, const VehicleState& state, FlightSetpoint sp,
                        const char* source);
  // The people guard on a setpoint (GuardSetpointFromPeople), in the phases that give way.
  // Returns whether the setpoint is an evasion (held to the evasion limits).
  bool GuardFromPeople(double t_s, const VehicleState& state, FlightSetpoint* sp,
                       const char** source);
  // Within kEvasionSettleS of the people guard's last evasion setpoint.
  bool AfterEvasion(double t_s) const;
  void AfterGoalReached(double t_s, const VehicleState& state);
  void StartLanding(double t_s, const VehicleState& state);
  void LogCamera(double t_s, const VehicleState& state);
  std::vector<DynamicObstacleTrack> TracksAt(double t_s) const;
  KinematicState PlanStart(const VehicleState& state) const;
  // `tracks`: the remembered tracks at t_s with low-passed velocities.
  void CheckGiveWay(double t_s, const VehicleState& state,
                    const std::vector<DynamicObstacleTrack>& tracks);
  bool PlanRefuge(double t_s, const VehicleState& state, const RefugeSearch& refuge,
                  std::string* failure);
  // Ends a give-way episode (its time goes to the summary and the leg's deadline).
  double EndGiveWay(double t_s);
  // Whether the leg from `state` to the goal can be taken now: planned, and clear of every
  // person's predicted path over give_way.resume_horizon_s (the reservation of the way).
  bool WayOnIsClear(double t_s, const VehicleState& state,
                    const std::vector<DynamicObstacleTrack>& tracks);
  // Whether `leg` (from its start) is clear of every person over give_way.resume_horizon_s,
  // judged as strictly as the checks in flight at cruise speed.
  bool LegIsClear(const UniformBSpline& leg, const std::vector<DynamicObstacleTrack>& tracks) const;
  // The remembered people with their recent trails (TrackMemory), as predicted at t_s.
  std::vector<PersonTrail> TrailsAt(double t_s) const;
  // Whether the goal is off the trails of the people about (give_way.trail_distance_m); always
  // for goals that are not viewpoints (take-off, home, landing): those are waited for.
  bool GoalOffTrails(double t_s) const;
  // The skip reason of a viewpoint on such a route, in this round.
  const char* OnRouteReason() const;
  // Starts a wait at `p_W` with no particular person (a leg's start, a peek), released by the
  // whole-leg check from `release_s` on.
  void BeginWait(double t_s, const Eigen::Vector3d& p_W, double release_s,
                 const std::string& detail);
  // At the start of a leg: true when the leg may be flown now; otherwise the drone waits
  // where it is (giving way with no particular person) until the way is clear.
  bool ReserveLeg(double t_s, const VehicleState& state);
  double StoppingDistance(const VehicleState& state) const;
  double LimitYaw(double target_yaw_rad, double dt_s);

  MissionExecutorOptions options_;
  Mission mission_;
  std::unique_ptr<OccupancyMap> map_;
  FlightLogWriter* log_;
  Status status_;
  std::unique_ptr<BsplinePlanner> bspline_;
  std::unique_ptr<MpcController> mpc_;
  std::unique_ptr<ViewAnglePlanner> view_angle_;

  ExecutorPhase phase_ = ExecutorPhase::kIdle;
  int viewpoint_index_ = 0;
  Goal goal_;
  // Index of the viewpoint whose extra view (TakeExtraView) has been considered.
  int extra_view_of_ = -1;
  UniformBSpline trajectory_;
  double trajectory_start_s_ = 0.0;
  // Time of the last reference-governor update (see reference_slow_error_m).
  double governor_time_s_ = 0.0;
  double leg_start_s_ = 0.0;
  double leg_deadline_s_ = 0.0;
  int consecutive_plan_failures_ = 0;
  double phase_start_s_ = 0.0;
  double next_mpc_s_ = 0.0;
  double next_check_s_ = 0.0;
  double next_log_s_ = 0.0;
  double next_frame_s_ = 0.0;
  double last_t_s_ = 0.0;
  bool started_ = false;
  Eigen::Vector3d home_p_W_ = Eigen::Vector3d::Zero();
  // Last good state and the time it arrived; the last setpoint sent.
  VehicleState last_state_;
  double last_state_time_s_ = -1.0;
  bool state_dropout_ = false;
  // Braking after a jump of the position estimate until this time, then re-planning.
  double jump_settle_until_s_ = -1.0;
  bool replan_after_jump_ = false;
  int injected_planner_failures_ = 0;
  // Watchdog: what counted as progress last, and when.
  ExecutorPhase watchdog_phase_ = ExecutorPhase::kTakeoff;
  int watchdog_outcomes_ = -1;
  // Viewpoint outcomes so far (captured or skipped), counting each again in the revisit round.
  int outcome_events_ = 0;
  double watchdog_best_m_ = 0.0;
  double watchdog_since_s_ = 0.0;
  double last_scan_time_s_ = -1.0;
  bool scan_dropout_ = false;
  bool scan_rejected_ = false;
  // Explained fractions of the last accepted scans (scan_consistency_ratio), oldest first.
  std::vector<double> scan_explained_history_;
  std::vector<double> scan_sector_history_;
  bool scan_inconsistent_ = false;  // The last scan failed the consistency check.
  double scan_inconsistent_since_s_ = 0.0;
  // Reported and coasting tracks of people; the time of the last report.
  TrackMemory tracks_;
  double tracks_time_s_ = 0.0;
  bool have_tracks_ = false;
  // Viewpoint indices skipped because people blocked the way, to try once more at the end,
  // and whether that second round has begun.
  std::vector<int> revisit_;
  bool revisiting_ = false;
  size_t revisit_pos_ = 0;
  FlightSetpoint last_setpoint_;
  bool have_setpoint_ = false;
  double yaw_cmd_rad_ = 0.0;
  std::string fallback_reason_;
  // Set during a Step when the executor itself replaces the setpoint (dropouts, no plan).
  std::string fallback_why_;
  std::string last_plan_failure_;
  std::string last_mpc_fallback_;
  bool mpc_braking_ = false;
  int new_voxels_seen_ = 0;
  int capture_frames_ = 0;
  double start_time_s_ = 0.0;
  // Giving way: the track given way to, since when, and the next check.
  // Flying a straight escape out of the collision distance before planning the leg.
  bool escaping_ = false;
  bool giving_way_ = false;
  int give_way_track_id_ = -1;
  double give_way_start_s_ = 0.0;
  // Seconds given way on the current leg in earlier episodes (the wait budget is per leg).
  double leg_give_way_s_ = 0.0;
  // Viewpoints deferred in a row because the way there was not clear of people.
  int deferrals_in_row_ = 0;
  // People have been reported in this flight (then legs from the open into a narrow place
  // stop at its entry to look first).
  bool people_seen_ = false;
  Eigen::Vector3d give_way_refuge_W_ = Eigen::Vector3d::Zero();
  double next_give_way_s_ = 0.0;
  // The people guard's last check and last action [s].
  double last_guard_check_s_ = 0.0;
  double last_guard_active_s_ = -1e9;
  // The people guard's last evasion setpoint: setpoints are held to the evasion limits from it
  // for kEvasionSettleS (the drone brakes from evasion speed) [s].
  double last_evasion_s_ = -1e9;
  double next_give_way_release_s_ = 0.0;
  std::string last_give_way_failure_;
  // A conflict with no way to give way holds the reference (the vehicle brakes and lets the
  // MPC keep its distance from rest) until this time; renewed at every check that still finds
  // the conflict.
  double give_way_hold_until_s_ = -1.0;

  MissionExecutorSummary summary_;
  std::vector<double> mpc_ms_, bspline_ms_, view_angle_ms_, map_insert_ms_;
  bool have_prev_position_ = false;
  Eigen::Vector3d prev_position_W_ = Eigen::Vector3d::Zero();
};

}  // namespace vantage
