#pragma once

#include <string>

#include "core/planning/planner_options.h"

namespace vantage {

/// The planner options as canonical JSON text (fixed key order and rounding), as echoed in
/// the mission file and accepted by `vantage plan --config`.
std::string PlannerOptionsToJson(const PlannerOptions& options);

/// Applies the keys of a JSON config (same layout as the echo; any subset) on top of
/// `options`. Throws InputError(file, ...) naming an unknown key or a value of the wrong type.
void ApplyPlannerOptionsJson(const std::string& json_text, const std::string& file,
                             PlannerOptions* options);

}  // namespace vantage
