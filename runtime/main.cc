// vantage-fly: the onboard runtime. Loads a mission and its reference OctoMap, and flies it
// with the mission executor against a vehicle adapter. Only the built-in --dry-run adapter (an
// ideal double integrator in simulated time) exists so far; a MAVLink adapter implements the
// same VehicleInterface. Links neither PCL nor CGAL.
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
#include "core/common/interrupt.h"
#include "core/flight/flight_log.h"
#include "core/flight/mission_executor.h"
#include "core/flight/occupancy_map.h"
#include "formats/atomic_file.h"
#include "formats/mission_check.h"
#include "formats/mission_json.h"
#include "formats/onboard_map.h"
#include "runtime/dry_run_vehicle.h"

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
};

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

 private:
  std::string path_;
  bool kept_ = false;
};

std::string FileNameOf(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

int Fly(const FlyArgs& args) {
  if (!args.dry_run) {
    throw InputError("",
                     "no vehicle adapter is available yet (the MAVLink adapter is a later "
                     "issue); pass --dry-run to fly the mission on the built-in ideal model");
  }
  if (!(std::isfinite(args.rate_hz) && args.rate_hz >= 20.0 && args.rate_hz <= 200.0)) {
    throw InputError("", "--rate-hz must be between 20 and 200 (setpoints at 50-100 Hz)");
  }
  if (!(std::isfinite(args.max_time_s) && args.max_time_s >= 0.0)) {
    throw InputError("", "--max-time-s must be a number of seconds >= 0 (0 = from the mission)");
  }
  RefuseOutputOverInput(args.log_file, {args.mission_file}, "--log");
  RefuseMissingOutputFolder(args.log_file, "--log");
  const Mission mission =
      MissionFromJson(ReadFileToString(args.mission_file), FileNameOf(args.mission_file));
  RefuseInconsistentMission(mission, args.mission_file);
  if (mission.reference_octomap.has_value()) {
    const std::string reference =
        (std::filesystem::path(args.mission_file).parent_path() / mission.reference_octomap->file)
            .string();
    RefuseOutputOverInput(args.log_file, {reference}, "--log");
  }
  std::unique_ptr<OccupancyMap> map = LoadOnboardMap(mission, args.mission_file);

  Mission flown = mission;
  if (args.no_return) flown.return_to_start = false;
  MissionExecutorOptions options;
  options.deterministic = true;  // Simulated time: the result must not depend on CPU speed.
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
         {"vehicle", FlightLogWriter::String("dry-run")},
         {"setpoint_rate_hz", FlightLogWriter::Number(args.rate_hz, 3)},
         {"camera_rate_hz", FlightLogWriter::Number(mission.camera.frame_rate_hz, 3)},
         {"viewpoints",
          FlightLogWriter::Integer(static_cast<int64_t>(mission.viewpoints.size()))}});
  }
  MissionExecutor executor(options, flown, std::move(map), log.get());
  if (!executor.status().ok()) {
    throw InputError(args.mission_file, "cannot fly this mission: " + executor.status().message());
  }
  DryRunVehicle vehicle(DryRunVehicleOptions(), mission.start_p_W, mission.start_yaw_rad);

  const double period = 1.0 / args.rate_hz;
  const double max_time = args.max_time_s > 0.0
                              ? args.max_time_s
                              : 120.0 + 4.0 * mission.stats.flight_time_s +
                                    10.0 * static_cast<double>(mission.viewpoints.size());
  const int total = static_cast<int>(mission.viewpoints.size());
  if (!args.quiet) {
    std::printf("vantage-fly: %s, %d viewpoints, dry-run vehicle, setpoints at %.0f Hz\n",
                FileNameOf(args.mission_file).c_str(), total, args.rate_hz);
  }
  int reported = 0;
  ExecutorPhase last_phase = ExecutorPhase::kIdle;
  double t = 0.0;
  int64_t tick = 0;
  Status link;
  bool interrupted = false;
  while (!executor.done() && t <= max_time) {
    if (InterruptRequested()) {
      // The dry-run vehicle just stops; a real vehicle adapter will hand over to the
      // autopilot's own hold or land here (issue 14).
      interrupted = true;
      break;
    }
    VehicleState state;
    ExecutorInputs inputs;
    if (vehicle.ReadState(&state)) inputs.state = &state;
    PointCloudInput cloud;
    if (vehicle.PollPointCloud(&cloud)) inputs.cloud = &cloud;
    DynamicObstacleInput obstacles;
    if (vehicle.PollObstacles(&obstacles)) inputs.obstacles = &obstacles;
    vehicle.SendSetpoint(executor.Step(t, inputs));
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
    link = vehicle.WaitForTick(t);
    if (!link.ok()) break;
  }
  if (interrupted) {
    std::fprintf(stderr,
                 "vantage-fly: interrupted (signal %d) at t = %.1f s; no flight log written\n",
                 InterruptSignal(), t);
    return 128 + InterruptSignal();
  }
  executor.WriteSummaryToLog(t);
  const MissionExecutorSummary s = executor.Summary();
  if (log) {
    log_stream.close();
    if (!log_stream || std::rename(log_tmp.c_str(), args.log_file.c_str()) != 0) {
      throw InputError(args.log_file, "writing the flight log failed (disk full?)");
    }
    log_tmp_guard.Keep();  // Renamed: nothing left to remove.
  }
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
  app.add_option("--rate-hz", args.rate_hz, "Setpoint rate, Hz (default 50)");
  app.add_option("--max-time-s", args.max_time_s,
                 "Stop after this much flight time, seconds (default from the mission)");
  app.add_flag("--no-return", args.no_return, "Land after the last viewpoint instead of returning");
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
