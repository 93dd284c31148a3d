#pragma once

#include <string>
#include <vector>

namespace vantage {

/// One thing wrong with a mission file, located by the path of the field in the JSON document
/// (`viewpoints[12].position[2]`, `stats.path_length`, or "" for the whole document).
struct MissionProblem {
  std::string path;
  std::string message;

  /// "path: message", or the message alone when the path is empty.
  std::string ToString() const { return path.empty() ? message : path + ": " + message; }
};

/// Checks a mission document against everything docs/mission.schema.json states: required
/// and unknown keys, types, constants, integer and number ranges, string patterns. It is the
/// first stage of MissionFromJson, so the schema and the reader accept the same files (a test
/// feeds both one corpus of broken files). Returns every problem found, in document order;
/// an unparsable text gives one problem with an empty path.
std::vector<MissionProblem> CheckMissionStructure(const std::string& json_text);

}  // namespace vantage
