#pragma once

#include <memory>
#include <string>

#include "core/common/mission.h"
#include "core/flight/occupancy_map.h"

namespace vantage {

/// The onboard map of a mission, as `vantage-fly` and `vantage sim` start it: the reference
/// OctoMap beside the mission, checked against the SHA-256 the mission records, with the
/// distance-field volume set to the geofence grown by two voxels on every side (so that the
/// floor and ceiling layers `vantage plan` writes just outside the fence are inside it).
/// Throws InputError naming the file for a missing entry, an unreadable or changed file, or a
/// file the map cannot load.
std::unique_ptr<OccupancyMap> LoadOnboardMap(const Mission& mission,
                                             const std::string& mission_path);

}  // namespace vantage
