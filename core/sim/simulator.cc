#include "core/sim/simulator.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <utility>

#include <Eigen/Geometry>

#include "core/common/angles.h"
#include "core/sim/coverage.h"

namespace vantage {
namespace {

using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

bool StartsWith(const std::string& s, const char* prefix) { return s.rfind(prefix, 0) == 0; }

// "(x, y)" of a point in plan, to the centimetre.
std::string Plan(const Eigen::Vector3d& p_W) {
  char buffer[96];
  std::snprintf(buffer, sizeof(buffer), "(%.2f, %.2f)", p_W.x(), p_W.y());
  return buffer;
}

// Layers that stand in a person's or a panel's way (the floor and ceiling do not).
constexpr unsigned kSolidLayers = kLayerReferenceMap | kLayerStaticBoxes | kLayerMovingBoxes;

// Horizontal unit direction the drone is heading: its velocity, else its yaw.
Eigen::Vector3d Heading(const SimVehicleState& truth) {
  Eigen::Vector3d v(truth.v_W.x(), truth.v_W.y(), 0.0);
  if (v.norm() > 0.2) return v.normalized();
  return Eigen::Vector3d(std::cos(truth.yaw_rad), std::sin(truth.yaw_rad), 0.0);
}

// Whether a person's column (0.25 m half width + 0.05 m) stands free at base point b_W, from
// 0.5 m up: a tunnel mesh has its floor among its triangles.
bool ColumnFree(const World& world, const Eigen::Vector3d& b_W, double t_s) {
  for (double z : {0.5, 0.9, 1.5}) {
    if (world.Distance(Eigen::Vector3d(b_W.x(), b_W.y(), z), t_s, kSolidLayers).distance_m < 0.3)
      return false;
  }
  return true;
}

// person-steps-in: a person 2.5 m (else 2 or 1.5 m) from the drone who walks through the
// drone's place at 1.2 m/s to as far past it (up to 2.5 m), then paces back and forth. They come
// from where the drone is heading: its velocity, else its reference 2 s ahead, else its yaw,
// else its left, right or back (a drone at a capture faces a wall). False when no such place is
// free.
bool PlacePerson(const World& world, const MissionExecutor& executor, const SimVehicleState& truth,
                 double t_s, MovingBox* box, std::string* detail) {
  const Eigen::Vector3d p(truth.p_W.x(), truth.p_W.y(), 0.0);
  std::vector<Eigen::Vector3d> directions;
  const Eigen::Vector3d v(truth.v_W.x(), truth.v_W.y(), 0.0);
  if (v.norm() > 0.2) directions.push_back(v.normalized());
  Eigen::Vector3d ref_W, ref_v_W;
  if (executor.ReferenceAhead(t_s, 2.0, &ref_W, &ref_v_W)) {
    const Eigen::Vector3d to(ref_W.x() - p.x(), ref_W.y() - p.y(), 0.0);
    if (to.norm() > 0.3) directions.push_back(to.normalized());
  }
  for (double turn : {0.0, kPi / 2, -kPi / 2, kPi}) {
    directions.emplace_back(std::cos(truth.yaw_rad + turn), std::sin(truth.yaw_rad + turn), 0.0);
  }
  for (const Eigen::Vector3d& dir : directions) {
    for (double ahead : {2.5, 2.0, 1.5}) {
      const Eigen::Vector3d from = p + ahead * dir;
      bool free = true;
      for (double s = 0.0; s <= ahead - 0.6 && free; s += 0.1) {
        free = ColumnFree(world, from - s * dir, t_s);
      }
      if (!free) continue;
      double behind = 0.0;
      while (behind < 2.5 && ColumnFree(world, p - (behind + 0.1) * dir, t_s)) behind += 0.1;
      box->size_m = Eigen::Vector3d(0.5, 0.5, 1.8);
      box->speed_mps = 1.2;
      box->waypoints_W = {from, p - behind * dir};
      box->loop = false;
      box->dwell_s = {t_s, 5.0};  // Stands at its first waypoint until now, then walks.
      *detail = "a person walks at 1.2 m/s from " + Plan(from) + " to " +
                Plan(box->waypoints_W[1]) + " through the drone's place " + Plan(p);
      return true;
    }
  }
  *detail = "not placed: no free place 1.5-2.5 m from the drone in any direction tried";
  return false;
}

// door-closes: a 0.2 m thick, 3 m wide panel from the floor to the map's top across the
// executor's reference 2 s ahead (else 3, 4 or 1.5 s; without a reference 2 m along the
// heading), at least 1 m from the drone and not touching it.
bool PlacePanel(const World& world, const MissionExecutor& executor, const SimVehicleState& truth,
                double t_s, double body_radius_m, OrientedBox* box, std::string* detail) {
  const Eigen::Vector3d p(truth.p_W.x(), truth.p_W.y(), 0.0);
  const double height = std::max(2.0, world.map_max_W().z());
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> candidates;  // centre, direction
  for (double ahead : {2.0, 3.0, 4.0, 1.5}) {
    Eigen::Vector3d c, v;
    if (!executor.ReferenceAhead(t_s, ahead, &c, &v)) break;
    c.z() = 0.0;
    v.z() = 0.0;
    const Eigen::Vector3d d = v.norm() > 0.1 ? v.normalized() : (c - p).normalized();
    if (d.allFinite()) candidates.emplace_back(c, d);
  }
  candidates.emplace_back(p + 2.0 * Heading(truth), Heading(truth));
  for (const auto& [c, d] : candidates) {
    const Eigen::Vector3d rel = p - c;
    const double along = std::abs(rel.dot(d));
    const double across = std::abs(rel.x() * d.y() - rel.y() * d.x());
    if (rel.norm() < 1.0 || (along < 0.1 + body_radius_m + 0.2 && across < 1.5 + body_radius_m))
      continue;
    box->center_W = Eigen::Vector3d(c.x(), c.y(), 0.5 * height);
    box->size_m = Eigen::Vector3d(0.2, 3.0, height);
    box->yaw_rad = std::atan2(d.y(), d.x());
    char distance[32];
    std::snprintf(distance, sizeof(distance), "%.2f m", rel.norm());
    *detail = "a panel 3 m wide closes across the route at " + Plan(c) + ", " + distance +
              " from the drone";
    return true;
  }
  *detail = "not placed: no place on the route at least 1 m from the drone";
  return false;
}

// What the faults have changed so far: the world (a copy, once an obstacle is added) and the
// offset of the position estimate.
struct FaultedWorld {
  const World* active = nullptr;
  std::unique_ptr<World> owned;
  Eigen::Vector3d odometry_offset_W = Eigen::Vector3d::Zero();

  template <typename Box, typename Add>
  void AddObstacle(const Box& box, Add add) {
    auto next = std::make_unique<World>(*active);
    if ((next.get()->*add)(box).ok()) {
      owned = std::move(next);
      active = owned.get();
    }
  }
};

// Starts fault `f` at t_s; returns what the log and the report say of it.
std::string StartFault(const FaultSpec& f, const Mission& mission, const SimVehicleState& truth,
                       double t_s, double body_radius_m, MissionExecutor* executor,
                       FaultedWorld* faulted) {
  std::string detail;
  switch (f.kind) {
    case FaultKind::kOdometryJump: {
      faulted->odometry_offset_W.x() += f.magnitude_m;
      char text[96];
      std::snprintf(text, sizeof(text), "the position estimate is now %.2f m east of the truth",
                    faulted->odometry_offset_W.x());
      return text;
    }
    case FaultKind::kMpcFailure:
      executor->InjectFailures(MissionExecutor::InjectedFailure::kMpc, f.count);
      return std::to_string(f.count) + " MPC solves fail";
    case FaultKind::kPlannerFailure:
      executor->InjectFailures(MissionExecutor::InjectedFailure::kPlanner, f.count);
      return std::to_string(f.count) + " static-planner runs fail";
    case FaultKind::kPersonStepsIn: {
      MovingBox person;
      if (PlacePerson(*faulted->active, *executor, truth, t_s, &person, &detail)) {
        faulted->AddObstacle(person, &World::AddMovingBox);
      }
      return detail;
    }
    case FaultKind::kDoorCloses: {
      OrientedBox panel;
      if (PlacePanel(*faulted->active, *executor, truth, t_s, body_radius_m, &panel, &detail)) {
        faulted->AddObstacle(panel, &World::AddStaticBox);
      }
      return detail;
    }
    case FaultKind::kViewpointBlocked: {
      if (f.count >= static_cast<int>(mission.viewpoints.size())) {
        return "not placed: the mission has " + std::to_string(mission.viewpoints.size()) +
               " viewpoints";
      }
      const Viewpoint& vp = mission.viewpoints[static_cast<size_t>(f.count)];
      if ((truth.p_W - vp.p_W).cwiseAbs().maxCoeff() < 0.3 + body_radius_m + 0.1) {
        return "not placed: the drone is at the viewpoint";
      }
      OrientedBox box;
      box.center_W = vp.p_W;
      box.size_m = Eigen::Vector3d::Constant(0.6);
      faulted->AddObstacle(box, &World::AddStaticBox);
      return "a 0.6 m box stands on viewpoint " + std::to_string(vp.id.value()) + " at " +
             Plan(vp.p_W);
    }
    default:
      return "until t = " +
             std::to_string(static_cast<int>(std::lround(f.start_s + f.duration_s))) + " s";
  }
}

}  // namespace

Status SimulatorOptions::Validate() const {
  if (!(std::isfinite(setpoint_rate_hz) && setpoint_rate_hz >= 20.0 && setpoint_rate_hz <= 1000.0))
    return Status::InvalidArgument("setpoint_rate_hz must be in [20, 1000] Hz");
  if (!(std::isfinite(max_time_s) && max_time_s >= 0.0))
    return Status::InvalidArgument("max_time_s must be finite and >= 0 (0 = from the mission)");
  if (!std::isfinite(body_radius_m))
    return Status::InvalidArgument("body_radius_m must be finite (<= 0 = from the mission)");
  if (Status s = lidar.Validate(); !s.ok()) return Status::InvalidArgument("lidar." + s.message());
  if (Status s = perception.Validate(); !s.ok())
    return Status::InvalidArgument("perception." + s.message());
  if (Status s = vehicle.Validate(); !s.ok())
    return Status::InvalidArgument("vehicle." + s.message());
  if (Status s = executor.Validate(); !s.ok())
    return Status::InvalidArgument("executor." + s.message());
  if (!(repeat >= 1 && repeat <= 10000))
    return Status::InvalidArgument("repeat must be in [1, 10000]");
  if (repeat > 1 && !next_map)
    return Status::InvalidArgument("repeat > 1 needs next_map for the later flights");
  for (size_t i = 0; i < faults.size(); ++i) {
    FaultSpec parsed;
    if (Status s = ParseFaultSpec(FaultSpecToString(faults[i]), &parsed); !s.ok())
      return Status::InvalidArgument("faults[" + std::to_string(i) + "]: " + s.message());
    if (external != nullptr && (faults[i].kind == FaultKind::kMpcFailure ||
                                faults[i].kind == FaultKind::kPlannerFailure)) {
      return Status::InvalidArgument("faults[" + std::to_string(i) +
                                     "]: acts inside the executor, which runs elsewhere "
                                     "with an external flight stack");
    }
  }
  if (external != nullptr && repeat != 1) {
    return Status::InvalidArgument("repeat must be 1 with an external flight stack");
  }
  return Status::Ok();
}

SimulationSummary RunSimulation(const World& world, const Mission& mission,
                                const Eigen::Vector3d& start_W, std::unique_ptr<OccupancyMap> map,
                                const SimulatorOptions& options, FlightLogWriter* log,
                                ProgressSink* progress, SimRecord* record) {
  SimulationSummary summary;
  *record = SimRecord();
  summary.status = options.Validate();
  if (!summary.status.ok()) return summary;
  if (!start_W.allFinite()) {
    summary.status = Status::InvalidArgument("start_W is not finite");
    return summary;
  }
  if (!(mission.camera.frame_rate_hz >= 5.0)) {
    summary.status = Status::InvalidArgument(
        "the mission camera's frame_rate_hz must be at least 5 Hz for the simulation");
    return summary;
  }
  const Clock::time_point wall_start = Clock::now();

  Mission flown = mission;
  if (!options.view_angle_adaptation) flown.segments.clear();
  MissionExecutorOptions executor_options = options.executor;
  executor_options.deterministic = true;
  auto executor_ptr =
      std::make_unique<MissionExecutor>(executor_options, flown, std::move(map), log);
  if (!executor_ptr->status().ok()) {
    summary.status = executor_ptr->status();
    return summary;
  }

  LidarOptions lidar_options = options.lidar;
  lidar_options.seed = options.seed;
  PerceptionOptions perception_options = options.perception;
  perception_options.seed = options.seed + 1;
  VehicleModelOptions vehicle_options = options.vehicle;
  vehicle_options.seed = options.seed + 2;

  LidarModel lidar(lidar_options);
  ObstaclePerception perception(perception_options);
  SimVehicleState initial;
  initial.p_W = start_W;
  initial.yaw_rad = mission.start_yaw_rad;
  VehicleModel vehicle(vehicle_options, initial);
  const double body_radius_m =
      options.body_radius_m > 0.0 ? options.body_radius_m : mission.limits.drone_radius_m;
  CollisionMonitor monitor(body_radius_m);

  const double period_s = 1.0 / options.setpoint_rate_hz;
  const double scan_period_s = 1.0 / lidar_options.rate_hz;
  const double frame_period_s = 1.0 / mission.camera.frame_rate_hz;
  const double max_time_s = options.max_time_s > 0.0
                                ? options.max_time_s
                                : static_cast<double>(options.repeat) *
                                      (120.0 + 4.0 * mission.stats.flight_time_s +
                                       10.0 * static_cast<double>(mission.viewpoints.size()));
  const int total = static_cast<int>(mission.viewpoints.size());
  if (progress != nullptr) progress->BeginStage("flying", total);

  // Fault injection (core/sim/faults.h). A fault that adds an obstacle copies the world it
  // changes; everything below looks at `active`.
  const std::vector<FaultSpec>& faults = options.faults;
  summary.faults_started.assign(faults.size(), false);
  summary.fault_details.assign(faults.size(), std::string());
  std::vector<bool> fault_ended(faults.size(), false);
  FaultedWorld faulted;
  faulted.active = &world;
  const World*& active = faulted.active;
  const Eigen::Vector3d& odometry_offset_W = faulted.odometry_offset_W;
  const auto log_fault = [&](double t, size_t i, const char* what) {
    if (log == nullptr) return;
    log->WriteRecord("fault", t,
                     {{"fault", FlightLogWriter::String(faults[i].text)},
                      {"what", FlightLogWriter::String(what)},
                      {"detail", FlightLogWriter::String(summary.fault_details[i])}});
  };
  // Whether a timed fault of `kind` is on at t.
  const auto on = [&](FaultKind kind, double t) {
    for (const FaultSpec& f : faults) {
      if (f.kind == kind && f.ActiveAt(t)) return true;
    }
    return false;
  };

  int64_t scan_index = 0;
  int64_t frame_index = 0;
  int reported = -1;
  int64_t tick = 0;
  double t_s = 0.0;
  monitor.Update(*active, t_s, vehicle.state().p_W);
  int flights = 1;
  Eigen::Vector3d previous_p_W = vehicle.state().p_W;
  const double first_t_s = vehicle.state().t_s;
  while (true) {
    const SimVehicleState truth = vehicle.state();
    for (size_t i = 0; i < faults.size(); ++i) {
      const FaultSpec& f = faults[i];
      if (!summary.faults_started[i] && t_s >= f.start_s - 1e-9) {
        summary.faults_started[i] = true;
        summary.fault_details[i] =
            StartFault(f, mission, truth, t_s, body_radius_m, executor_ptr.get(), &faulted);
        log_fault(t_s, i, "start");
      }
      if (f.duration_s > 0.0 && summary.faults_started[i] && !fault_ended[i] &&
          t_s >= f.start_s + f.duration_s - 1e-9) {
        fault_ended[i] = true;
        log_fault(t_s, i, "end");
      }
    }
    if (options.keep_states) record->states.push_back(truth);
    record->path_length_m += (truth.p_W - previous_p_W).norm();
    record->flight_time_s = truth.t_s - first_t_s;
    previous_p_W = truth.p_W;
    // Camera frames from the true pose, on the camera's own clock.
    while (static_cast<double>(frame_index) * frame_period_s <= t_s + 1e-9) {
      CameraFrame frame;
      frame.t_s = static_cast<double>(frame_index) * frame_period_s;
      frame.p_W = truth.p_W;
      frame.yaw_rad = truth.yaw_rad;
      record->frames.push_back(frame);
      ++frame_index;
    }
    if (executor_ptr->done() && flights < options.repeat && t_s <= max_time_s) {
      // The next flight of a soak: a new executor and onboard map, from where the vehicle is.
      ++summary.missions_done;
      executor_ptr->WriteSummaryToLog(t_s);
      if (log != nullptr) {
        log->WriteRecord("repeat", t_s,
                         {{"flight", FlightLogWriter::Integer(flights + 1)},
                          {"of", FlightLogWriter::Integer(options.repeat)}});
      }
      auto next =
          std::make_unique<MissionExecutor>(executor_options, flown, options.next_map(), log);
      if (!next->status().ok()) {
        summary.status = next->status();
        break;
      }
      executor_ptr = std::move(next);
      ++flights;
      reported = -1;
    }
    const bool finished =
        options.external != nullptr ? options.external->done() : executor_ptr->done();
    if (finished || t_s > max_time_s) break;
    // Polled once per simulated second: a Ctrl-C stops within a fraction of a second.
    constexpr int64_t kStopPollTicks = 50;
    if (progress != nullptr && tick % kStopPollTicks == 0 && progress->StopRequested()) {
      summary.interrupted = true;
      break;
    }

    const SimVehicleState odometry = vehicle.Odometry();
    VehicleState state;
    state.t_s = t_s;
    state.p_W = odometry.p_W + odometry_offset_W;
    state.v_W = odometry.v_W;
    state.yaw_rad = odometry.yaw_rad;
    if (on(FaultKind::kStateInvalid, t_s)) state.valid = false;
    ExecutorInputs inputs;
    inputs.state = &state;

    PointCloudInput cloud;
    DynamicObstacleInput obstacles;
    if (static_cast<double>(scan_index) * scan_period_s <= t_s + 1e-9) {
      ++scan_index;
      // The LiDAR and the detector sit at the vehicle's true pose.
      LidarScan scan = lidar.Scan(*active, truth.p_W, truth.yaw_rad, t_s);
      cloud.t_s = t_s;
      cloud.points_S = std::move(scan.points_S);
      // Scans are registered with the estimated pose (an odometry jump moves them too).
      cloud.T_WS = Eigen::Translation3d(odometry_offset_W) * scan.T_W_S;
      if (on(FaultKind::kLidarNan, t_s)) {
        for (Eigen::Vector3d& q : cloud.points_S) q.setConstant(std::nan(""));
      }
      if (on(FaultKind::kLidarZeroRange, t_s)) {
        for (Eigen::Vector3d& q : cloud.points_S) q.setZero();
      }
      if (on(FaultKind::kLidarWrongPose, t_s)) {
        cloud.T_WS = Eigen::Translation3d(1.0, 0.0, 0.0) * cloud.T_WS *
                     Eigen::AngleAxisd(kPi / 6.0, Eigen::Vector3d::UnitZ());
      }
      const bool dropout = on(FaultKind::kLidarDropout, t_s);
      if (!dropout) inputs.cloud = &cloud;
      ++summary.lidar_scans;
      obstacles.t_s = t_s;
      obstacles.tracks = perception.Perceive(*active, truth.p_W, t_s);
      summary.tracks_perceived += static_cast<int64_t>(obstacles.tracks.size());
      if (on(FaultKind::kTracksLost, t_s)) obstacles.tracks.clear();
      // The person tracks come from the LiDAR: none while it is silent.
      if (options.dynamic_avoidance && !dropout) {
        inputs.obstacles = &obstacles;
        ++summary.track_messages;
      }
    }

    const Clock::time_point step_start = Clock::now();
    FlightSetpoint sp;
    if (options.external != nullptr) {
      summary.external_status = options.external->Exchange(t_s, inputs, &sp);
      if (!summary.external_status.ok()) break;
    } else {
      sp = executor_ptr->Step(t_s, inputs);
    }
    record->planner_cycle_ms.push_back(1e3 * SecondsSince(step_start));

    VehicleSetpoint vs;
    // The autopilot's position loop runs on the same estimate as the executor.
    vs.p_W = sp.p_W - odometry_offset_W;
    vs.v_W = sp.v_W;
    vs.a_W = sp.a_W;
    vs.yaw_rad = sp.yaw_rad;
    vehicle.Step(vs, period_s);
    ++tick;
    t_s = static_cast<double>(tick) * period_s;
    monitor.Update(*active, t_s, vehicle.state().p_W);

    if (progress != nullptr) {
      const int index = executor_ptr->current_viewpoint_index();
      if (index != reported) {
        reported = index;
        progress->Update(std::min(index, total));  // Of the flight in progress.
      }
    }
  }
  summary.steps = tick;
  summary.sim_time_s = t_s;
  MissionExecutor& executor = *executor_ptr;
  if (options.external != nullptr) {
    // The executor ran elsewhere: its log has its summary. The viewpoints' outcomes are what
    // it reported on the way (its status lines), put in flight order by the local executor,
    // which was built to check the mission and never stepped.
    summary.mission_done = options.external->mission_completed();
    if (summary.mission_done) ++summary.missions_done;
    summary.executor.viewpoints = executor.viewpoint_records();
    std::map<int, ViewpointRecord> outcomes;
    for (const ViewpointRecord& r : options.external->viewpoint_outcomes()) {
      outcomes[r.id.value()] = r;
    }
    for (ViewpointRecord& r : summary.executor.viewpoints) {
      const auto it = outcomes.find(r.id.value());
      if (it == outcomes.end()) continue;
      r.outcome = it->second.outcome;
      r.reason = it->second.reason;
      // As the executor counts them: found blocked by an obstacle, whatever happened next (a
      // visit's reason is the blocking; a skip's starts with "blocked", but "blocked by
      // people" is giving way, not an obstacle). The other counts come from the records below.
      const bool captured = r.outcome != ViewpointOutcome::kSkipped;
      const bool skipped_blocked =
          StartsWith(r.reason, "blocked") && !StartsWith(r.reason, "blocked by people");
      if ((captured && !r.reason.empty()) || (!captured && skipped_blocked)) {
        ++summary.executor.viewpoints_blocked;
      }
    }
  } else {
    summary.mission_done = executor.done();
    if (executor.done()) ++summary.missions_done;
    executor.WriteSummaryToLog(t_s);
    summary.executor = executor.Summary();
  }

  record->collisions = monitor.events();
  record->min_clearance_m = monitor.min_clearance_m();
  record->min_clearance_by_kind = monitor.min_clearance_by_kind();
  record->timed_out = !summary.mission_done;
  record->give_ways = summary.executor.give_ways;
  record->give_way_s = summary.executor.give_way_s;
  for (const ViewpointRecord& r : summary.executor.viewpoints) {
    switch (r.outcome) {
      case ViewpointOutcome::kVisited:
      case ViewpointOutcome::kAdapted:
      case ViewpointOutcome::kRelocated:
        record->viewpoints_visited.push_back(r.id);
        if (!r.reason.empty()) record->viewpoints_blocked.push_back(r.id);
        break;
      case ViewpointOutcome::kSkipped:
        record->viewpoints_skipped.push_back(r.id);
        record->skipped.push_back({r.id, r.reason});
        if (StartsWith(r.reason, "blocked")) record->viewpoints_blocked.push_back(r.id);
        break;
      case ViewpointOutcome::kPending:
        break;
    }
  }
  record->wall_time_s = SecondsSince(wall_start);
  if (progress != nullptr) {
    progress->EndStage(
        std::string(summary.mission_done ? "mission done" : "stopped at the time limit") +
        " after " + std::to_string(static_cast<int>(std::lround(t_s))) + " s simulated, " +
        std::to_string(record->viewpoints_visited.size()) + "/" + std::to_string(total) +
        " viewpoints, " + std::to_string(record->collisions.size()) + " collisions");
  }
  return summary;
}

}  // namespace vantage
