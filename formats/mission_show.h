#pragma once
// `vantage show MISSION`: a line-oriented, stable text view of a mission for git's
// diff.<driver>.textconv, so that `git diff` and `git log -p` show one readable line per
// changed option, viewpoint, segment and leg (docs/review.md).

#include <string>

#include "core/common/mission.h"

namespace vantage {

/// One line per scalar field (provenance, camera, limits, each planner option, start, bounds,
/// reference OctoMap), per stat, per segment, per viewpoint (in flight order) and per leg.
/// No line holds a flight-order index or cluster id, so inserting a viewpoint changes only the
/// lines that really change. Deterministic; ends with a newline.
std::string MissionShowText(const Mission& mission);

}  // namespace vantage
