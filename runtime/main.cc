// vantage-fly: the onboard runtime. Loads a mission and its reference OctoMap, and flies it
// with the mission executor against a vehicle adapter: the built-in --dry-run model (an ideal
// double integrator in simulated time) or a PX4 autopilot over MAVLink v2 (--connect URL), with
// LiDAR scans and tracks from the sensor channel (docs/onboard.md). Links neither PCL nor CGAL.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <utility>

#include <CLI/CLI.hpp>

#include "core/common/errors.h"
#include "core/common/help_text.h"
#include "core/common/interrupt.h"
#include "core/common/percentiles.h"
#include "core/flight/flight_log.h"
#include "core/flight/mission_executor.h"
#include "core/flight/occupancy_map.h"
#include "formats/atomic_file.h"
#include "formats/mission_check.h"
#include "formats/mission_json.h"
#include "formats/onboard_map.h"
#include "formats/tlog.h"
#include "runtime/dry_run_vehicle.h"
#include "runtime/link.h"
#include "runtime/mavlink_vehicle.h"
#include "runtime/sensor_channel_source.h"
#include "runtime/status_reporter.h"

namespace vantage {
namespace {

struct FlyArgs {
  std::string mission_file;
  std::string log_file;
  bool dry_run = false;
  double rate_hz = 50.0;
  double max_time_s = 0.0;
  bool quiet = false;
  bool no_return = false;
  bool people_trails = false;
  bool let_walkers_pass = false;
  // Solvers stop at their iteration limits, not their wall-clock caps (lockstep SITL tests).
  bool deterministic = false;
  // A real vehicle (issue 14).
  std::string connect;
  std::string sensors;
  std::string tlog_file;
  double max_start_distance_m = 1.0;
  double prearm_timeout_s = 30.0;
  double engage_timeout_s = 15.0;
};

// The sensor channel's default address: the MAVLink port plus 1000, listening (14540 gives
// 15540), so that `--connect URL` alone is enough.
std::string DefaultSensorsUrl(const LinkAddress& mavlink) {
  return "udpin://:" + std::to_string(DefaultSensorChannelPort(mavlink.port));
}

// Removes a temporary output file when it goes out of scope, unless kept: a refused mission,
// an error or an interrupt leaves no "<log>.tmp" behind.
class TempFileGuard {
 public:
  explicit TempFileGuard(std::string path) : path_(std::move(path)) {}
  ~TempFileGuard() {
    if (!kept_ && !path_.empty()) std::remove(path_.c_str());
  }
  TempFileGuard(const TempFileGuard&) = delete;
  TempFileGuard& operator=(const TempFileGuard&) = delete;
  void Keep() { kept_ = true; }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  bool kept_ = false;
};

// Closes a log written to its guard's temporary file and renames it into place.
void CommitLog(std::ofstream* stream, TempFileGuard* tmp, const std::string& file,
               const char* what) {
  stream->close();
  if (!*stream || std::rename(tmp->path().c_str(), file.c_str()) != 0) {
    throw InputError(file, std::string("writing the ") + what + " failed (disk full?)");
  }
  tmp->Keep();  // Renamed: nothing left to remove.
}

std::string FileNameOf(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

int Fly(const FlyArgs& args) {
  if (args.dry_run == !args.connect.empty()) {
    throw InputError("", args.dry_run ? "give either --dry-run or --connect, not both"
                                      : "say which vehicle to fly: --connect URL (a PX4 "
                                        "autopilot over MAVLink, e.g. udpin://:14540 for PX4 "
                                        "SITL) or --dry-run (the built-in ideal model)");
  }
  if (args.dry_run && (!args.sensors.empty() || !args.tlog_file.empty())) {
    throw InputError("", "--sensors and --tlog need --connect (the dry-run model has no link)");
  }
  if (!(std::isfinite(args.prearm_timeout_s) && args.prearm_timeout_s > 0.0 &&
        args.prearm_timeout_s <= 3600.0)) {
    throw InputError("", "--prearm-timeout-s must be a number of seconds in (0, 3600]");
  }
  if (!(std::isfinite(args.max_start_distance_m) && args.max_start_distance_m > 0.0)) {
    throw InputError("", "--max-start-distance-m must be a positive number of metres");
  }
  if (!(std::isfinite(args.rate_hz) && args.rate_hz >= 20.0 && args.rate_hz <= 200.0)) {
    throw InputError("", "--rate-hz must be between 20 and 200 (setpoints at 50-100 Hz)");
  }
  if (!(std::isfinite(args.max_time_s) && args.max_time_s >= 0.0)) {
    throw InputError("", "--max-time-s must be a number of seconds >= 0 (0 = from the mission)");
  }
  RefuseOutputOverInput(args.log_file, {args.mission_file}, "--log");
  RefuseMissingOutputFolder(args.log_file, "--log");
  RefuseOutputOverInput(args.tlog_file, {args.mission_file, args.log_file}, "--tlog");
  RefuseMissingOutputFolder(args.tlog_file, "--tlog");
  LinkAddress mavlink_address;
  LinkAddress sensors_address;
  if (!args.connect.empty()) {
    mavlink_address = ParseLinkUrl(args.connect, "--connect");
    sensors_address = ParseLinkUrl(
        args.sensors.empty() ? DefaultSensorsUrl(mavlink_address) : args.sensors, "--sensors");
    if (args.deterministic && mavlink_address.kind == LinkAddress::Kind::kSerial) {
      throw InputError("",
                       "--deterministic lifts the solvers' wall-clock caps, which a real "
                       "vehicle needs; it is for lockstep SITL over UDP (vantage sim --sitl), "
                       "not for a serial link");
    }
    if (sensors_address.kind != LinkAddress::Kind::kUdpIn) {
      throw InputError("",
                       "--sensors must be udpin://[HOST]:PORT (vantage-fly listens for the "
                       "sensor channel's datagrams)");
    }
  }
  const Mission mission =
      MissionFromJson(ReadFileToString(args.mission_file), FileNameOf(args.mission_file));
  RefuseInconsistentMission(mission, args.mission_file);
  if (mission.reference_octomap.has_value()) {
    const std::string reference =
        (std::filesystem::path(args.mission_file).parent_path() / mission.reference_octomap->file)
            .string();
    RefuseOutputOverInput(args.log_file, {reference}, "--log");
    RefuseOutputOverInput(args.tlog_file, {reference}, "--tlog");
  }
  std::unique_ptr<OccupancyMap> map = LoadOnboardMap(mission, args.mission_file);

  Mission flown = mission;
  if (args.no_return) flown.return_to_start = false;
  MissionExecutorOptions options;
  // Simulated time: the result must not depend on CPU speed. On a real vehicle the solvers'
  // wall-clock caps apply; --deterministic lifts them for a lockstep SITL pair, whose clock
  // waits for the setpoint, so that its flight repeats whatever the load.
  options.deterministic = args.dry_run || args.deterministic;
  options.give_way.trails = args.people_trails;
  options.give_way.guard_let_pass = args.let_walkers_pass;
  const Status valid = options.Validate();
  if (!valid.ok()) throw InputError("", "executor options: " + valid.message());

  // The log goes to "<file>.tmp" and is renamed at the end, so that it is never partial.
  std::ofstream log_stream;
  std::unique_ptr<FlightLogWriter> log;
  const std::string log_tmp = args.log_file + ".tmp";
  TempFileGuard log_tmp_guard(args.log_file.empty() ? std::string() : log_tmp);
  if (!args.log_file.empty()) {
    log_stream.open(log_tmp, std::ios::out | std::ios::trunc);
    if (!log_stream) {
      throw InputError(args.log_file,
                       "cannot write the flight log; check that the directory "
                       "exists and is writable");
    }
    log = std::make_unique<FlightLogWriter>(&log_stream);
    log->WriteHeader(
        {{"mission", FlightLogWriter::String(FileNameOf(args.mission_file))},
         {"reference_sha256", FlightLogWriter::String(mission.reference_octomap->sha256)},
         {"vehicle", FlightLogWriter::String(args.dry_run ? "dry-run" : "mavlink")},
         {"setpoint_rate_hz", FlightLogWriter::Number(args.rate_hz, 3)},
         {"camera_rate_hz", FlightLogWriter::Number(mission.camera.frame_rate_hz, 3)},
         {"viewpoints",
          FlightLogWriter::Integer(static_cast<int64_t>(mission.viewpoints.size()))}});
  }
  MissionExecutor executor(options, flown, std::move(map), log.get());
  if (!executor.status().ok()) {
    throw InputError(args.mission_file, "cannot fly this mission: " + executor.status().message());
  }
  // The vehicle: the dry-run model, or the MAVLink adapter with its telemetry log and sensor
  // channel.
  std::unique_ptr<DryRunVehicle> dry_run;
  std::unique_ptr<MavlinkVehicle> mavlink;
  std::unique_ptr<SensorChannelSource> sensors;
  SteadyLoopClock wall_clock;
  std::ofstream tlog_stream;
  std::unique_ptr<TlogWriter> tlog;
  const std::string tlog_tmp = args.tlog_file + ".tmp";
  TempFileGuard tlog_tmp_guard(args.tlog_file.empty() ? std::string() : tlog_tmp);
  VehicleInterface* vehicle = nullptr;
  if (args.dry_run) {
    dry_run = std::make_unique<DryRunVehicle>(DryRunVehicleOptions(), mission.start_p_W,
                                              mission.start_yaw_rad);
    vehicle = dry_run.get();
  } else {
    if (!args.tlog_file.empty()) {
      tlog_stream.open(tlog_tmp, std::ios::out | std::ios::trunc | std::ios::binary);
      if (!tlog_stream) {
        throw InputError(args.tlog_file,
                         "cannot write the telemetry log; check that the "
                         "directory exists and is writable");
      }
      tlog = std::make_unique<TlogWriter>(&tlog_stream);
    }
    sensors = std::make_unique<SensorChannelSource>(OpenLink(sensors_address, "--sensors"));
    MavlinkVehicleOptions mavlink_options;
    if (args.deterministic) {
      // Lockstep SITL: the clock starts at the simulator's first stamp, and a tick that
      // computes long (the solvers have no caps now) does not hand the clock to the wall.
      mavlink_options.clock_starts_at_first_stamp = true;
      mavlink_options.clock_fallback_s = 10.0;
    }
    const Status valid_link = mavlink_options.Validate();
    if (!valid_link.ok()) throw InputError("", valid_link.message());
    mavlink =
        std::make_unique<MavlinkVehicle>(mavlink_options, OpenLink(mavlink_address, "--connect"),
                                         &wall_clock, sensors.get(), tlog.get());
    vehicle = mavlink.get();
  }

  const double period = 1.0 / args.rate_hz;
  const double max_time = args.max_time_s > 0.0
                              ? args.max_time_s
                              : 120.0 + 4.0 * mission.stats.flight_time_s +
                                    10.0 * static_cast<double>(mission.viewpoints.size());
  const int total = static_cast<int>(mission.viewpoints.size());
  if (!args.quiet) {
    std::printf("vantage-fly: %s, %d viewpoints, %s, setpoints at %.0f Hz\n",
                FileNameOf(args.mission_file).c_str(), total,
                args.dry_run ? "dry-run vehicle" : ("MAVLink " + args.connect).c_str(),
                args.rate_hz);
  }
  double t = 0.0;
  int64_t tick = 0;
  std::string engage_failure;
  if (mavlink) {
    // Before arming: stream a hold setpoint where the vehicle is until its estimate and the
    // LiDAR arrive, check the start, then hand-shake into OFFBOARD and arm.
    const auto hold_tick = [&]() -> Status {
      VehicleState state;
      if (mavlink->ReadState(&state)) {
        PointCloudInput cloud;
        mavlink->PollPointCloud(&cloud);
        FlightSetpoint hold;
        hold.t_s = t;
        hold.p_W = state.p_W;
        hold.yaw_rad = state.yaw_rad;
        mavlink->SendSetpoint(hold);
      }
      ++tick;
      t = tick * period;
      return mavlink->WaitForTick(t);
    };
    Status link_status;
    if (args.deterministic) {
      // The ticks are paced by the wall clock until the first stamp, and then start again
      // from 0 on the autopilot's clock, whenever vantage-fly came up.
      while (link_status.ok() && !mavlink->HasClock() && t < args.prearm_timeout_s &&
             !InterruptRequested()) {
        ++tick;
        t = tick * period;
        link_status = mavlink->WaitForTick(t);
      }
      if (mavlink->HasClock()) {
        tick = 0;
        t = 0.0;
      }
    }
    while (link_status.ok() && t < args.prearm_timeout_s && !InterruptRequested() &&
           !(mavlink->HasState() && mavlink->LidarArriving(1.0) &&
             mavlink->offboard_state() == OffboardState::kStreaming)) {
      link_status = hold_tick();
    }
    if (InterruptRequested()) return 128 + InterruptSignal();
    if (!link_status.ok())
      throw InputError("", "--connect " + args.connect + ": " + link_status.message());
    if (mavlink->offboard_state() == OffboardState::kWaitingForAutopilot) {
      throw InputError("", "--connect " + args.connect + ": no autopilot heartbeat in " +
                               std::to_string(static_cast<int>(args.prearm_timeout_s)) +
                               " s; check the URL and that the autopilot sends MAVLink there");
    }
    if (!mavlink->HasState()) {
      throw InputError("", "--connect " + args.connect +
                               ": the autopilot sends no position estimate (LOCAL_POSITION_NED "
                               "or ODOMETRY); check its estimator (EKF2) and its MAVLink "
                               "stream");
    }
    if (!mavlink->LidarArriving(1.0)) {
      throw InputError(
          "", "--sensors " +
                  (args.sensors.empty() ? DefaultSensorsUrl(mavlink_address) : args.sensors) +
                  ": no LiDAR scan arrived; start the LiDAR driver or bridge that "
                  "feeds the sensor channel (docs/onboard.md)");
    }
    VehicleState state;
    mavlink->ReadState(&state);
    const double off_m = (state.p_W - mission.start_p_W).head<2>().norm();
    if (off_m > args.max_start_distance_m) {
      char text[256];
      std::snprintf(text, sizeof(text),
                    "the vehicle is %.2f m (horizontally) from the mission's start (%.2f, %.2f); "
                    "place it there, or raise --max-start-distance-m (now %.2f m)",
                    off_m, mission.start_p_W.x(), mission.start_p_W.y(), args.max_start_distance_m);
      throw InputError(args.mission_file, text);
    }
    mavlink->BeginEngage();
    const double engage_start = t;
    while (link_status.ok() && !mavlink->engaged() && t - engage_start < args.engage_timeout_s &&
           !InterruptRequested()) {
      link_status = hold_tick();
    }
    if (InterruptRequested() || !mavlink->engaged()) {
      // Nothing flew; the logs are kept (the .tlog shows what the autopilot answered).
      engage_failure = InterruptRequested() ? std::string("interrupted")
                       : !link_status.ok()  ? link_status.message()
                                            : std::string("timed out");
      mavlink->HandBack(1.0);
    } else if (!args.quiet) {
      std::printf("  t = %7.1f s  armed in OFFBOARD\n", t);
    }
  }
  const double flight_start = t;
  // The viewpoints' outcomes, as they become known, for the ground station.
  std::unique_ptr<StatusReporter> status;
  if (mavlink) {
    status =
        std::make_unique<StatusReporter>([&mavlink](uint8_t severity, const std::string& line) {
          mavlink->QueueStatusText(severity, line);
        });
  }
  int reported = 0;
  ExecutorPhase last_phase = ExecutorPhase::kIdle;
  Status link;
  bool interrupted = false;
  while (engage_failure.empty() && !executor.done() && t - flight_start <= max_time) {
    if (InterruptRequested()) {
      // The dry-run vehicle just stops; a real vehicle is handed back to the autopilot (it
      // holds in Position mode) after the loop.
      interrupted = true;
      break;
    }
    VehicleState state;
    ExecutorInputs inputs;
    if (vehicle->ReadState(&state)) inputs.state = &state;
    PointCloudInput cloud;
    if (vehicle->PollPointCloud(&cloud)) inputs.cloud = &cloud;
    DynamicObstacleInput obstacles;
    if (vehicle->PollObstacles(&obstacles)) inputs.obstacles = &obstacles;
    vehicle->SendSetpoint(executor.Step(t, inputs));
    if (status) status->Update(executor.viewpoint_records());
    if (!args.quiet) {
      const int index = executor.current_viewpoint_index();
      if (index != reported && index <= total) {
        reported = index;
        std::printf("  t = %7.1f s  viewpoint %d/%d done\n", t, index, total);
      }
      if (executor.phase() != last_phase &&
          (executor.phase() == ExecutorPhase::kReturnHome ||
           executor.phase() == ExecutorPhase::kLand || executor.phase() == ExecutorPhase::kDone)) {
        std::printf("  t = %7.1f s  %s\n", t, ExecutorPhaseName(executor.phase()));
      }
      last_phase = executor.phase();
    }
    ++tick;
    t = tick * period;
    link = vehicle->WaitForTick(t);
    if (!link.ok()) break;
  }
  if (!engage_failure.empty()) {
    // Handed back above; fall through to keep the logs.
  } else if (mavlink) {
    status->Update(executor.viewpoint_records());
    status->Finish(executor.Summary(), executor.done());
    mavlink->FlushStatusTexts();
    if (interrupted) {
      const Status handed = mavlink->HandBack(2.0);
      std::fprintf(stderr, "vantage-fly: interrupted (signal %d) at t = %.1f s: %s\n",
                   InterruptSignal(), t,
                   handed.ok() ? "control handed back to the autopilot (Position mode)"
                               : ("handing back failed: " + handed.message()).c_str());
    } else if (executor.done()) {
      mavlink->CommandLand();  // The executor's landing ends above the floor; PX4 finishes it.
    } else if (link.ok()) {
      mavlink->HandBack(2.0);  // Time limit: the autopilot holds.
    }
  } else if (interrupted) {
    std::fprintf(stderr,
                 "vantage-fly: interrupted (signal %d) at t = %.1f s; no flight log written\n",
                 InterruptSignal(), t);
    return 128 + InterruptSignal();
  }
  executor.WriteSummaryToLog(t);
  const MissionExecutorSummary s = executor.Summary();
  if (log) CommitLog(&log_stream, &log_tmp_guard, args.log_file, "flight log");
  // A real flight's record is kept even when it was interrupted: it is complete up to there.
  if (tlog) CommitLog(&tlog_stream, &tlog_tmp_guard, args.tlog_file, "telemetry log");
  if (!engage_failure.empty()) {
    std::fprintf(stderr, "vantage-fly: could not engage OFFBOARD: %s\n", engage_failure.c_str());
    return InterruptRequested() ? 128 + InterruptSignal() : 1;
  }
  if (interrupted) return 128 + InterruptSignal();
  const bool finished = executor.done();
  if (!args.quiet) {
    std::printf(
        "vantage-fly: %s after %.1f s: %d/%d viewpoints visited (%d blocked, %d adapted, "
        "%d relocated, %d skipped), %d replans, %d plan failures, %d fallbacks, "
        "%d MPC fallbacks, path %.1f m, min clearance %.2f m\n",
        finished ? "mission done" : "stopped (time limit)", s.flight_time_s, s.viewpoints_visited,
        s.viewpoints_total, s.viewpoints_blocked, s.viewpoints_adapted, s.viewpoints_relocated,
        s.viewpoints_skipped, s.replans, s.plan_failures, s.fallbacks, s.mpc_fallbacks,
        s.path_length_m, s.min_clearance_m);
    std::printf(
        "  timings (ms, median/p99): mpc %.2f/%.2f (%d), bspline %.2f/%.2f (%d), view angle "
        "%.2f/%.2f (%d)\n",
        s.mpc_ms.median_ms, s.mpc_ms.p99_ms, s.mpc_ms.count, s.bspline_ms.median_ms,
        s.bspline_ms.p99_ms, s.bspline_ms.count, s.view_angle_ms.median_ms, s.view_angle_ms.p99_ms,
        s.view_angle_ms.count);
    for (const ViewpointRecord& r : s.viewpoints) {
      if (r.outcome == ViewpointOutcome::kSkipped) {
        std::printf("  viewpoint %d skipped: %s\n", r.id.value(), r.reason.c_str());
      }
    }
    if (mavlink && !mavlink->scan_to_setpoint_ms().empty()) {
      const std::vector<double>& ms = mavlink->scan_to_setpoint_ms();
      const std::vector<double> q = NearestRankPercentiles(ms, {0.5, 0.99, 1.0});
      std::printf("  scan to setpoint (ms, wall): median %.2f, p99 %.2f, max %.2f over %zu scans\n",
                  q[0], q[1], q[2], ms.size());
    }
    if (!args.log_file.empty()) std::printf("  flight log: %s\n", args.log_file.c_str());
  }
  if (!link.ok()) {
    std::fprintf(stderr, "vantage-fly: vehicle link lost: %s\n", link.message().c_str());
    return 1;
  }
  return finished ? 0 : 1;
}

}  // namespace
}  // namespace vantage

int main(int argc, char** argv) {
  CLI::App app{"vantage-fly: fly an inspection mission with the onboard local planner"};
  vantage::FlyArgs args;
  app.add_option("mission", args.mission_file, "Mission file written by 'vantage plan'")
      ->required();
  app.add_option("--log", args.log_file, "Write the flight log (JSON lines) to this file");
  app.add_flag("--dry-run", args.dry_run,
               "Fly on the built-in ideal double-integrator vehicle in simulated time");
  app.add_option("--connect", args.connect,
                 "Fly a PX4 autopilot over MAVLink v2: udp://HOST:PORT, udpin://:PORT (PX4 "
                 "SITL: udpin://:14540) or serial:///dev/ttyX:BAUD");
  app.add_option("--sensors", args.sensors,
                 "Listen for the sensor channel (LiDAR scans, tracks) here (default "
                 "udpin://:<MAVLink port + 1000>)");
  app.add_option("--tlog", args.tlog_file,
                 "Write every MAVLink frame sent and received to this .tlog file");
  // Defaults in the help come from a default-constructed FlyArgs, so they cannot drift.
  const vantage::FlyArgs d;
  app.add_option("--max-start-distance-m", args.max_start_distance_m,
                 vantage::WithDefault("Refuse to arm when the vehicle is farther than this from "
                                      "the mission's start, metres",
                                      d.max_start_distance_m));
  app.add_option("--prearm-timeout-s", args.prearm_timeout_s,
                 vantage::WithDefault("Wait this long for the autopilot, its estimate and the "
                                      "LiDAR before refusing, seconds",
                                      d.prearm_timeout_s));
  app.add_option("--rate-hz", args.rate_hz, vantage::WithDefault("Setpoint rate, Hz", d.rate_hz));
  app.add_option("--max-time-s", args.max_time_s,
                 "Stop after this much flight time, seconds (default from the mission)");
  app.add_flag("--no-return", args.no_return, "Land after the last viewpoint instead of returning");
  app.add_flag("--people-trails", args.people_trails,
               "Keep hover spots and refuges off the recent trails of people about (opt-in; "
               "docs/flight-control.md, \"Trails\")");
  app.add_flag("--let-walkers-pass", args.let_walkers_pass,
               "Pressed against a wall beside a walker's path, let them by at "
               "give_way.guard_pass_clearance_m instead of backing away ahead of them (opt-in; "
               "docs/flight-control.md, \"Letting a walker by\")");
  app.add_flag("--deterministic", args.deterministic,
               "Let the solvers run to their iteration limits instead of their wall-clock caps, "
               "so that a lockstep SITL flight (vantage sim --sitl) repeats exactly whatever "
               "the CPU load; for tests, never on a vehicle (implied by --dry-run)");
  app.add_flag("--quiet", args.quiet, "Print nothing but errors");
  app.set_version_flag("--version", std::string("vantage-fly ") + VANTAGE_VERSION);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "vantage-fly: error: %s\nRun 'vantage-fly --help'.\n", e.what());
    return 2;
  }
  vantage::InstallInterruptHandlers();
  try {
    return vantage::Fly(args);
  } catch (const vantage::InputError& e) {
    if (e.file().empty()) {
      std::fprintf(stderr, "vantage-fly: error: %s\n", e.what());
    } else {
      std::fprintf(stderr, "vantage-fly: error: %s: %s\n", e.file().c_str(), e.what());
    }
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vantage-fly: internal error: %s\n", e.what());
    return 3;
  }
}
