// `vantage plan MAP -o MISSION.json`: the global planner as a command.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include <unistd.h>

#include "cli/commands.h"
#include "cli/terminal_progress.h"
#include "core/common/angles.h"
#include "core/common/errors.h"
#include "core/common/help_text.h"
#include "core/planning/global_planner.h"
#include "core/planning/planner_options.h"
#include "formats/atomic_file.h"
#include "formats/map_reader.h"
#include "formats/mission_json.h"
#include "formats/octomap_writer.h"
#include "formats/options_json.h"
#include "formats/sha256.h"

#ifndef VANTAGE_VERSION
#define VANTAGE_VERSION "unknown"
#endif

namespace vantage {
namespace {

constexpr double kDegToRad = kPi / 180.0;

struct PlanArgs {
  std::string map_path;
  std::string output_path;
  std::string config_path;
  std::string preset = "default";
  bool quiet = false;
  bool no_octomap = false;
  double map_scale = MapReadOptions().scale_to_m;
  // Options given on the command line override the config file; unset ones leave it alone.
  std::vector<double> start;
  std::optional<double> start_yaw_deg, standoff, overlap, hfov_deg, vfov_deg, min_range, max_range,
      pitch_deg, max_incidence_deg, drone_radius, safety_margin, max_speed, max_yaw_rate_deg,
      sample_spacing, grid_resolution, bounds_margin, altitude_min, altitude_max, floor_z,
      ceiling_z;
  std::optional<int> tsp_trials, tau_max;
  std::optional<uint64_t> seed;
  std::string targets, cost;
  bool return_to_start = false, no_repair = false, no_reorder = false;
};

PlannerOptions BuildOptions(const PlanArgs& a) {
  PlannerOptions o;
  if (a.preset == "paper-baseline") {
    o = PlannerOptions::PaperBaseline();
  } else if (a.preset != "default") {
    throw InputError("", "unknown --preset \"" + a.preset + "\"; use default or paper-baseline");
  }
  if (!a.config_path.empty()) {
    ApplyPlannerOptionsJson(ReadFileToString(a.config_path), a.config_path, &o);
  }
  if (!a.start.empty()) {
    if (a.start.size() != 3)
      throw InputError("", "--start takes three numbers: x y z (metres, ENU)");
    o.start_p_W = Eigen::Vector3d(a.start[0], a.start[1], a.start[2]);
  }
  auto set = [](const std::optional<double>& v, double* field, double scale = 1.0) {
    if (v) *field = *v * scale;
  };
  set(a.start_yaw_deg, &o.start_yaw_rad, kDegToRad);
  set(a.standoff, &o.standoff_m);
  set(a.overlap, &o.overlap);
  set(a.hfov_deg, &o.camera.horizontal_fov_rad, kDegToRad);
  set(a.vfov_deg, &o.camera.vertical_fov_rad, kDegToRad);
  set(a.min_range, &o.camera.min_range_m);
  set(a.max_range, &o.camera.max_range_m);
  set(a.pitch_deg, &o.camera.pitch_rad, kDegToRad);
  set(a.max_incidence_deg, &o.camera.max_incidence_rad, kDegToRad);
  set(a.drone_radius, &o.limits.drone_radius_m);
  set(a.safety_margin, &o.limits.safety_margin_m);
  set(a.max_speed, &o.limits.max_speed_mps);
  set(a.max_yaw_rate_deg, &o.limits.max_yaw_rate_radps, kDegToRad);
  set(a.sample_spacing, &o.sample_spacing_m);
  set(a.grid_resolution, &o.grid_resolution_m);
  set(a.bounds_margin, &o.bounds_margin_m);
  if (a.altitude_min) o.altitude_min_m = a.altitude_min;
  if (a.altitude_max) o.altitude_max_m = a.altitude_max;
  if (a.floor_z) o.floor_z_m = a.floor_z;
  if (a.ceiling_z) o.ceiling_z_m = a.ceiling_z;
  if (a.tsp_trials) o.tsp_trials = *a.tsp_trials;
  if (a.tau_max) o.merge_tau_max = *a.tau_max;
  if (a.seed) o.tsp_seed = *a.seed;
  if (a.return_to_start) o.return_to_start = true;
  if (a.no_repair) o.coverage_repair = false;
  if (a.no_reorder) o.local_reorder = false;
  if (!a.targets.empty() && !ParseTargetSurfaces(a.targets, &o.targets))
    throw InputError("", "--targets must be " + TargetSurfacesNames());
  // "straight" was this option's name for straight_line before 0.2; it is still taken.
  if (!a.cost.empty() &&
      !ParseCostModel(a.cost == "straight" ? "straight_line" : a.cost, &o.cost_model))
    throw InputError("", "--cost must be " + CostModelNames());
  if (Status s = o.Validate(); !s.ok()) {
    throw InputError(a.config_path, "invalid option: " + s.message());
  }
  return o;
}

ReferenceSurface ToReference(SurfaceMap&& map) {
  ReferenceSurface r;
  r.points_W = std::move(map.points_W);
  r.triangles = std::move(map.triangles);
  r.normals_W = std::move(map.normals_W);
  r.voxel_size_m = map.voxel_size_m;
  return r;
}

int RunPlan(const PlanArgs& args) {
  TerminalProgress progress(args.quiet);
  // Neither the mission nor the reference OctoMap beside it may overwrite an input.
  std::filesystem::path bt_path(args.output_path);
  bt_path.replace_extension(".reference.bt");
  RefuseOutputOverInput(args.output_path, {args.map_path, args.config_path}, "-o");
  RefuseMissingOutputFolder(args.output_path, "-o");
  if (!args.no_octomap) {
    RefuseOutputOverInput(bt_path.string(), {args.map_path, args.config_path},
                          "-o (the reference OctoMap is written beside the mission, as " +
                              bt_path.filename().string() + ")");
  }
  const PlannerOptions options = BuildOptions(args);
  MapReadOptions read_options;
  read_options.scale_to_m = args.map_scale;
  progress.BeginStage("reading " + args.map_path, 0);
  SurfaceMap map = ReadSurfaceMap(args.map_path, read_options);
  const std::string sha = Sha256OfFile(args.map_path);
  progress.EndStage(std::to_string(map.points_W.size()) + " points, " +
                    std::to_string(map.triangles.size()) + " triangles (" + MapKindName(map.kind) +
                    ")");
  for (const auto& w : map.warnings) progress.Warn(args.map_path + ": " + w);
  // A handful of points (a mesh export that lost its faces) gives no surface to inspect and
  // only misleading errors further on.
  constexpr size_t kMinCloudPoints = 10;
  if (map.triangles.empty() && map.points_W.size() < kMinCloudPoints) {
    throw InputError(args.map_path,
                     "holds " + std::to_string(map.points_W.size()) +
                         " points and no faces: too little to plan on; export the mesh with "
                         "its faces, or a cloud of the whole site");
  }

  Mission mission;
  std::vector<Eigen::Vector3d> obstacle_points;
  const PlanSummary summary =
      PlanMission(ToReference(std::move(map)), options, &progress, &mission, &obstacle_points);
  if (!summary.status.ok()) throw InputError(args.map_path, summary.status.message());

  mission.provenance.input_file = std::filesystem::path(args.map_path).filename().string();
  mission.provenance.input_sha256 = sha;
  mission.provenance.tool_version = std::string("vantage ") + VANTAGE_VERSION;
  mission.planner_options_json = PlannerOptionsToJson(options);

  // The reference OctoMap for the onboard runtime, beside the mission.
  // Written to a temporary file first and moved into place only after the mission: a failed
  // run leaves an earlier .reference.bt as it was.
  std::string octomap_path;
  if (!args.no_octomap) {
    const std::filesystem::path bt = bt_path;
    octomap_path = bt.string() + ".tmp." + std::to_string(::getpid());
    OctomapWriteOptions ow;
    // The floor and the ceiling of the geofence are part of the world the plan assumes (a floor
    // plan carries only walls), so the onboard map knows them from the start: they are neither
    // "new" obstacles that block viewpoints nor absent from the MPC's distance field.
    const Eigen::Vector2d fence_min_xy = mission.bounds_min_W.head<2>();
    const Eigen::Vector2d fence_max_xy = mission.bounds_max_W.head<2>();
    ow.planes.push_back({mission.bounds_min_W.z(), fence_min_xy, fence_max_xy});
    ow.planes.push_back({mission.bounds_max_W.z(), fence_min_xy, fence_max_xy});
    WriteOccupancyOctomap(obstacle_points, octomap_path, ow);
    ReferenceOctomap ref;
    ref.file = bt.filename().string();
    ref.sha256 = Sha256OfFile(octomap_path);
    ref.resolution_m = ow.resolution_m;
    mission.reference_octomap = ref;
  }
  try {
    WriteFileAtomically(args.output_path, MissionToJson(mission));
  } catch (...) {
    std::error_code ec;
    if (!octomap_path.empty()) std::filesystem::remove(octomap_path, ec);
    throw;
  }
  if (!octomap_path.empty()) {
    std::error_code ec;
    std::filesystem::rename(octomap_path, bt_path, ec);
    if (ec) {
      const std::string why = ec.message();
      std::filesystem::remove(octomap_path, ec);
      std::filesystem::remove(args.output_path, ec);
      throw InputError(bt_path.string(), "cannot move the reference OctoMap into place (" + why +
                                             "); check that the folder is writable");
    }
  }

  const MissionStats& s = mission.stats;
  std::printf("mission: %s\n", args.output_path.c_str());
  std::printf("  segments %zu, viewpoints %zu (%d moved, %d added by repair, %zu dropped)\n",
              mission.segments.size(), mission.viewpoints.size(), s.viewpoints_moved,
              s.viewpoints_repair, s.dropped.size());
  std::printf("  path %.1f m, estimated flight time %.0f s, legs through walls %d\n",
              s.path_length_m, s.flight_time_s, s.legs_through_walls);
  std::printf(
      "  predicted coverage %.2f%% of %d target samples (%d samples not visible from "
      "reachable free space)\n",
      100.0 * s.predicted_coverage, s.target_samples, s.unreachable_samples);
  std::printf("  planned in %.2f s\n", summary.total_seconds);
  if (!args.quiet) {
    std::fprintf(stderr, "%s\n", summary.BriefReport().c_str());
    for (const auto& t : summary.timings)
      std::fprintf(stderr, "  %-14s %7.3f s\n", t.stage.c_str(), t.seconds);
  }
  return 0;
}

}  // namespace

CommandRunner AddPlanCommand(CLI::App& app) {
  auto args = std::make_shared<PlanArgs>();
  CLI::App* cmd = app.add_subcommand(
      "plan", "Plan an inspection mission for a reference map (mesh, point cloud or OctoMap).");
  cmd->add_option(
         "map", args->map_path,
         "Reference map: .ply .obj .stl .off (mesh), .pcd .ply .xyz (cloud), .bt .ot (OctoMap)")
      ->required();
  cmd->add_option("-o,--output", args->output_path, "Mission file to write (JSON)")->required();
  cmd->add_option("--config", args->config_path,
                  "JSON file of planner options (same keys as the mission's planner_options); "
                  "command-line options override it");
  cmd->add_option("--preset", args->preset,
                  "default | paper-baseline (straight-line costs, "
                  "fixed 0.5 m / 2 m steps, both sides)")
      ->capture_default_str();
  cmd->add_option("--start", args->start,
                  "Take-off position x y z [m, ENU]; default: free cell "
                  "nearest the map centre in the largest free region")
      ->expected(3);
  // Defaults in the help come from a default-constructed PlannerOptions, so they cannot drift.
  const PlannerOptions d;
  cmd->add_option("--start-yaw-deg", args->start_yaw_deg,
                  WithDefault("Take-off heading [deg]", d.start_yaw_rad / kDegToRad));
  cmd->add_flag("--return-to-start", args->return_to_start, "End with a leg back to the start");
  cmd->add_option("--standoff", args->standoff,
                  WithDefault("Viewpoint distance from the surface [m]", d.standoff_m));
  cmd->add_option("--overlap", args->overlap,
                  WithDefault("Footprint overlap between neighbours [0-1)", d.overlap));
  cmd->add_option("--hfov-deg", args->hfov_deg,
                  WithDefault("Camera horizontal field of view [deg]",
                              d.camera.horizontal_fov_rad / kDegToRad));
  cmd->add_option(
      "--vfov-deg", args->vfov_deg,
      WithDefault("Camera vertical field of view [deg]", d.camera.vertical_fov_rad / kDegToRad));
  cmd->add_option("--min-range", args->min_range,
                  WithDefault("Camera minimum range [m]", d.camera.min_range_m));
  cmd->add_option("--max-range", args->max_range,
                  WithDefault("Camera maximum useful range [m]", d.camera.max_range_m));
  cmd->add_option(
      "--pitch-deg", args->pitch_deg,
      WithDefault("Camera mount pitch, up positive [deg]", d.camera.pitch_rad / kDegToRad));
  cmd->add_option("--max-incidence-deg", args->max_incidence_deg,
                  WithDefault("Largest incidence angle that counts as seen [deg]",
                              d.camera.max_incidence_rad / kDegToRad));
  cmd->add_option("--drone-radius", args->drone_radius,
                  WithDefault("Vehicle radius [m]", d.limits.drone_radius_m));
  cmd->add_option("--safety-margin", args->safety_margin,
                  WithDefault("Clearance beyond the radius [m]", d.limits.safety_margin_m));
  cmd->add_option(
      "--max-speed", args->max_speed,
      WithDefault("Cruise speed for costs and estimates [m/s]", d.limits.max_speed_mps));
  cmd->add_option("--max-yaw-rate-deg", args->max_yaw_rate_deg,
                  WithDefault("Yaw rate limit [deg/s]", d.limits.max_yaw_rate_radps / kDegToRad));
  cmd->add_option("--sample-spacing", args->sample_spacing,
                  WithDefault("Surface sample spacing [m]", d.sample_spacing_m));
  cmd->add_option("--grid-resolution", args->grid_resolution,
                  WithDefault("Free-space grid resolution [m]", d.grid_resolution_m));
  cmd->add_option("--bounds-margin", args->bounds_margin,
                  WithDefault("Pad the flight volume around the map's box horizontally [m]",
                              d.bounds_margin_m, ", indoor"));
  cmd->add_option("--targets", args->targets,
                  "vertical (walls) | all (needs a pitched camera); default " +
                      std::string(TargetSurfacesName(d.targets)));
  cmd->add_option("--altitude-min", args->altitude_min,
                  "Lowest viewpoint/leg altitude [m] (default floor + 0.5)");
  cmd->add_option("--altitude-max", args->altitude_max,
                  "Highest altitude [m] (default map top - radius - margin)");
  cmd->add_option("--floor-z", args->floor_z, "Floor height [m] (default: lowest map point)");
  cmd->add_option("--ceiling-z", args->ceiling_z,
                  "Ceiling height [m] (default: highest map point)");
  cmd->add_option("--cost", args->cost,
                  "geodesic (collision-free paths) | straight_line (walls ignored); default " +
                      std::string(CostModelName(d.cost_model)));
  cmd->add_option("--tsp-trials", args->tsp_trials,
                  WithDefault("TSP iterated-search trials", d.tsp_trials));
  cmd->add_option("--seed", args->seed, WithDefault("TSP seed", static_cast<double>(d.tsp_seed)));
  cmd->add_option("--tau-max", args->tau_max,
                  WithDefault("MergeOutlier maximum threshold", d.merge_tau_max));
  cmd->add_flag("--no-repair", args->no_repair, "Do not add viewpoints for uncovered surface");
  cmd->add_flag("--no-reorder", args->no_reorder, "Skip LocalReorder");
  cmd->add_flag("--no-octomap", args->no_octomap,
                "Do not write the reference OctoMap beside the mission");
  cmd->add_option("--map-scale", args->map_scale,
                  WithDefault("Multiply map coordinates by this (0.001 for a map in millimetres)",
                              MapReadOptions().scale_to_m));
  cmd->add_flag("-q,--quiet", args->quiet, "No progress on stderr");
  return [cmd, args]() -> int { return cmd->parsed() ? RunPlan(*args) : -1; };
}

}  // namespace vantage
