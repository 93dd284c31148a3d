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
  if (!(pending_weight >= 0.0)) return Bad("pending_weight", "must be >= 0");
  if (!(switch_gain >= 0.0 && switch_gain < 1e6)) return Bad("switch_gain", "must be in [0, 1e6)");
  if (!(min_switch_gain >= 0.0 && min_switch_gain < 1e12))
    return Bad("min_switch_gain", "must be in [0, 1e12)");
  if (!(scanned_fraction > 0.0 && scanned_fraction <= 1.0))
    return Bad("scanned_fraction", "must be in (0, 1]");
  if (!(blocked_clearance_m >= 0.0)) return Bad("blocked_clearance_m", "must be >= 0");
  if (!(blocked_view_fraction > 0.0 && blocked_view_fraction <= 1.0))
    return Bad("blocked_view_fraction", "must be in (0, 1]");
  if (!(surface_tolerance_m >= 0.0)) return Bad("surface_tolerance_m", "must be >= 0");
  if (!(reference_tolerance_m >= 0.0 && reference_tolerance_m <= 5.0))
    return Bad("reference_tolerance_m", "must be in [0, 5]");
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

double ViewAnglePlanner::UnscannedWeight(const Cell& cell, bool own) const {
  if (cell.pending - (own ? 1 : 0) > 0) return options_.pending_weight;
  if (cell.occluded) return options_.occluded_weight;
  return options_.unobserved_weight;
}

double ViewAnglePlanner::Weight(const Cell& cell) const {
  if (IsScanned(cell)) return options_.scanned_weight;
  return UnscannedWeight(cell);
}

void ViewAnglePlanner::Retire(RegisteredViewpoint* v) {
  if (v->retired) return;
  v->retired = true;
  for (int c : v->cells) --cells_[c].pending;
}

void ViewAnglePlanner::RegisterViewpoints(const OccupancyMap& map,
                                          const std::vector<Viewpoint>& viewpoints) {
  if (!status_.ok()) return;
  for (RegisteredViewpoint& v : viewpoints_) Retire(&v);
  viewpoints_.clear();
  const double reach = camera_.max_range_m;
  for (const Viewpoint& v : viewpoints) {
    if (!v.p_W.allFinite() || !std::isfinite(v.yaw_rad)) continue;
    RegisteredViewpoint r;
    r.id = v.id;
    for (int c = 0; c < static_cast<int>(cells_.size()); ++c) {
      const Cell& cell = cells_[c];
      if ((cell.centroid_W - v.p_W).squaredNorm() > reach * reach) continue;
      if (CheckView(camera_, v.p_W, v.yaw_rad, cell.centroid_W, cell.normal_W) !=
          ViewCheck::kVisible) {
        continue;
      }
      if (LineOfSight(map, v.p_W, cell) == Sight::kReferenceOccluder) continue;
      r.cells.push_back(c);
      ++cells_[c].pending;
    }
    viewpoints_.push_back(std::move(r));
  }
}

void ViewAnglePlanner::MarkViewpointDone(ViewpointId id) {
  for (RegisteredViewpoint& v : viewpoints_) {
    if (v.id == id) Retire(&v);
  }
}

ViewAnglePlanner::Sight ViewAnglePlanner::LineOfSight(const OccupancyMap& map,
                                                      const Eigen::Vector3d& p_W,
                                                      const Cell& cell) const {
  return LineOfSightTo(map, p_W, cell.centroid_W, cell.normal_W);
}

ViewAnglePlanner::Sight ViewAnglePlanner::LineOfSightTo(const OccupancyMap& map,
                                                        const Eigen::Vector3d& p_W,
                                                        const Eigen::Vector3d& q_W,
                                                        const Eigen::Vector3d& n_W) const {
  const RayHit hit = map.CastRay(
      p_W, q_W, options_.shadows_occlude ? RayBlockers::kOccupiedOrShadow : RayBlockers::kOccupied);
  if (!hit.hit) return Sight::kClear;
  // Occupied voxels at or behind the surface plane are the surface itself.
  if ((hit.p_W - q_W).dot(n_W) <= options_.surface_tolerance_m) return Sight::kClear;
  if (hit.in_reference || map.ReferenceWithin(hit.p_W, options_.reference_tolerance_m)) {
    return Sight::kReferenceOccluder;
  }
  return Sight::kNewOccluder;
}

bool ViewAnglePlanner::CanSeeSomeYaw(const Eigen::Vector3d& p_W, const Eigen::Vector3d& q_W,
                                     const Eigen::Vector3d& n_W) const {
  const Eigen::Vector3d d = q_W - p_W;
  return SeesPoint(camera_, p_W, std::atan2(d.y(), d.x()), q_W, n_W);
}

int ViewAnglePlanner::MarkScanned(const OccupancyMap& map, const Eigen::Vector3d& p_W,
                                  double yaw_rad) {
  if (!status_.ok() || !p_W.allFinite() || !std::isfinite(yaw_rad)) return 0;
  // A sample may be up to half a cell diagonal from its centroid.
  const double reach = camera_.max_range_m + std::sqrt(3.0) * options_.cell_size_m;
  int newly = 0;
  for (Cell& cell : cells_) {
    if ((cell.centroid_W - p_W).squaredNorm() > reach * reach) continue;
    // One ray per sample: a cell half hidden behind an obstacle's edge is half scanned.
    for (int m : cell.samples) {
      if (!sample_scanned_[m] &&
          SeesPoint(camera_, p_W, yaw_rad, samples_[m].p_W, samples_[m].n_W) &&
          LineOfSightTo(map, p_W, samples_[m].p_W, samples_[m].n_W) == Sight::kClear) {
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
    // A blocked viewpoint is no longer counted on for the cells it was meant to see.
    MarkViewpointDone(v.id);
    blocked.push_back(result);
  }
  return blocked;
}

ViewAngleSummary ViewAnglePlanner::SelectYaw(const OccupancyMap& map, const Eigen::Vector3d& p_W,
                                             double nominal_yaw_rad, ViewpointId viewpoint,
                                             double incumbent_yaw_rad) const {
  return Score(map, p_W, nominal_yaw_rad, viewpoint, incumbent_yaw_rad, options_.scanned_weight,
               0.0);
}

ViewAngleSummary ViewAnglePlanner::SelectExtraYaw(const OccupancyMap& map,
                                                  const Eigen::Vector3d& p_W,
                                                  double current_yaw_rad,
                                                  ViewpointId viewpoint) const {
  // Only what a view adds counts (scanned samples weigh nothing), against what the current
  // view still adds: after its capture, next to nothing.
  // A yaw within half the horizontal FoV of the current one mostly images the same scene
  // again (its cells' edges count whole), so an extra view turns at least that far.
  return Score(map, p_W, current_yaw_rad, viewpoint, current_yaw_rad, 0.0,
               0.5 * camera_.horizontal_fov_rad);
}

ViewAngleSummary ViewAnglePlanner::Score(const OccupancyMap& map, const Eigen::Vector3d& p_W,
                                         double nominal_yaw_rad, ViewpointId viewpoint,
                                         double incumbent_yaw_rad, double scanned_weight,
                                         double min_turn_rad) const {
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
  const double nominal = summary.yaw_rad;
  const double incumbent =
      std::isfinite(incumbent_yaw_rad) ? WrapAngle(incumbent_yaw_rad) : nominal;
  const int n = options_.num_yaws;
  summary.candidate_scores.assign(n, 0.0);
  std::vector<double> yaws(n);
  for (int k = 0; k < n; ++k) yaws[k] = WrapAngle(2.0 * kPi * k / n);

  // The cells the viewpoint being resolved is still counted on for.
  std::vector<char> own(cells_.size(), 0);
  if (viewpoint.is_valid()) {
    for (const RegisteredViewpoint& v : viewpoints_) {
      if (v.id != viewpoint || v.retired) continue;
      for (int c : v.cells) own[c] = 1;
    }
  }

  const double reach = camera_.max_range_m;
  for (size_t c = 0; c < cells_.size(); ++c) {
    const Cell& cell = cells_[c];
    if (IsScanned(cell)) {
      ++summary.scanned_cells;
    } else if (cell.occluded) {
      ++summary.occluded_cells;
    }
    if ((cell.centroid_W - p_W).squaredNorm() > reach * reach) continue;
    if (!CanSeeSomeYaw(p_W, cell.centroid_W, cell.normal_W)) continue;
    ++summary.rays_cast;
    if (LineOfSight(map, p_W, cell) != Sight::kClear) continue;
    ++summary.visible_cells;
    // The cell's unscanned samples that are in sight from here (one ray each): what a view
    // of the cell would add.
    const int scanned = cell.scanned;
    int unscanned = 0;
    for (int m : cell.samples) {
      if (sample_scanned_[m]) continue;
      // A sample that no yaw from here sees (range, incidence, vertical FoV of the sample
      // itself, not of its cell) is no gain: turning cannot scan it.
      if (!CanSeeSomeYaw(p_W, samples_[m].p_W, samples_[m].n_W)) continue;
      ++summary.rays_cast;
      if (LineOfSightTo(map, p_W, samples_[m].p_W, samples_[m].n_W) == Sight::kClear) ++unscanned;
    }
    const double value = UnscannedWeight(cell, own[c] != 0) * static_cast<double>(unscanned) +
                         scanned_weight * static_cast<double>(scanned);
    for (int k = 0; k < n; ++k) {
      if (CheckView(camera_, p_W, yaws[k], cell.centroid_W, cell.normal_W) == ViewCheck::kVisible) {
        summary.candidate_scores[k] += value;
      }
    }
    if (CheckView(camera_, p_W, nominal, cell.centroid_W, cell.normal_W) == ViewCheck::kVisible) {
      summary.nominal_score += value;
    }
    if (CheckView(camera_, p_W, incumbent, cell.centroid_W, cell.normal_W) == ViewCheck::kVisible) {
      summary.incumbent_score += value;
    }
  }

  // The best candidate; among equal ones the closest to the nominal yaw, then the lower index.
  int best_k = -1;
  double best = 0.0;
  double best_offset = 0.0;
  for (int k = 0; k < n; ++k) {
    const double s = summary.candidate_scores[k];
    const double offset = std::abs(WrapAngle(yaws[k] - nominal));
    if (min_turn_rad > 0.0 && std::abs(WrapAngle(yaws[k] - incumbent)) < min_turn_rad) continue;
    if (best_k < 0 || s > best + kScoreEpsilon ||
        (std::abs(s - best) <= kScoreEpsilon && offset < best_offset - 1e-12)) {
      best_k = k;
      best = s;
      best_offset = offset;
    }
  }
  // The incumbent stands unless the best candidate beats it by the switch gain.
  summary.yaw_rad = incumbent;
  summary.score = summary.incumbent_score;
  const double margin =
      std::max(options_.switch_gain * summary.incumbent_score, options_.min_switch_gain);
  if (best_k >= 0 && best > summary.incumbent_score + margin + kScoreEpsilon) {
    summary.yaw_rad = yaws[best_k];
    summary.score = best;
  }
  return summary;
}

int ViewAnglePlanner::scanned_sample_count() const {
  return static_cast<int>(std::count(sample_scanned_.begin(), sample_scanned_.end(), true));
}

int ViewAnglePlanner::pending_cell_count() const {
  return static_cast<int>(
      std::count_if(cells_.begin(), cells_.end(), [](const Cell& c) { return c.pending > 0; }));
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
