#pragma once

#include <string>

#include "core/common/mission.h"

namespace vantage {

constexpr const char* kMissionFormat = "vantage.mission";
constexpr int kMissionVersion = 1;

/// The mission as deterministic JSON text (see docs/mission-format.md): fixed key order,
/// lengths rounded to 0.1 mm and angles to 1e-5 rad, one record per line, no timestamps.
std::string MissionToJson(const Mission& mission);

/// Parses a mission file. Throws InputError(file, ...) naming the first missing or malformed
/// field, an unknown format or an unsupported version.
Mission MissionFromJson(const std::string& json_text, const std::string& file);

}  // namespace vantage
