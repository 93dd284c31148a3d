#include "core/planning/free_space.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace vantage {
namespace {

// The largest planning grid a plan may build (docs/planner.md, "Memory").
// 72 bytes per cell is the whole plan's peak memory per grid cell, measured on square rooms
// 60-240 m wide: the grid's own arrays and what scales with them.
constexpr int64_t kMaxPlanningGridCells = 50000000;
constexpr double kPlanningGridBytesPerCell = 72.0;

std::string FormatPoint(const Eigen::Vector3d& p) {
  char buf[96];
  std::snprintf(buf, sizeof(buf), "(%.2f, %.2f, %.2f)", p.x(), p.y(), p.z());
  return buf;
}

}  // namespace

Status FreeSpace::Build(const std::vector<Eigen::Vector3d>& obstacle_points_W,
                        const Eigen::Vector3d& map_min_W, const Eigen::Vector3d& map_max_W,
                        const PlannerOptions& options, std::unique_ptr<FreeSpace>* out) {
  std::unique_ptr<FreeSpace> fs(new FreeSpace);
  const double floor_z = options.floor_z_m.value_or(map_min_W.z());
  const double ceiling_z = options.ceiling_z_m.value_or(map_max_W.z());
  fs->clearance_m_ = options.limits.clearance_m();
  const double pad = options.bounds_margin_m;
  fs->bounds_min_W_ = Eigen::Vector3d(map_min_W.x() - pad, map_min_W.y() - pad, floor_z);
  fs->bounds_max_W_ = Eigen::Vector3d(map_max_W.x() + pad, map_max_W.y() + pad, ceiling_z);
  fs->altitude_min_m_ = options.altitude_min_m.value_or(floor_z + options.floor_clearance_m);
  fs->altitude_max_m_ = options.altitude_max_m.value_or(ceiling_z - fs->clearance_m_);
  if (!(fs->altitude_min_m_ < fs->altitude_max_m_)) {
    return Status::Infeasible("the altitude band is empty: floor " + std::to_string(floor_z) +
                              " m, ceiling " + std::to_string(ceiling_z) + " m, clearance " +
                              std::to_string(fs->clearance_m_) +
                              " m; set altitude_min_m/altitude_max_m or a lower drone_radius_m");
  }

  // Planning lattice over the bounds; no padding: the geofence is the map's box.
  const double res = options.grid_resolution_m;
  const VoxelLattice lattice = VoxelLattice::Covering(fs->bounds_min_W_, fs->bounds_max_W_, res, 0);
  // The memory bound (docs/planner.md, "Memory"): refused before anything is allocated.
  if (lattice.cell_count() > kMaxPlanningGridCells) {
    const Eigen::Vector3d size = fs->bounds_max_W_ - fs->bounds_min_W_;
    char text[320];
    std::snprintf(text, sizeof(text),
                  "the planning grid over %.0f x %.0f x %.1f m at grid_resolution_m %.2f would "
                  "have %.3g cells, more than the %.3g (about %.0f GB) a plan may use; set a "
                  "coarser grid_resolution_m, or crop the map to the part to inspect",
                  size.x(), size.y(), size.z(), res, static_cast<double>(lattice.cell_count()),
                  static_cast<double>(kMaxPlanningGridCells),
                  static_cast<double>(kMaxPlanningGridCells) * kPlanningGridBytesPerCell / 1e9);
    return Status::InvalidArgument(text);
  }
  OccupancyGrid occupancy(lattice);
  for (const auto& p : obstacle_points_W) occupancy.MarkPoint(p);
  const std::vector<float> edt = ComputeDistanceTransform(occupancy);
  fs->obstacles_ = std::make_unique<PointIndex>(obstacle_points_W);
  const double c = fs->clearance_m_;
  const double h = lattice.half_diagonal_m();
  std::vector<uint8_t> flyable(static_cast<size_t>(lattice.cell_count()), 0);
  for (int64_t i = 0; i < lattice.cell_count(); ++i) {
    const Eigen::Vector3d center = lattice.CenterOf(lattice.Unlinear(i));
    if (center.z() < fs->altitude_min_m_ || center.z() > fs->altitude_max_m_) continue;
    if (center.x() < fs->bounds_min_W_.x() || center.x() > fs->bounds_max_W_.x() ||
        center.y() < fs->bounds_min_W_.y() || center.y() > fs->bounds_max_W_.y()) {
      continue;
    }
    const double d = edt[static_cast<size_t>(i)];
    if (d >= c + h) {
      flyable[static_cast<size_t>(i)] = 1;
    } else if (d >= c - h) {
      flyable[static_cast<size_t>(i)] = fs->obstacles_->NearestDistance(center) >= c ? 1 : 0;
    }
  }
  fs->graph_ = std::make_unique<FlightGraph>(lattice, std::move(flyable));
  fs->labels_ = fs->graph_->ComponentLabels();

  // The start: given, or the cell nearest the map centre in the largest free region.
  Eigen::Vector3i start_cell = Eigen::Vector3i::Zero();
  if (options.start_p_W) {
    start_cell = lattice.CellOf(*options.start_p_W);
    if (!fs->graph_->IsFlyable(start_cell) ||
        fs->obstacles_->NearestDistance(*options.start_p_W) < c) {
      const double d = fs->obstacles_->NearestDistance(*options.start_p_W);
      std::string why;
      if (options.start_p_W->z() < fs->altitude_min_m_ ||
          options.start_p_W->z() > fs->altitude_max_m_)
        why = "it is outside the altitude band [" + std::to_string(fs->altitude_min_m_) + ", " +
              std::to_string(fs->altitude_max_m_) + "] m";
      else if (!lattice.Contains(start_cell))
        why = "it is outside the map's bounds";
      else
        why = "it is " + std::to_string(d) +
              " m from the nearest surface, less than the clearance " + std::to_string(c) +
              " m (inside or too close to an obstacle)";
      return Status::Infeasible("start " + FormatPoint(*options.start_p_W) +
                                " is not free: " + why + "; choose another --start");
    }
    fs->start_p_W_ = *options.start_p_W;
  } else {
    std::vector<int64_t> sizes;
    for (int32_t l : fs->labels_) {
      if (l < 0) continue;
      if (static_cast<size_t>(l) >= sizes.size()) sizes.resize(static_cast<size_t>(l) + 1, 0);
      ++sizes[static_cast<size_t>(l)];
    }
    if (sizes.empty()) {
      return Status::Infeasible(
          "no free space: every cell of the flight volume is within the clearance of a surface "
          "or outside the altitude band; check the units of the map and drone_radius_m");
    }
    const int32_t biggest =
        static_cast<int32_t>(std::max_element(sizes.begin(), sizes.end()) - sizes.begin());
    Eigen::Vector3d centre = 0.5 * (fs->bounds_min_W_ + fs->bounds_max_W_);
    centre.z() = std::clamp(1.0 + floor_z, fs->altitude_min_m_, fs->altitude_max_m_);
    double best = std::numeric_limits<double>::infinity();
    for (int64_t i = 0; i < lattice.cell_count(); ++i) {
      if (fs->labels_[static_cast<size_t>(i)] != biggest) continue;
      const double d = (lattice.CenterOf(lattice.Unlinear(i)) - centre).squaredNorm();
      if (d < best) {
        best = d;
        start_cell = lattice.Unlinear(i);
      }
    }
    fs->start_p_W_ = lattice.CenterOf(start_cell);
  }
  fs->start_label_ = fs->labels_[static_cast<size_t>(lattice.Linear(start_cell))];
  fs->reachable_cells_ = std::count(fs->labels_.begin(), fs->labels_.end(), fs->start_label_);

  // The layers that hold reachable cells, and the band that ClampAltitude() clamps into.
  int lowest_layer = std::numeric_limits<int>::max();
  int highest_layer = std::numeric_limits<int>::min();
  for (int64_t i = 0; i < lattice.cell_count(); ++i) {
    if (fs->labels_[static_cast<size_t>(i)] != fs->start_label_) continue;
    const int layer = lattice.Unlinear(i).z();
    lowest_layer = std::min(lowest_layer, layer);
    highest_layer = std::max(highest_layer, layer);
  }
  const auto layer_centre_z = [&](int layer) {
    return lattice.CenterOf(Eigen::Vector3i(0, 0, layer)).z();
  };
  const auto layer_of = [&](double z) {
    return lattice.CellOf(Eigen::Vector3d(lattice.origin_W().x(), lattice.origin_W().y(), z)).z();
  };
  fs->reachable_altitude_min_m_ = layer_of(fs->altitude_min_m_) < lowest_layer
                                      ? layer_centre_z(lowest_layer)
                                      : fs->altitude_min_m_;
  fs->reachable_altitude_max_m_ = layer_of(fs->altitude_max_m_) > highest_layer
                                      ? layer_centre_z(highest_layer)
                                      : fs->altitude_max_m_;

  // Occlusion grid: finer, over the same bounds with a cell of padding.
  const double occ_res = std::max(0.05, std::min(options.sample_spacing_m, 0.1));
  fs->occlusion_ = OccupancyGrid(VoxelLattice::Covering(map_min_W, map_max_W, occ_res, 1));
  for (const auto& p : obstacle_points_W) fs->occlusion_.MarkPoint(p);
  *out = std::move(fs);
  return Status::Ok();
}

bool FreeSpace::IsReachable(const Eigen::Vector3d& p_W) const {
  const Eigen::Vector3i cell = graph_->lattice().CellOf(p_W);
  if (!graph_->IsFlyable(cell)) return false;
  return labels_[static_cast<size_t>(graph_->lattice().Linear(cell))] == start_label_;
}

bool FreeSpace::IsValidPose(const Eigen::Vector3d& p_W) const {
  if (p_W.z() < altitude_min_m_ || p_W.z() > altitude_max_m_) return false;
  if (!IsReachable(p_W)) return false;
  return obstacles_->NearestDistance(p_W) >= clearance_m_;
}

bool FreeSpace::SurfaceVisibleFrom(const Eigen::Vector3d& p_W, const Eigen::Vector3d& q_W,
                                   const Eigen::Vector3d& n_W) const {
  const Eigen::Vector3d ray = p_W - q_W;
  const double range = ray.norm();
  if (range <= 0.0) return true;
  const double cos_incidence = std::max(0.2, std::abs(ray.dot(n_W)) / range);
  const double offset = kSurfaceOffsetCells * occlusion_.lattice().resolution_m();
  return occlusion_.SegmentIsFree(p_W, q_W, std::min(1.0, offset / cos_incidence));
}

double FreeSpace::ClampAltitude(double z) const {
  return std::clamp(z, reachable_altitude_min_m_, reachable_altitude_max_m_);
}

}  // namespace vantage
