#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace vantage {

/// Indexing of a dense, axis-aligned voxel lattice. Cell (i, j, k) covers
/// [origin + (i, j, k) * resolution, origin + (i + 1, j + 1, k + 1) * resolution).
class VoxelLattice {
 public:
  VoxelLattice() = default;
  VoxelLattice(const Eigen::Vector3d& origin_W, double resolution_m, const Eigen::Vector3i& dims);

  /// The smallest lattice of the given resolution that covers [min_W, max_W] with
  /// `padding_cells` extra cells on every side.
  static VoxelLattice Covering(const Eigen::Vector3d& min_W, const Eigen::Vector3d& max_W,
                               double resolution_m, int padding_cells);

  const Eigen::Vector3d& origin_W() const { return origin_W_; }
  double resolution_m() const { return resolution_m_; }
  const Eigen::Vector3i& dims() const { return dims_; }
  int64_t cell_count() const { return int64_t{dims_.x()} * dims_.y() * dims_.z(); }

  bool Contains(const Eigen::Vector3i& c) const {
    return c.x() >= 0 && c.y() >= 0 && c.z() >= 0 && c.x() < dims_.x() && c.y() < dims_.y() &&
           c.z() < dims_.z();
  }
  /// The cell that contains p_W (may lie outside the lattice; check with Contains()).
  Eigen::Vector3i CellOf(const Eigen::Vector3d& p_W) const;
  Eigen::Vector3d CenterOf(const Eigen::Vector3i& c) const {
    return origin_W_ + (c.cast<double>() + Eigen::Vector3d::Constant(0.5)) * resolution_m_;
  }
  int64_t Linear(const Eigen::Vector3i& c) const {
    return (int64_t{c.z()} * dims_.y() + c.y()) * dims_.x() + c.x();
  }
  Eigen::Vector3i Unlinear(int64_t index) const {
    const int64_t x = index % dims_.x();
    const int64_t yz = index / dims_.x();
    return Eigen::Vector3i(static_cast<int>(x), static_cast<int>(yz % dims_.y()),
                           static_cast<int>(yz / dims_.y()));
  }
  /// Half the cell's space diagonal: the farthest any point of a cell is from its centre.
  double half_diagonal_m() const { return 0.8660254037844386 * resolution_m_; }

 private:
  Eigen::Vector3d origin_W_ = Eigen::Vector3d::Zero();
  double resolution_m_ = 1.0;
  Eigen::Vector3i dims_ = Eigen::Vector3i::Zero();
};

/// A dense boolean occupancy grid: a cell is occupied when some surface point lies in it.
class OccupancyGrid {
 public:
  OccupancyGrid() = default;
  explicit OccupancyGrid(const VoxelLattice& lattice)
      : lattice_(lattice), occupied_(static_cast<size_t>(lattice.cell_count()), 0) {}

  const VoxelLattice& lattice() const { return lattice_; }
  /// Marks the cell containing p_W; points outside the lattice are ignored. Returns whether
  /// the point fell inside.
  bool MarkPoint(const Eigen::Vector3d& p_W);
  void Set(const Eigen::Vector3i& c, bool occupied) {
    occupied_[static_cast<size_t>(lattice_.Linear(c))] = occupied ? 1 : 0;
  }
  bool IsOccupied(const Eigen::Vector3i& c) const {
    return occupied_[static_cast<size_t>(lattice_.Linear(c))] != 0;
  }
  bool IsOccupied(int64_t linear) const { return occupied_[static_cast<size_t>(linear)] != 0; }
  int64_t OccupiedCount() const;

  /// Walks the cells a segment passes through (3D DDA, Amanatides & Woo) from `from_W`
  /// towards `to_W`. Returns true when the segment reaches `to_W` without entering an
  /// occupied cell, ignoring cells within `ignore_end_m` of `to_W` (so that a ray aimed at
  /// a surface sample is not blocked by that sample's own voxel). Out-of-lattice cells count
  /// as free.
  bool SegmentIsFree(const Eigen::Vector3d& from_W, const Eigen::Vector3d& to_W,
                     double ignore_end_m) const;

 private:
  VoxelLattice lattice_;
  std::vector<uint8_t> occupied_;
};

/// Exact Euclidean distance transform (Felzenszwalb & Huttenlocher, separable, linear time)
/// of an occupancy grid: for every cell, the distance in metres from its centre to the centre
/// of the nearest occupied cell. Cells are +infinity when the grid has no occupied cell.
std::vector<float> ComputeDistanceTransform(const OccupancyGrid& grid);

}  // namespace vantage
