#pragma once

#include <string>
#include <vector>

#include "core/sim/coverage.h"
#include "core/sim/report.h"
#include "core/sim/scenario.h"
#include "core/sim/world.h"
#include "core/sim/world_generator.h"
#include "formats/surface_map.h"

namespace vantage {

constexpr const char* kScenarioFormat = "vantage.scenario";
constexpr int kScenarioVersion = 1;

struct ScenarioCheckOptions {
  /// Radius of the drone's body [m]: an obstacle closer than this to the start (a static box, or
  /// a moving box anywhere on its path) is refused. Default 0.3 m (VehicleLimits' default).
  double drone_radius_m = 0.3;
  /// Refuse a scenario whose reference map file does not exist. Default true.
  bool require_map_file = true;
};

/// Parses a scenario (docs/scenario-format.md). `file` names the input in error messages and
/// is the base for the relative reference_map path. Throws InputError(file, ...) for malformed
/// JSON, a wrong "format", an unknown "version", a missing or unknown key, a wrong type, a
/// non-finite number, a size that is not positive, a negative speed, an empty waypoint list, a
/// "dwell_s" that is not one standing time >= 0 per waypoint, an obstacle within drone_radius_m
/// of the start, or a missing map file.
Scenario ScenarioFromJson(const std::string& json_text, const std::string& file,
                          const ScenarioCheckOptions& options = {});

/// The scenario as JSON text that ScenarioFromJson reads back: the required keys in the order
/// of docs/scenario-format.md, "dwell_s" only for persons that have it, "ceiling" unless it is
/// the top of the map, "seed" unless 1, and of "lidar", "perception" and "vehicle" only the
/// settings that differ from their defaults. Lengths are rounded to 0.1 mm, angles to 1e-5 rad,
/// speeds to 1e-4 m/s and standing times to 1 ms, so the same scenario gives the same bytes.
std::string ScenarioToJson(const Scenario& scenario);

/// world.json of `vantage scenario generate` (format "vantage.generated_world", version 1):
/// kind, seed, draws used, the scenario and static-baseline file names, the start, the ceiling,
/// the mesh's bounds, vertex and triangle counts and area, and every drawn parameter of
/// GeneratedWorld::parameters in order. Deterministic (no timestamps).
std::string GeneratedWorldToJson(const GeneratedWorld& world, const std::string& map_file,
                                 const std::string& scenario_file, const std::string& static_file);

/// Reads and parses a scenario file; throws InputError(path, ...) as ScenarioFromJson.
Scenario ReadScenario(const std::string& path, const ScenarioCheckOptions& options = {});

/// The simulated world of a scenario: the reference map (a mesh keeps its triangles; a point
/// cloud is binned into voxels of `cloud_voxel_m`; an occupancy map keeps its own voxels), the
/// scenario's boxes and its ceiling. Uses only the SurfaceMap struct, so it does not pull in
/// the PCL map reader. `cloud_voxel_m` must be positive.
WorldDescription WorldFromMap(const SurfaceMap& map, const Scenario& scenario,
                              double cloud_voxel_m = 0.1);

/// Identifies a run in its report.
/// An injected fault (`vantage sim --fault`) as the report lists it.
struct SimFaultInfo {
  std::string fault;  ///< The spec, normalised ("lidar-dropout@60:5").
  bool started = false;
  std::string detail;  ///< Where it was put, or why not.
};

struct SimRunInfo {
  std::string mission_file;   ///< File name only.
  std::string scenario_name;  ///< Scenario "name".
  uint64_t seed = 1;
  std::string tool_version;  ///< "vantage <semver>".
  /// Injected faults; the report has a "faults" array only when there are some.
  std::vector<SimFaultInfo> faults;
};

/// report.json text: fixed key order, rounded numbers, no timestamps (format
/// "vantage.sim_report", version 1). Non-finite values print as null.
std::string SimReportToJson(const SimReport& report, const SimRunInfo& info);

/// trajectory.csv text: header "t,x,y,z,yaw", one camera frame per line (seconds, metres,
/// radians), 4 decimals for t and lengths, 5 for yaw.
std::string TrajectoryToCsv(const std::vector<CameraFrame>& frames);

/// Write the texts above atomically; throw InputError(path, ...) when the folder is not
/// writable.
void WriteSimReportJson(const std::string& path, const SimReport& report, const SimRunInfo& info);
void WriteTrajectoryCsv(const std::string& path, const std::vector<CameraFrame>& frames);

}  // namespace vantage
