#pragma once
// Semantic checks of a mission, beyond its structure (formats/mission_problem.h). Only std,
// Eigen and the mission types: the onboard runtime can link it to check what it is given.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/common/mission.h"
#include "core/common/status.h"
#include "formats/mission_problem.h"

namespace vantage {

struct MissionCheckOptions {
  /// How far a leg's first or last point may lie from the pose it joins, metres. Positions
  /// are written rounded to 0.1 mm. Default 1 mm.
  double endpoint_tolerance_m = 1e-3;
  /// How far a leg's `length` may differ from its polyline's length, metres (each is rounded
  /// to 0.1 mm). Default 1 mm.
  double length_tolerance_m = 1e-3;
  /// How far a position may lie outside `bounds` or the altitude band, metres. Default 1 mm.
  double bounds_tolerance_m = 1e-3;
  /// Map check: a viewpoint keeps at least drone radius + safety margin - this from the
  /// reference surface, metres. The planner checks clearance against surface samples, not the
  /// exact mesh, so it may place a viewpoint a few millimetres closer to a corner (measured:
  /// 5 mm at the doorway of tests/data/review/room.ply). Default 0.02 m.
  double viewpoint_clearance_tolerance_m = 0.02;
  /// Map check: legs keep at least drone radius + this fraction of the safety margin. The
  /// planner's legs run through cells of its planning grid, whose discretization may use up to
  /// half the margin (docs/planner.md). Default 0.5.
  double leg_margin_fraction = 0.5;
  /// Map check: legs are sampled at least this densely, metres. Default 0.05 m.
  double leg_sample_step_m = 0.05;

  /// Ok, or InvalidArgument naming the first field out of range.
  Status Validate() const;
};

/// The altitude band viewpoints and legs must stay in, metres: `planner_options`'
/// altitude_min_m / altitude_max_m when set, else the planner's defaults (bounds' min z plus
/// floor_clearance_m, bounds' max z less drone radius and margin).
struct AltitudeBand {
  double min_z_m = 0.0;
  double max_z_m = 0.0;
};
AltitudeBand MissionAltitudeBand(const Mission& mission);

/// Ids unique and referenced correctly; the flight order a permutation of the viewpoints
/// (legs[i] ends at viewpoints[i] and starts where the previous one ended); legs starting and
/// ending at their poses with a matching `length`; stats consistent with the lists; every
/// position inside `bounds` and the altitude band. Every number is already finite when the
/// mission comes from MissionFromJson. Problems are in document order.
std::vector<MissionProblem> CheckMissionSemantics(const Mission& mission,
                                                  const MissionCheckOptions& options = {});

/// Throws InputError(file, ...) when CheckMissionSemantics finds a problem. The tools that fly
/// or simulate a mission (vantage-fly, sim) refuse an inconsistent one (duplicate ids, legs to
/// missing viewpoints, a broken flight order, positions outside the geofence) instead of
/// acting on it; render prints the message as a warning. The message names the first three
/// problems and says to run `vantage validate FILE` for all of them.
void RefuseInconsistentMission(const Mission& mission, const std::string& file);

/// The message RefuseInconsistentMission throws, or "" when the mission is consistent.
std::string InconsistencyMessage(const Mission& mission, const std::string& file);

/// The reference OctoMap named by the mission exists beside `mission_file` and has the
/// recorded SHA-256. No problem when the mission names none.
std::vector<MissionProblem> CheckReferenceOctomap(const Mission& mission,
                                                  const std::string& mission_file);

/// The reference geometry, world frame: triangles over `vertices_W`, or, when `triangles` is
/// empty, the points `vertices_W` themselves (a cloud or voxel centres).
struct ReferenceGeometry {
  std::vector<Eigen::Vector3d> vertices_W;
  std::vector<Eigen::Vector3i> triangles;
};

/// Every viewpoint and every leg clear of the reference inflated by the drone radius plus
/// margin (legs: see MissionCheckOptions::leg_margin_fraction). One problem per viewpoint and
/// per leg, naming the closest approach.
std::vector<MissionProblem> CheckMissionClearance(const Mission& mission,
                                                  const ReferenceGeometry& reference,
                                                  const MissionCheckOptions& options = {});

/// What `vantage validate` found in one mission file.
struct MissionValidation {
  /// Every problem, structure first (as the schema), then semantics, then the map.
  std::vector<MissionProblem> problems;
  /// The structure (schema) stage passed, so the semantic checks ran.
  bool structure_ok = false;
  /// The clearance check against a reference map ran.
  bool map_checked = false;
  int viewpoints = 0;
  int legs = 0;

  bool ok() const { return problems.empty(); }
};

/// Runs all checks on the text of a mission file: CheckMissionStructure, then (when the
/// structure is sound) MissionFromJson's own checks, the stats counts against the lists,
/// CheckMissionSemantics, CheckReferenceOctomap (relative to `mission_file`) and, when
/// `reference` is given, CheckMissionClearance.
MissionValidation ValidateMissionText(const std::string& json_text, const std::string& mission_file,
                                      const ReferenceGeometry* reference,
                                      const MissionCheckOptions& options = {});

/// Distance from `p_W` to the closest point of triangle (a, b, c), metres.
double PointTriangleDistance(const Eigen::Vector3d& p_W, const Eigen::Vector3d& a,
                             const Eigen::Vector3d& b, const Eigen::Vector3d& c);

}  // namespace vantage
