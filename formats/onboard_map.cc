#include "formats/onboard_map.h"

#include <filesystem>

#include "core/common/errors.h"
#include "formats/sha256.h"

namespace vantage {
namespace {

// `reference_octomap.file` as written, or relative to the folder of `mission_path`.
std::string ReferenceOctomapPath(const Mission& mission, const std::string& mission_path) {
  if (!mission.reference_octomap) {
    throw InputError(mission_path,
                     "the mission names no reference_octomap; re-run 'vantage plan' without "
                     "--no-octomap, which writes the reference OctoMap beside the mission");
  }
  const std::filesystem::path file(mission.reference_octomap->file);
  if (file.empty() || file.is_absolute()) return file.string();
  return (std::filesystem::path(mission_path).parent_path() / file).string();
}

}  // namespace

std::unique_ptr<OccupancyMap> LoadOnboardMap(const Mission& mission,
                                             const std::string& mission_path) {
  const std::string bt = ReferenceOctomapPath(mission, mission_path);
  const ReferenceOctomap& ref = *mission.reference_octomap;
  const std::string sha = Sha256OfFile(bt);  // Throws InputError when unreadable.
  if (sha != ref.sha256) {
    throw InputError(bt, "SHA-256 " + sha + " does not match the mission's " + ref.sha256 +
                             "; the OctoMap changed since planning: restore it or re-run "
                             "'vantage plan'");
  }
  OccupancyMapOptions options;
  options.resolution_m = ref.resolution_m;
  const Eigen::Vector3d grow = Eigen::Vector3d::Constant(2.0 * ref.resolution_m);
  options.bounds_min_W = mission.bounds_min_W - grow;
  options.bounds_max_W = mission.bounds_max_W + grow;
  std::unique_ptr<OccupancyMap> map;
  const Status s = OccupancyMap::CreateFromOctomapFile(options, bt, &map);
  if (!s.ok()) throw InputError(bt, "cannot load the reference OctoMap: " + s.message());
  return map;
}

}  // namespace vantage
