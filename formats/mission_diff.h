#pragma once
// A semantic diff of two missions for review (`vantage diff`, docs/review.md). Only std and
// Eigen in the interface.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/common/mission.h"
#include "core/common/status.h"

namespace vantage {

struct MissionDiffOptions {
  /// Viewpoints closer than this are at the same place, metres: an id-matched viewpoint within
  /// it has not moved, and an unmatched one within it of an unmatched new one is the same
  /// viewpoint renumbered. Default 0.01 m (files round to 0.1 mm).
  double position_tolerance_m = 0.01;
  /// The same for headings, radians. Default 1 degree.
  double yaw_tolerance_rad = 0.017453292519943295;

  /// Ok, or InvalidArgument naming the field.
  Status Validate() const;
};

/// One viewpoint present in both missions.
struct ViewpointMatch {
  ViewpointId old_id;
  ViewpointId new_id;
  int old_index = 0;  ///< Position in the old flight order (0-based).
  int new_index = 0;
  Eigen::Vector3d old_p_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d new_p_W = Eigen::Vector3d::Zero();
  double old_yaw_rad = 0.0;
  double new_yaw_rad = 0.0;
  double distance_m = 0.0;
  double yaw_change_rad = 0.0;  ///< Wrapped to (-pi, pi].
  bool moved = false;           ///< Beyond one of the tolerances.
  bool by_position = false;     ///< Matched by pose, not by id (renumbered).
  /// Other fields that changed, as "segment 3 -> 4", "repair false -> true", "cluster 1 -> 2".
  std::vector<std::string> field_changes;
};

/// A viewpoint present in one mission only.
struct ViewpointSide {
  ViewpointId id;
  SegmentId segment;
  int index = 0;  ///< Position in its mission's flight order.
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();
  double yaw_rad = 0.0;
  bool repair = false;
};

/// A run of viewpoints flown consecutively in both missions that changed its place in the
/// flight order (everything else kept its relative order).
struct OrderMove {
  std::vector<ViewpointId> ids;  ///< New ids, in new flight order.
  int old_first_index = 0;       ///< Old position of the first one.
  int new_first_index = 0;
  /// The viewpoint flown just before the block in the new order, or invalid (the start).
  ViewpointId new_after;
};

/// A changed scalar field outside the lists, by its document path.
struct FieldChange {
  std::string path;       ///< e.g. "planner_options.standoff_m", "provenance.input_sha256"
  std::string old_value;  ///< JSON text, or "(absent)"
  std::string new_value;
};

struct SegmentChange {
  SegmentId id;
  enum class Kind { kAdded, kRemoved, kChanged } kind = Kind::kChanged;
  std::vector<std::string> details;  ///< What changed, e.g. "samples 420 -> 380".
};

/// A segment whose predicted coverage may have dropped. The mission stores no per-segment
/// coverage, so this names the evidence: fewer viewpoints inspect it, or more uncovered
/// target samples lie on it (stats.uncovered regions inside its box).
struct SegmentCoverageLoss {
  SegmentId id;
  int old_viewpoints = 0;
  int new_viewpoints = 0;
  int old_uncovered_samples = 0;
  int new_uncovered_samples = 0;
};

struct StatChange {
  std::string name;  ///< "path_length", ...
  std::string unit;  ///< "m", "s", "" ...
  double old_value = 0.0;
  double new_value = 0.0;
};

struct LegChanges {
  int old_count = 0;
  int new_count = 0;
  int rerouted = 0;   ///< Same from/to, different path (beyond the position tolerance).
  int new_pairs = 0;  ///< from/to pairs flown only in the new mission.
  int gone_pairs = 0;
  /// The rerouted legs: "from -> to: 3.20 m -> 4.10 m".
  std::vector<std::string> rerouted_details;
};

struct MissionDiff {
  std::vector<ViewpointSide> added;
  std::vector<ViewpointSide> removed;
  std::vector<ViewpointMatch> matches;  ///< In new flight order.
  std::vector<OrderMove> order_moves;
  std::vector<FieldChange> option_changes;      ///< camera, limits, planner_options, start, ...
  std::vector<FieldChange> provenance_changes;  ///< provenance.*, reference_octomap.*
  std::vector<SegmentChange> segment_changes;
  std::vector<SegmentCoverageLoss> coverage_losses;
  std::vector<StatChange> stats;  ///< Every stat, changed or not (a fixed list).
  LegChanges legs;

  int moved_count() const;
  int renumbered_count() const;
  int changed_fields_count() const;  ///< Matched viewpoints with other fields changed.
  /// Nothing differs beyond the tolerances.
  bool equivalent() const;
};

/// A scalar (or short vector) field of a mission outside its lists, by document path, with
/// its value as compact JSON text: provenance, camera, limits, every planner option, start,
/// return_to_start, bounds, reference_octomap. In document order. `vantage show` prints them
/// one per line and the diff compares them.
struct MissionField {
  std::string path;
  std::string value;
};
std::vector<MissionField> MissionScalarFields(const Mission& mission);

MissionDiff DiffMissions(const Mission& old_mission, const Mission& new_mission,
                         const MissionDiffOptions& options = {});

/// Text for people: a summary like `git diff --stat`, then the details. Deterministic.
std::string MissionDiffText(const MissionDiff& diff, const std::string& old_label,
                            const std::string& new_label);

/// The same as JSON (format "vantage.mission_diff", version 1). Deterministic.
std::string MissionDiffJson(const MissionDiff& diff, const std::string& old_label,
                            const std::string& new_label, const MissionDiffOptions& options);

}  // namespace vantage
