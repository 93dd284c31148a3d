// `vantage sim MISSION --scenario FILE -o DIR`: flies a mission with the onboard flight stack in
// a simulated, partly unknown world and reports coverage, safety and timing (issue 5).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <future>
#include <memory>
#include <optional>
#include <string>
#include <system_error>
#include <vector>

#include <unistd.h>

#include "cli/commands.h"
#include "cli/sitl_autopilot.h"
#include "cli/terminal_progress.h"
#include "core/common/errors.h"
#include "core/common/interrupt.h"
#include "core/flight/flight_log.h"
#include "core/flight/mpc_controller.h"
#include "core/flight/occupancy_map.h"
#include "core/render/render.h"
#include "core/sim/coverage.h"
#include "core/sim/faults.h"
#include "core/sim/report.h"
#include "core/sim/simulator.h"
#include "core/sim/world.h"
#include "formats/atomic_file.h"
#include "formats/map_reader.h"
#include "formats/mission_check.h"
#include "formats/mission_json.h"
#include "formats/onboard_map.h"
#include "formats/options_json.h"
#include "formats/picture_files.h"
#include "formats/scenario_json.h"
#include "formats/sha256.h"

#ifndef VANTAGE_VERSION
#define VANTAGE_VERSION "unknown"
#endif

namespace vantage {
namespace {

namespace fs = std::filesystem;

// Start positions of the scenario and the mission further apart than this get a warning [m].
constexpr double kStartMismatchWarnM = 0.5;

struct SimArgs {
  std::string mission_path;
  std::string scenario_path;
  std::string output_dir;
  std::optional<uint64_t> seed;
  bool no_view_adapt = false;
  bool people_trails = false;
  bool let_walkers_pass = false;
  std::string mpc_solver;
  bool no_dynamic_avoidance = false;
  double max_time_s = 0.0;
  std::vector<std::string> faults;
  int repeat = 1;
  bool quiet = false;
  std::string sitl;  // HOST:PORT: play the autopilot for vantage-fly (docs/onboard.md).
  bool realtime = false;
};

// Removes the staging directory unless Release() was called.
class StagingDir {
 public:
  explicit StagingDir(fs::path path) : path_(std::move(path)) {}
  ~StagingDir() {
    if (!released_) {
      std::error_code ec;
      fs::remove_all(path_, ec);
    }
  }
  StagingDir(const StagingDir&) = delete;
  StagingDir& operator=(const StagingDir&) = delete;
  const fs::path& path() const { return path_; }
  void Release() { released_ = true; }

 private:
  fs::path path_;
  bool released_ = false;
};

// The output directory must be new, empty, or an earlier `vantage sim` output (which is
// replaced); anything else is refused so that no user file is deleted.
void CheckOutputDir(const fs::path& dir) {
  std::error_code ec;
  if (!fs::exists(dir, ec)) {
    const fs::path parent = dir.has_parent_path() ? dir.parent_path() : fs::path(".");
    if (!fs::is_directory(parent, ec)) {
      throw InputError(dir.string(), "the parent folder " + parent.string() +
                                         " does not exist; create it or choose another -o");
    }
    return;
  }
  if (!fs::is_directory(dir, ec)) {
    throw InputError(dir.string(), "exists and is not a folder; choose another -o");
  }
  if (fs::is_empty(dir, ec)) return;
  if (!fs::exists(dir / "report.json", ec)) {
    throw InputError(dir.string(),
                     "exists and is not an earlier 'vantage sim' output (no report.json); "
                     "choose another -o or remove it");
  }
}

std::string Fmt(const char* format, double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), format, value);
  return buffer;
}

int RunSim(const SimArgs& args) {
  TerminalProgress progress(args.quiet);
  if (!(std::isfinite(args.max_time_s) && args.max_time_s >= 0.0)) {
    throw InputError("", "--max-time must be a number of seconds >= 0 (0 = from the mission)");
  }
  const fs::path out_dir = fs::path(args.output_dir).lexically_normal();
  if (out_dir.empty() || out_dir.filename().empty() || out_dir.filename() == "." ||
      out_dir.filename() == "..") {
    throw InputError(args.output_dir, "-o must name a folder to create, e.g. -o runs/office");
  }
  CheckOutputDir(out_dir);
  if (args.realtime && args.sitl.empty()) {
    throw InputError("",
                     "--realtime paces a --sitl run; without --sitl the simulation has no "
                     "partner to pace for");
  }
  std::optional<SitlOptions> sitl_options;
  if (!args.sitl.empty()) {
    sitl_options = ParseSitlAddress(args.sitl);
    sitl_options->realtime = args.realtime;
    if (args.repeat != 1) throw InputError("", "--repeat cannot be combined with --sitl");
  }
  std::vector<FaultSpec> faults;
  for (const std::string& text : args.faults) {
    FaultSpec f;
    if (Status s = ParseFaultSpec(text, &f); !s.ok()) throw InputError("", s.message());
    faults.push_back(f);
  }

  progress.BeginStage("reading " + args.mission_path, 0);
  const Mission mission = MissionFromJson(ReadFileToString(args.mission_path),
                                          fs::path(args.mission_path).filename().string());
  RefuseInconsistentMission(mission, args.mission_path);
  ScenarioCheckOptions check;
  check.drone_radius_m = mission.limits.drone_radius_m;
  const Scenario scenario = ReadScenario(args.scenario_path, check);
  // The output replaces the whole folder: it must hold none of the inputs.
  RefuseOutputDirHoldingInput(
      out_dir.string(), {args.mission_path, args.scenario_path, scenario.reference_map_path}, "-o");
  const std::string map_sha = Sha256OfFile(scenario.reference_map_path);
  if (map_sha != mission.provenance.input_sha256) {
    throw InputError(args.scenario_path,
                     "its reference map " + scenario.reference_map_path + " (SHA-256 " + map_sha +
                         ") is not the map the mission was planned on (" +
                         mission.provenance.input_file + ", SHA-256 " +
                         mission.provenance.input_sha256 +
                         "); plan the mission on this scenario's map or use the matching "
                         "scenario");
  }
  std::unique_ptr<OccupancyMap> onboard_map = LoadOnboardMap(mission, args.mission_path);
  const SurfaceMap surface = ReadSurfaceMap(scenario.reference_map_path);
  for (const std::string& w : surface.warnings) {
    progress.Warn(scenario.reference_map_path + ": " + w);
  }
  World world;
  if (Status s = World::Build(WorldFromMap(surface, scenario), &world); !s.ok()) {
    throw InputError(args.scenario_path, "cannot build the simulated world: " + s.message());
  }
  progress.EndStage(std::to_string(mission.viewpoints.size()) + " viewpoints, " +
                    std::to_string(world.triangles().size()) + " triangles, " +
                    std::to_string(world.static_boxes().size()) + " static and " +
                    std::to_string(world.moving_boxes().size()) + " moving obstacles");
  if ((scenario.start_W - mission.start_p_W).norm() > kStartMismatchWarnM) {
    progress.Warn("the scenario starts " +
                  Fmt("%.2f m", (scenario.start_W - mission.start_p_W).norm()) +
                  " from the mission's start; the executor first flies to the mission start");
  }

  SimulatorOptions options;
  options.seed = args.seed ? *args.seed : scenario.seed;
  options.lidar = scenario.lidar;
  options.perception = scenario.perception;
  options.vehicle = scenario.vehicle;
  options.view_angle_adaptation = !args.no_view_adapt;
  options.executor.give_way.trails = args.people_trails;
  options.executor.give_way.guard_let_pass = args.let_walkers_pass;
  if (!args.mpc_solver.empty() && !ParseMpcSolver(args.mpc_solver, &options.executor.mpc.solver)) {
    throw InputError("", "--mpc-solver must be ceres | structured");
  }
  options.dynamic_avoidance = !args.no_dynamic_avoidance;
  options.max_time_s = args.max_time_s;
  options.faults = faults;
  options.repeat = args.repeat;
  if (args.repeat > 1) {
    // A soak: the states of hours of flight are not kept (flight time and path length are).
    options.keep_states = false;
    options.next_map = [&mission, &args] { return LoadOnboardMap(mission, args.mission_path); };
  }
  std::unique_ptr<SitlAutopilot> sitl;
  if (sitl_options.has_value()) {
    sitl = std::make_unique<SitlAutopilot>(*sitl_options);
    options.external = sitl.get();
  }
  if (Status s = options.Validate(); !s.ok()) {
    throw InputError(args.scenario_path, "invalid simulator settings: " + s.message());
  }
  if (sitl) {
    // Always printed, also with -q: the other half of the pair has to be started by hand.
    std::fprintf(stderr,
                 "sim: playing the autopilot on %s:%d (sensor channel to port %d, %s); "
                 "start: vantage-fly %s --connect udp://%s:%d\n",
                 sitl_options->host.c_str(), sitl->port(), sitl->sensor_port(),
                 args.realtime ? "real time" : "lockstep", args.mission_path.c_str(),
                 sitl_options->host.c_str(), sitl->port());
  }

  // Everything is written into a staging folder beside DIR, renamed to DIR at the end.
  const fs::path parent = out_dir.has_parent_path() ? out_dir.parent_path() : fs::path(".");
  StagingDir staging(parent / ("." + out_dir.filename().string() + ".tmp-" +
                               std::to_string(static_cast<long>(::getpid()))));
  {
    std::error_code ec;
    fs::remove_all(staging.path(), ec);
    if (!fs::create_directory(staging.path(), ec)) {
      throw InputError(out_dir.string(), "cannot create a folder beside it (" + ec.message() +
                                             "); check that " + parent.string() + " is writable");
    }
  }
  const fs::path log_path = staging.path() / "flight_log.jsonl";
  std::ofstream log_stream(log_path, std::ios::out | std::ios::trunc);
  if (!log_stream) {
    throw InputError(out_dir.string(),
                     "cannot write the flight log; check that " + parent.string() + " is writable");
  }
  FlightLogWriter log(&log_stream);
  log.WriteHeader(
      {{"mission", FlightLogWriter::String(fs::path(args.mission_path).filename().string())},
       {"scenario", FlightLogWriter::String(scenario.name)},
       {"reference_sha256", FlightLogWriter::String(mission.reference_octomap->sha256)},
       {"vehicle", FlightLogWriter::String(sitl ? "sim-sitl" : "sim")},
       {"seed", FlightLogWriter::Integer(static_cast<int64_t>(options.seed))},
       {"setpoint_rate_hz", FlightLogWriter::Number(options.setpoint_rate_hz, 3)},
       {"camera_rate_hz", FlightLogWriter::Number(mission.camera.frame_rate_hz, 3)},
       {"view_angle_adaptation", options.view_angle_adaptation ? "true" : "false"},
       {"dynamic_avoidance", options.dynamic_avoidance ? "true" : "false"},
       {"viewpoints", FlightLogWriter::Integer(static_cast<int64_t>(mission.viewpoints.size()))}});

  CoverageOptions coverage_options;
  coverage_options.body_radius_m = mission.limits.drone_radius_m;
  // Only the surface type the mission was planned for counts (issue 5: "on the surfaces the
  // mission targets"); the options echo says which.
  if (!mission.planner_options_json.empty()) {
    PlannerOptions planned;
    ApplyPlannerOptionsJson(mission.planner_options_json, args.mission_path, &planned);
    if (planned.targets == TargetSurfaces::kVertical) {
      coverage_options.max_abs_normal_z = std::sin(planned.vertical_tolerance_rad);
    }
  }
  // Which samples are targets depends only on the reference world, the start and the camera,
  // not on the flight: it is found on another thread while the flight runs (the future's
  // destructor waits for it if the flight throws).
  auto targets_future = std::async(std::launch::async, [&] {
    std::vector<CoverageSample> found_samples =
        SampleReferenceSurface(world, coverage_options.sample_spacing_m);
    CoverageTargets found = FindCoverageTargets(world, found_samples, scenario.start_W,
                                                mission.camera, coverage_options);
    return std::make_pair(std::move(found_samples), std::move(found));
  });

  SimRecord record;
  const SimulationSummary sim = RunSimulation(
      world, mission, scenario.start_W, std::move(onboard_map), options, &log, &progress, &record);
  if (!sim.status.ok()) {
    throw InputError(args.mission_path, "cannot fly this mission: " + sim.status.message());
  }
  if (sim.interrupted) throw Interrupted();  // The staging folder goes with `staging`.
  if (sitl && !sim.external_status.ok()) {
    progress.Warn("the SITL flight stopped: " + sim.external_status.message());
  }

  log_stream.close();
  if (!log_stream) throw InputError(out_dir.string(), "writing the flight log failed (disk full?)");
  if (!sim.mission_done) {
    progress.Warn("the flight was stopped at the time limit (" + Fmt("%.0f s", sim.sim_time_s) +
                  ") before the mission finished; raise --max-time to fly all of it");
  }

  progress.BeginStage("coverage", 0);
  auto [samples, targets] = targets_future.get();
  const CoverageResult coverage =
      EvaluateCoverage(world, samples, targets, record.frames, mission.camera, coverage_options);
  progress.EndStage(Fmt("%.4f", coverage.coverage) + " of " +
                    std::to_string(coverage.target_samples - coverage.excluded_samples) +
                    " target samples (" + std::to_string(coverage.excluded_samples) + " excluded)");
  if (!targets.start_free) {
    progress.Warn("the start is not in free space of the reference world; no sample is a target");
  }

  progress.BeginStage("writing " + out_dir.string(), 0);
  const SimReport report = [&] {
    SimReport r = MakeSimReport(record, coverage);
    // The executor's count includes viewpoints found blocked whatever happened to them next.
    r.viewpoints_blocked = sim.executor.viewpoints_blocked;
    return r;
  }();
  SimRunInfo info;
  info.mission_file = fs::path(args.mission_path).filename().string();
  info.scenario_name = scenario.name;
  info.seed = options.seed;
  info.tool_version = std::string("vantage ") + VANTAGE_VERSION;
  for (size_t i = 0; i < faults.size(); ++i) {
    info.faults.push_back({faults[i].text, sim.faults_started[i], sim.fault_details[i]});
  }
  WriteSimReportJson((staging.path() / "report.json").string(), report, info);
  WriteTrajectoryCsv((staging.path() / "trajectory.csv").string(), record.frames);

  RenderScene scene;
  scene.title =
      scenario.name + " - " + info.mission_file + Fmt(" - coverage %.3f", report.coverage);
  scene.map_vertices_W = world.vertices_W();
  scene.map_triangles = world.triangles();
  scene.static_boxes = world.static_boxes();
  scene.moving_boxes = world.moving_boxes();
  for (const Leg& leg : mission.legs) {
    scene.planned_path_W.insert(scene.planned_path_W.end(), leg.path_W.begin(), leg.path_W.end());
  }
  for (const CameraFrame& f : record.frames) scene.flown_path_W.push_back(f.p_W);
  for (const Viewpoint& vp : mission.viewpoints) scene.viewpoints.push_back({vp.p_W, vp.yaw_rad});
  scene.samples = samples;
  scene.sample_states = coverage.state;
  scene.has_start = true;
  scene.start_W = scenario.start_W;
  WriteTopDownPng((staging.path() / "top_down.png").string(), scene);
  WriteTopDownSvg((staging.path() / "top_down.svg").string(), scene);
  WriteCoveragePly((staging.path() / "coverage.ply").string(), samples, coverage.state);

  {
    std::error_code ec;
    if (fs::exists(out_dir, ec)) fs::remove_all(out_dir, ec);
    fs::rename(staging.path(), out_dir, ec);
    if (ec) {
      throw InputError(out_dir.string(),
                       "cannot move the results into place (" + ec.message() + ")");
    }
    staging.Release();
  }
  progress.EndStage(
      "report.json, trajectory.csv, flight_log.jsonl, top_down.png/.svg, "
      "coverage.ply");

  std::printf("sim: %s\n", out_dir.string().c_str());
  std::printf("  %s after %.1f s simulated (%.1fx real time), seed %llu\n",
              sim.mission_done ? "mission done" : "stopped at the time limit", report.flight_time_s,
              report.real_time_factor, static_cast<unsigned long long>(options.seed));
  if (args.repeat > 1) {
    std::printf("  %d of %d flights done; report of the whole run, viewpoints of the last flight\n",
                sim.missions_done, args.repeat);
  }
  std::printf("  coverage %.4f (%d of %d target samples, %d excluded), z-buffer %.4f\n",
              report.coverage, report.coverage_covered_samples,
              report.coverage_target_samples - report.coverage_excluded_samples,
              report.coverage_excluded_samples, report.zbuffer_coverage);
  std::printf("  collisions %d, min clearance %.3f m, path %.1f m, mean |dyaw| %.4f rad\n",
              report.collisions, report.min_clearance_m, report.path_length_m,
              report.mean_abs_yaw_change_rad);
  std::printf(
      "  outcome %s; collisions with people %d, boxes %d, walls %d; min clearance to "
      "people %.3f m, boxes %.3f m, walls %.3f m\n",
      SimOutcomeName(report.outcome), report.collisions_person, report.collisions_box,
      report.collisions_wall, report.min_clearance_by_kind.person_m,
      report.min_clearance_by_kind.box_m, report.min_clearance_by_kind.wall_m);
  if (sitl) {
    std::printf("  SITL: %s; viewpoint outcomes are in vantage-fly's flight log (--log)\n",
                sitl->ending().empty() ? "stopped at the time limit" : sitl->ending().c_str());
  } else {
    std::printf("  viewpoints %d visited, %d blocked, %d skipped of %zu\n",
                report.viewpoints_visited, report.viewpoints_blocked, report.viewpoints_skipped,
                mission.viewpoints.size());
  }
  for (const SimFaultInfo& f : info.faults) {
    std::printf("  fault %s: %s\n", f.fault.c_str(),
                f.started ? f.detail.c_str() : "did not start before the end");
  }
  for (const CollisionEvent& c : record.collisions) {
    std::printf("  collision at t = %.2f s with %s at (%.2f, %.2f, %.2f)\n", c.t_s,
                WorldObjectName(c.object), c.p_W.x(), c.p_W.y(), c.p_W.z());
  }
  return 0;
}

}  // namespace

CommandRunner AddSimCommand(CLI::App& app) {
  auto args = std::make_shared<SimArgs>();
  CLI::App* cmd = app.add_subcommand(
      "sim",
      "Fly a mission with the onboard flight stack in a simulated world and measure coverage.");
  cmd->add_option("mission", args->mission_path, "Mission file written by 'vantage plan'")
      ->required();
  cmd->add_option("--scenario", args->scenario_path,
                  "Scenario file (format vantage.scenario; docs/scenario-format.md)")
      ->required();
  cmd->add_option("-o,--output", args->output_dir,
                  "Folder to write (report.json, trajectory.csv, flight log, pictures)")
      ->required();
  cmd->add_option("--seed", args->seed, "Seed of every noise source (default: the scenario's)");
  cmd->add_flag("--no-view-adapt", args->no_view_adapt,
                "Disable the executor's view-angle adaptation (fly the nominal yaws)");
  cmd->add_flag("--people-trails", args->people_trails,
                "Keep hover spots and refuges off the recent trails of people about (opt-in; "
                "docs/flight-control.md, \"Trails\")");
  cmd->add_flag("--let-walkers-pass", args->let_walkers_pass,
                "Pressed against a wall beside a walker's path, let them by at "
                "give_way.guard_pass_clearance_m instead of backing away ahead of them (opt-in; "
                "docs/flight-control.md, \"Letting a walker by\")");
  cmd->add_option("--mpc-solver", args->mpc_solver,
                  "ceres | structured (the MPC's own Levenberg-Marquardt solver, faster, "
                  "opt-in; docs/flight-control.md); default " +
                      std::string(MpcSolverName(MpcControllerOptions().solver)));
  cmd->add_flag("--no-dynamic-avoidance", args->no_dynamic_avoidance,
                "Give the flight stack no tracks of moving obstacles (they still move)");
  cmd->add_option("--max-time", args->max_time_s,
                  "Stop after this much simulated time [s] (default from the mission)");
  cmd->add_option("--fault", args->faults,
                  "Inject a fault, KIND@T[:ARG] with T in simulated seconds (repeatable; "
                  "docs/reliability.md):\n" +
                      FaultGrammar())
      ->type_name("SPEC");
  cmd->add_option("--repeat", args->repeat,
                  "Fly the mission N times back to back, each with a new onboard stack from where "
                  "the last landed (a soak test; default 1)");
  cmd->add_option(
         "--sitl", args->sitl,
         "Play the autopilot, vehicle and sensors for vantage-fly over loopback instead of "
         "flying the executor in-process: HOST:PORT, then run vantage-fly MISSION "
         "--connect udp://HOST:PORT (docs/onboard.md)")
      ->type_name("HOST:PORT");
  cmd->add_flag("--realtime", args->realtime,
                "With --sitl: pace the simulation to the wall clock instead of lockstep");
  cmd->add_flag("-q,--quiet", args->quiet, "No progress on stderr");
  return [cmd, args]() -> int { return cmd->parsed() ? RunSim(*args) : -1; };
}

}  // namespace vantage
