#include "core/flight/view_angle_planner.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>
#include <utility>

#include "core/common/angles.h"
#include "core/flight/occupancy_map.h"
#include "core/geometry/camera_view.h"

namespace vantage {
namespace {

constexpr double kScoreEpsilon = 1e-9;

Status Bad(const char* field, const char* rule) {
  return Status::InvalidArgument(std::string("view_angle.") + field + " " + rule);
}

int NormalBin(const Eigen::Vector3d& n) {
  int axis = 0;
  n.cwiseAbs().maxCoeff(&axis);
  return 2 * axis + (n[axis] < 0.0 ? 1 : 0);
}

}  // namespace

Status ViewAnglePlannerOptions::Validate() const {
  if (!(cell_size_m > 0.0)) return Bad("cell_size_m", "must be > 0");
  if (!(num_yaws >= 1 && num_yaws <= 3600)) return Bad("num_yaws", "must be in [1, 3600]");
  if (!(occluded_weight >= 0.0)) return Bad("occluded_weight", "must be >= 0");
  if (!(unobserved_weight >= 0.0)) return Bad("unobserved_weight", "must be >= 0");
  if (!(scanned_weight >= 0.0)) return Bad("scanned_weight", "must be >= 0");
  if (!(scanned_fraction > 0.0 && scanned_fraction <= 1.0))
    return Bad("scanned_fraction", "must be in (0, 1]");
  if (!(blocked_clearance_m >= 0.0)) return Bad("blocked_clearance_m", "must be >= 0");
  if (!(blocked_view_fraction > 0.0 && blocked_view_fraction <= 1.0))
    return Bad("blocked_view_fraction", "must be in (0, 1]");
  if (!(surface_tolerance_m >= 0.0)) return Bad("surface_tolerance_m", "must be >= 0");
  return Status::Ok();
}

ViewAnglePlanner::ViewAnglePlanner(const ViewAnglePlannerOptions& options,
                                   const CameraModel& camera,
                                   const std::vector<SurfaceSample>& samples)
    : options_(options), camera_(camera) {
  status_ = options_.Validate();
  if (status_.ok()) status_ = camera_.Validate();
  if (!status_.ok()) return;
  for (size_t i = 0; i < samples.size(); ++i) {
    const SurfaceSample& s = samples[i];
    if (!s.p_W.allFinite() || !s.n_W.allFinite() || s.n_W.norm() < 1e-9) {
      status_ = Status::InvalidArgument("view_angle surface sample " + std::to_string(i) +
                                        " has a non-finite position or a zero normal");
      return;
    }
  }
  // Bucket by (cell index, normal bin); std::map keeps the order deterministic.
  std::map<std::tuple<int, int, int, int>, std::vector<int>> buckets;
  samples_.reserve(samples.size());
  for (const SurfaceSample& s : samples) {
    SurfaceSample unit = s;
    unit.n_W.normalize();
    const Eigen::Vector3d u = unit.p_W / options_.cell_size_m;
    const int bin = NormalBin(unit.n_W);
    buckets[std::make_tuple(static_cast<int>(std::floor(u.x())),
                            static_cast<int>(std::floor(u.y())),
                            static_cast<int>(std::floor(u.z())), bin)]
        .push_back(static_cast<int>(samples_.size()));
    samples_.push_back(unit);
  }
  sample_cell_.assign(samples_.size(), -1);
  sample_scanned_.assign(samples_.size(), false);
  cells_.reserve(buckets.size());
  for (auto& [key, members] : buckets) {
    Cell cell;
    cell.index = Eigen::Vector3i(std::get<0>(key), std::get<1>(key), std::get<2>(key));
    cell.normal_bin = std::get<3>(key);
    Eigen::Vector3d sum_p = Eigen::Vector3d::Zero();
    Eigen::Vector3d sum_n = Eigen::Vector3d::Zero();
    for (int m : members) {
      sum_p += samples_[m].p_W;
      sum_n += samples_[m].n_W;
      sample_cell_[m] = static_cast<int>(cells_.size());
    }
    cell.centroid_W = sum_p / static_cast<double>(members.size());
    // Normals in one bin share a dominant signed axis, so their sum is never zero.
    cell.normal_W = sum_n.normalized();
    cell.samples = std::move(members);
    cells_.push_back(std::move(cell));
  }
}

bool ViewAnglePlanner::IsScanned(const Cell& cell) const {
  return cell.scanned >= options_.scanned_fraction * static_cast<double>(cell.samples.size());
}

double ViewAnglePlanner::Weight(const Cell& cell) const {
  if (IsScanned(cell)) return options_.scanned_weight;
  if (cell.occluded) return options_.occluded_weight;
  return options_.unobserved_weight;
}

ViewAnglePlanner::Sight ViewAnglePlanner::LineOfSight(const OccupancyMap& map,
                                                      const Eigen::Vector3d& p_W,
                                                      const Cell& cell) const {
  const RayHit hit = map.CastRay(p_W, cell.centroid_W);
  if (!hit.hit) return Sight::kClear;
  // Occupied voxels at or behind the cell's surface plane are the surface itself.
  if ((hit.p_W - cell.centroid_W).dot(cell.normal_W) <= options_.surface_tolerance_m) {
    return Sight::kClear;
  }
  return hit.in_reference ? Sight::kReferenceOccluder : Sight::kNewOccluder;
}

bool ViewAnglePlanner::CanSeeSomeYaw(const Eigen::Vector3d& p_W, const Cell& cell) const {
  const Eigen::Vector3d d = cell.centroid_W - p_W;
  const double facing_yaw = std::atan2(d.y(), d.x());
  return CheckView(camera_, p_W, facing_yaw, cell.centroid_W, cell.normal_W) == ViewCheck::kVisible;
}

int ViewAnglePlanner::MarkScanned(const OccupancyMap& map, const Eigen::Vector3d& p_W,
                                  double yaw_rad) {
  if (!status_.ok() || !p_W.allFinite() || !std::isfinite(yaw_rad)) return 0;
  // A sample may be up to half a cell diagonal from its centroid.
  const double reach = camera_.max_range_m + std::sqrt(3.0) * options_.cell_size_m;
  int newly = 0;
  for (Cell& cell : cells_) {
    if ((cell.centroid_W - p_W).squaredNorm() > reach * reach) continue;
    bool any_in_view = false;
    for (int m : cell.samples) {
      if (!sample_scanned_[m] &&
          SeesPoint(camera_, p_W, yaw_rad, samples_[m].p_W, samples_[m].n_W)) {
        any_in_view = true;
        break;
      }
    }
    if (!any_in_view || LineOfSight(map, p_W, cell) != Sight::kClear) continue;
    for (int m : cell.samples) {
      if (!sample_scanned_[m] &&
          SeesPoint(camera_, p_W, yaw_rad, samples_[m].p_W, samples_[m].n_W)) {
        sample_scanned_[m] = true;
        ++cell.scanned;
        ++newly;
      }
    }
  }
  return newly;
}

std::vector<BlockedViewpoint> ViewAnglePlanner::UpdateBlockedViewpoints(
    const OccupancyMap& map, const std::vector<Viewpoint>& viewpoints) {
  std::vector<BlockedViewpoint> blocked;
  if (!status_.ok()) return blocked;
  std::vector<int> nominal;
  std::vector<int> cut;
  for (const Viewpoint& v : viewpoints) {
    if (!v.p_W.allFinite() || !std::isfinite(v.yaw_rad)) continue;
    nominal.clear();
    cut.clear();
    for (int c = 0; c < static_cast<int>(cells_.size()); ++c) {
      const Cell& cell = cells_[c];
      if (CheckView(camera_, v.p_W, v.yaw_rad, cell.centroid_W, cell.normal_W) !=
          ViewCheck::kVisible) {
        continue;
      }
      const Sight sight = LineOfSight(map, v.p_W, cell);
      // Cells the reference map already hides were never this viewpoint's to see.
      if (sight == Sight::kReferenceOccluder) continue;
      nominal.push_back(c);
      if (sight == Sight::kNewOccluder) cut.push_back(c);
    }
    if (nominal.empty()) continue;
    BlockedViewpoint result;
    result.id = v.id;
    result.nominal_cells = static_cast<int>(nominal.size());
    const bool inside = (map.IsOccupied(v.p_W) && !map.InReference(v.p_W)) ||
                        map.NewOccupiedWithin(v.p_W, options_.blocked_clearance_m);
    const std::vector<int>* occluded = nullptr;
    if (inside) {
      result.reason = BlockReason::kInsideObstacle;
      occluded = &nominal;
    } else if (static_cast<double>(cut.size()) >=
               options_.blocked_view_fraction * static_cast<double>(nominal.size())) {
      result.reason = BlockReason::kLineOfSightCut;
      occluded = &cut;
    } else {
      continue;
    }
    for (int c : *occluded) {
      if (!cells_[c].occluded) {
        cells_[c].occluded = true;
        ++result.occluded_cells;
      }
    }
    blocked.push_back(result);
  }
  return blocked;
}

ViewAngleSummary ViewAnglePlanner::SelectYaw(const OccupancyMap& map, const Eigen::Vector3d& p_W,
                                             double nominal_yaw_rad) const {
  ViewAngleSummary summary;
  summary.yaw_rad = std::isfinite(nominal_yaw_rad) ? WrapAngle(nominal_yaw_rad) : 0.0;
  if (!status_.ok()) {
    summary.status = status_;
    return summary;
  }
  if (!p_W.allFinite() || !std::isfinite(nominal_yaw_rad)) {
    summary.status = Status::InvalidArgument("view_angle position or nominal yaw is not finite");
    return summary;
  }
  const int n = options_.num_yaws;
  summary.candidate_scores.assign(n, 0.0);
  std::vector<double> yaws(n);
  for (int k = 0; k < n; ++k) yaws[k] = WrapAngle(2.0 * kPi * k / n);

  const double reach = camera_.max_range_m;
  for (const Cell& cell : cells_) {
    if (IsScanned(cell)) {
      ++summary.scanned_cells;
    } else if (cell.occluded) {
      ++summary.occluded_cells;
    }
    if ((cell.centroid_W - p_W).squaredNorm() > reach * reach) continue;
    if (!CanSeeSomeYaw(p_W, cell)) continue;
    ++summary.rays_cast;
    if (LineOfSight(map, p_W, cell) != Sight::kClear) continue;
    ++summary.visible_cells;
    const double value = Weight(cell) * static_cast<double>(cell.samples.size());
    for (int k = 0; k < n; ++k) {
      if (CheckView(camera_, p_W, yaws[k], cell.centroid_W, cell.normal_W) == ViewCheck::kVisible) {
        summary.candidate_scores[k] += value;
      }
    }
    if (CheckView(camera_, p_W, summary.yaw_rad, cell.centroid_W, cell.normal_W) ==
        ViewCheck::kVisible) {
      summary.nominal_score += value;
    }
  }

  // The nominal yaw stands unless a candidate scores strictly higher; among equal candidates
  // the one closest to the nominal yaw wins, then the lower index.
  const double nominal = summary.yaw_rad;
  double best = summary.nominal_score;
  double best_offset = 0.0;
  bool nominal_chosen = true;
  for (int k = 0; k < n; ++k) {
    const double s = summary.candidate_scores[k];
    const double offset = std::abs(WrapAngle(yaws[k] - nominal));
    const bool better = s > best + kScoreEpsilon;
    const bool tie_closer =
        !nominal_chosen && std::abs(s - best) <= kScoreEpsilon && offset < best_offset - 1e-12;
    if (better || tie_closer) {
      best = s;
      best_offset = offset;
      nominal_chosen = false;
      summary.yaw_rad = yaws[k];
    }
  }
  summary.score = best;
  return summary;
}

int ViewAnglePlanner::scanned_sample_count() const {
  return static_cast<int>(std::count(sample_scanned_.begin(), sample_scanned_.end(), true));
}

int ViewAnglePlanner::occluded_cell_count() const {
  return static_cast<int>(
      std::count_if(cells_.begin(), cells_.end(), [](const Cell& c) { return c.occluded; }));
}

double ViewAnglePlanner::CellWeightAt(const Eigen::Vector3d& p_W) const {
  const Eigen::Vector3d u = p_W / options_.cell_size_m;
  const Eigen::Vector3i index(static_cast<int>(std::floor(u.x())),
                              static_cast<int>(std::floor(u.y())),
                              static_cast<int>(std::floor(u.z())));
  double weight = 0.0;
  for (const Cell& cell : cells_) {
    if (cell.index == index) weight = std::max(weight, Weight(cell));
  }
  return weight;
}

}  // namespace vantage
