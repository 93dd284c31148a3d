#include "core/geometry/voxel_grid.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace vantage {

VoxelLattice::VoxelLattice(const Eigen::Vector3d& origin_W, double resolution_m,
                           const Eigen::Vector3i& dims)
    : origin_W_(origin_W), resolution_m_(resolution_m), dims_(dims) {}

VoxelLattice VoxelLattice::Covering(const Eigen::Vector3d& min_W, const Eigen::Vector3d& max_W,
                                    double resolution_m, int padding_cells) {
  const Eigen::Vector3d origin = min_W - Eigen::Vector3d::Constant(padding_cells * resolution_m);
  Eigen::Vector3i dims;
  for (int a = 0; a < 3; ++a) {
    const double span = max_W[a] - min_W[a];
    dims[a] = static_cast<int>(std::floor(span / resolution_m)) + 1 + 2 * padding_cells;
  }
  return VoxelLattice(origin, resolution_m, dims);
}

Eigen::Vector3i VoxelLattice::CellOf(const Eigen::Vector3d& p_W) const {
  const Eigen::Vector3d q = (p_W - origin_W_) / resolution_m_;
  return Eigen::Vector3i(static_cast<int>(std::floor(q.x())), static_cast<int>(std::floor(q.y())),
                         static_cast<int>(std::floor(q.z())));
}

bool OccupancyGrid::MarkPoint(const Eigen::Vector3d& p_W) {
  const Eigen::Vector3i c = lattice_.CellOf(p_W);
  if (!lattice_.Contains(c)) return false;
  Set(c, true);
  return true;
}

int64_t OccupancyGrid::OccupiedCount() const {
  return std::count(occupied_.begin(), occupied_.end(), uint8_t{1});
}

bool OccupancyGrid::SegmentIsFree(const Eigen::Vector3d& from_W, const Eigen::Vector3d& to_W,
                                  double ignore_end_m) const {
  const Eigen::Vector3d d = to_W - from_W;
  const double length = d.norm();
  if (length <= 0.0) return true;
  const double stop_t = std::max(0.0, (length - ignore_end_m) / length);
  const double res = lattice_.resolution_m();
  const Eigen::Vector3d q = (from_W - lattice_.origin_W()) / res;
  Eigen::Vector3i c(static_cast<int>(std::floor(q.x())), static_cast<int>(std::floor(q.y())),
                    static_cast<int>(std::floor(q.z())));
  int step[3];
  double t_max[3], t_delta[3];
  constexpr double kInf = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    const double dir = d[a] / res;
    if (dir > 0) {
      step[a] = 1;
      t_max[a] = (std::floor(q[a]) + 1.0 - q[a]) / dir;
      t_delta[a] = 1.0 / dir;
    } else if (dir < 0) {
      step[a] = -1;
      t_max[a] = (q[a] - std::floor(q[a])) / -dir;
      t_delta[a] = -1.0 / dir;
    } else {
      step[a] = 0;
      t_max[a] = kInf;
      t_delta[a] = kInf;
    }
  }
  double t = 0.0;
  while (t <= stop_t) {
    if (lattice_.Contains(c) && IsOccupied(c)) return false;
    int a = 0;
    if (t_max[1] < t_max[a]) a = 1;
    if (t_max[2] < t_max[a]) a = 2;
    t = t_max[a];
    if (t > stop_t) break;
    c[a] += step[a];
    t_max[a] += t_delta[a];
  }
  return true;
}

namespace {

// 1D squared distance transform of f (length n) into d, Felzenszwalb & Huttenlocher 2012.
void DistanceTransform1d(const float* f, int n, float* d, int* v, float* z) {
  constexpr float kInf = std::numeric_limits<float>::infinity();
  int k = 0;
  v[0] = 0;
  z[0] = -kInf;
  z[1] = kInf;
  int first = -1;
  for (int q = 0; q < n; ++q) {
    if (f[q] < kInf) {
      first = q;
      break;
    }
  }
  if (first < 0) {
    std::fill(d, d + n, kInf);
    return;
  }
  v[0] = first;
  for (int q = first + 1; q < n; ++q) {
    if (!(f[q] < kInf)) continue;
    float s;
    while (true) {
      const int p = v[k];
      s = ((f[q] + float(q) * q) - (f[p] + float(p) * p)) / (2.0f * (q - p));
      if (s <= z[k]) {
        --k;
        if (k < 0) break;
      } else {
        break;
      }
    }
    ++k;
    v[k] = q;
    z[k] = s;
    z[k + 1] = kInf;
  }
  k = 0;
  for (int q = 0; q < n; ++q) {
    while (z[k + 1] < q) ++k;
    const float diff = float(q - v[k]);
    d[q] = diff * diff + f[v[k]];
  }
}

}  // namespace

std::vector<float> ComputeDistanceTransform(const OccupancyGrid& grid) {
  const VoxelLattice& lat = grid.lattice();
  const Eigen::Vector3i dims = lat.dims();
  const size_t total = static_cast<size_t>(lat.cell_count());
  constexpr float kInf = std::numeric_limits<float>::infinity();
  std::vector<float> sq(total);
  for (size_t i = 0; i < total; ++i) {
    sq[i] = grid.IsOccupied(static_cast<int64_t>(i)) ? 0.0f : kInf;
  }
  const int max_dim = dims.maxCoeff();
  std::vector<float> f(max_dim), d(max_dim), z(max_dim + 1);
  std::vector<int> v(max_dim);
  const int64_t sx = 1, sy = dims.x(), sz = int64_t{dims.x()} * dims.y();
  auto pass = [&](int axis_len, int64_t stride, int64_t count_a, int64_t stride_a, int64_t count_b,
                  int64_t stride_b) {
    for (int64_t b = 0; b < count_b; ++b) {
      for (int64_t a = 0; a < count_a; ++a) {
        const int64_t base = a * stride_a + b * stride_b;
        for (int i = 0; i < axis_len; ++i) f[i] = sq[static_cast<size_t>(base + i * stride)];
        DistanceTransform1d(f.data(), axis_len, d.data(), v.data(), z.data());
        for (int i = 0; i < axis_len; ++i) sq[static_cast<size_t>(base + i * stride)] = d[i];
      }
    }
  };
  pass(dims.x(), sx, dims.y(), sy, dims.z(), sz);
  pass(dims.y(), sy, dims.x(), sx, dims.z(), sz);
  pass(dims.z(), sz, dims.x(), sx, dims.y(), sy);
  const float res = static_cast<float>(lat.resolution_m());
  for (float& s : sq) s = std::sqrt(s) * res;
  return sq;
}

}  // namespace vantage
