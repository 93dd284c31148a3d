#include "core/sim/coverage.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <thread>
#include <unordered_map>

#include "core/common/angles.h"
#include "core/geometry/camera_view.h"

namespace vantage {
namespace {

bool Positive(double v) { return v > 0.0 && std::isfinite(v); }

// Spatial hash of sample indices in cubes of edge `cell_m`.
class SampleBuckets {
 public:
  SampleBuckets(double cell_m) : cell_m_(cell_m) {}
  void Add(const Eigen::Vector3d& p, int index) { cells_[Key(Cell(p))].push_back(index); }
  // Calls fn(index) for every sample in the cells overlapping the cube of half edge r around p.
  template <typename Fn>
  void ForEachNear(const Eigen::Vector3d& p, double r, Fn fn) const {
    const Eigen::Vector3i lo = Cell(p - Eigen::Vector3d::Constant(r));
    const Eigen::Vector3i hi = Cell(p + Eigen::Vector3d::Constant(r));
    for (int x = lo.x(); x <= hi.x(); ++x)
      for (int y = lo.y(); y <= hi.y(); ++y)
        for (int z = lo.z(); z <= hi.z(); ++z) {
          const auto it = cells_.find(Key(Eigen::Vector3i(x, y, z)));
          if (it == cells_.end()) continue;
          for (int i : it->second) fn(i);
        }
  }

 private:
  Eigen::Vector3i Cell(const Eigen::Vector3d& p) const {
    return Eigen::Vector3i(static_cast<int>(std::floor(p.x() / cell_m_)),
                           static_cast<int>(std::floor(p.y() / cell_m_)),
                           static_cast<int>(std::floor(p.z() / cell_m_)));
  }
  static int64_t Key(const Eigen::Vector3i& c) {
    return ((static_cast<int64_t>(c.x()) + (1 << 20)) << 42) |
           ((static_cast<int64_t>(c.y()) + (1 << 20)) << 21) |
           (static_cast<int64_t>(c.z()) + (1 << 20));
  }
  double cell_m_;
  std::unordered_map<int64_t, std::vector<int>> cells_;
};

// Unit directions spread evenly (Fibonacci spiral) over the cap of half angle `half_angle_rad`
// around +z.
std::vector<Eigen::Vector3d> CapDirections(int count, double half_angle_rad) {
  std::vector<Eigen::Vector3d> dirs;
  const double golden = kPi * (3.0 - std::sqrt(5.0));
  const double c_min = std::cos(half_angle_rad);
  for (int k = 0; k < count; ++k) {
    const double z = 1.0 - (1.0 - c_min) * (k + 0.5) / count;
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    const double phi = golden * k;
    dirs.emplace_back(r * std::cos(phi), r * std::sin(phi), z);
  }
  return dirs;
}

Eigen::Matrix3d FrameAround(const Eigen::Vector3d& n) {
  const Eigen::Vector3d a =
      std::abs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d u = n.cross(a).normalized();
  const Eigen::Vector3d v = n.cross(u);
  Eigen::Matrix3d m;
  m << u, v, n;
  return m;
}

// The free-space lattice flooded from the start.
class FreeSpace {
 public:
  FreeSpace(const World& world, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
            double voxel_m, double radius_m)
      : world_(world), lo_(lo), voxel_m_(voxel_m), radius_m_(radius_m) {
    for (int k = 0; k < 3; ++k) {
      dims_[k] = std::max(1, static_cast<int>(std::ceil((hi[k] - lo[k]) / voxel_m)));
    }
    state_.assign(static_cast<size_t>(dims_[0]) * dims_[1] * dims_[2], kUnknown);
  }

  // Floods from p; returns false when p's voxel is outside or not free.
  bool Flood(const Eigen::Vector3d& p) {
    Eigen::Vector3i c;
    if (!CellOf(p, &c) || !Free(c)) return false;
    std::deque<Eigen::Vector3i> queue;
    state_[Index(c)] = kReached;
    queue.push_back(c);
    ++reached_;
    while (!queue.empty()) {
      const Eigen::Vector3i cur = queue.front();
      queue.pop_front();
      for (int k = 0; k < 6; ++k) {
        Eigen::Vector3i nb = cur;
        nb[k / 2] += (k % 2) ? 1 : -1;
        if ((nb.array() < 0).any() || nb.x() >= dims_[0] || nb.y() >= dims_[1] ||
            nb.z() >= dims_[2]) {
          continue;
        }
        if (!Free(nb) || state_[Index(nb)] == kReached) continue;
        // The step between two free centres must not cross the reference surface.
        if (!world_.SegmentIsFree(Center(cur), Center(nb), 0.0, kLayerReference, 0.0)) continue;
        state_[Index(nb)] = kReached;
        ++reached_;
        queue.push_back(nb);
      }
    }
    return true;
  }

  bool Reached(const Eigen::Vector3d& p) const {
    Eigen::Vector3i c;
    return CellOf(p, &c) && state_[Index(c)] == kReached;
  }
  int reached() const { return reached_; }

 private:
  enum : uint8_t { kUnknown = 0, kFree = 1, kBlocked = 2, kReached = 3 };
  size_t Index(const Eigen::Vector3i& c) const {
    return (static_cast<size_t>(c.z()) * dims_[1] + c.y()) * dims_[0] + c.x();
  }
  Eigen::Vector3d Center(const Eigen::Vector3i& c) const {
    return lo_ + voxel_m_ * (c.cast<double>() + Eigen::Vector3d::Constant(0.5));
  }
  bool CellOf(const Eigen::Vector3d& p, Eigen::Vector3i* c) const {
    for (int k = 0; k < 3; ++k) {
      const double f = (p[k] - lo_[k]) / voxel_m_;
      if (!(f >= 0.0) || f >= dims_[k]) return false;
      (*c)[k] = static_cast<int>(f);
    }
    return true;
  }
  bool Free(const Eigen::Vector3i& c) {
    uint8_t& s = state_[Index(c)];
    if (s == kUnknown) {
      s = world_.Distance(Center(c), 0.0, kLayerReference).distance_m >= radius_m_ ? kFree
                                                                                   : kBlocked;
    }
    return s != kBlocked;
  }

  const World& world_;
  Eigen::Vector3d lo_;
  double voxel_m_;
  double radius_m_;
  int dims_[3];
  std::vector<uint8_t> state_;
  int reached_ = 0;
};

}  // namespace

Status CoverageOptions::Validate() const {
  if (!Positive(sample_spacing_m)) return Status::InvalidArgument("sample_spacing_m must be > 0");
  if (!Positive(free_voxel_m)) return Status::InvalidArgument("free_voxel_m must be > 0");
  if (!(body_radius_m >= 0.0) || !std::isfinite(body_radius_m)) {
    return Status::InvalidArgument("body_radius_m must be finite and >= 0");
  }
  if (target_rays < 1) return Status::InvalidArgument("target_rays must be >= 1");
  if (max_abs_normal_z && !(*max_abs_normal_z >= 0.0 && *max_abs_normal_z <= 1.0)) {
    return Status::InvalidArgument("max_abs_normal_z must be in [0, 1]");
  }
  if (!(flush_tolerance_m >= 0.0) || !std::isfinite(flush_tolerance_m)) {
    return Status::InvalidArgument("flush_tolerance_m must be finite and >= 0");
  }
  if (threads < 1 || threads > 64) return Status::InvalidArgument("threads must be in 1 .. 64");
  if (zbuffer_width_px < 1) return Status::InvalidArgument("zbuffer_width_px must be >= 1");
  if (zbuffer_height_px < 1) return Status::InvalidArgument("zbuffer_height_px must be >= 1");
  if (!(zbuffer_tolerance_m >= 0.0) || !std::isfinite(zbuffer_tolerance_m)) {
    return Status::InvalidArgument("zbuffer_tolerance_m must be finite and >= 0");
  }
  return Status::Ok();
}

std::vector<CoverageSample> SampleReferenceSurface(const World& world, double spacing_m) {
  std::vector<CoverageSample> samples;
  const auto& v = world.vertices_W();
  for (size_t t = 0; t < world.triangles().size(); ++t) {
    const Eigen::Vector3i& tri = world.triangles()[t];
    const Eigen::Vector3d n = (v[tri[1]] - v[tri[0]]).cross(v[tri[2]] - v[tri[0]]);
    if (!(n.norm() > 0.0)) continue;
    // Grid from the corner with the largest angle (opposite the longest edge), along its edges.
    int corner = 0;
    double longest = -1.0;
    for (int k = 0; k < 3; ++k) {
      const double l = (v[tri[(k + 2) % 3]] - v[tri[(k + 1) % 3]]).norm();
      if (l > longest) {
        longest = l;
        corner = k;
      }
    }
    const Eigen::Vector3d o = v[tri[corner]];
    const Eigen::Vector3d e1 = v[tri[(corner + 1) % 3]] - o;
    const Eigen::Vector3d e2 = v[tri[(corner + 2) % 3]] - o;
    const int n1 = std::max(1, static_cast<int>(std::ceil(e1.norm() / spacing_m)));
    const int n2 = std::max(1, static_cast<int>(std::ceil(e2.norm() / spacing_m)));
    const size_t before = samples.size();
    for (int i = 0; i < n1; ++i) {
      for (int j = 0; j < n2; ++j) {
        const double a = (i + 0.5) / n1, b = (j + 0.5) / n2;
        // Strictly inside: a centre on the diagonal would be shared with the other half of a
        // rectangle and counted twice.
        if (a + b >= 1.0 - 1e-12) continue;
        samples.push_back({o + a * e1 + b * e2, n.normalized(), static_cast<int>(t)});
      }
    }
    // A triangle too small for any cell centre still gets its centroid.
    if (samples.size() == before) {
      samples.push_back({o + (e1 + e2) / 3.0, n.normalized(), static_cast<int>(t)});
    }
  }
  return samples;
}

CoverageTargets FindCoverageTargets(const World& world, const std::vector<CoverageSample>& samples,
                                    const Eigen::Vector3d& start_W, const CameraModel& camera,
                                    const CoverageOptions& options) {
  CoverageTargets targets;
  targets.is_target.assign(samples.size(), 0);
  targets.side_n_W.resize(samples.size());
  for (size_t i = 0; i < samples.size(); ++i) targets.side_n_W[i] = samples[i].n_W;
  Eigen::Vector3d lo = world.map_min_W();
  Eigen::Vector3d hi = world.map_max_W();
  if (world.has_floor()) lo.z() = std::max(lo.z(), 0.0);
  if (world.ceiling_z_m()) hi.z() = *world.ceiling_z_m();
  if ((hi - lo).minCoeff() <= 0.0) return targets;
  FreeSpace free(world, lo, hi, options.free_voxel_m, options.body_radius_m);
  targets.start_free = free.Flood(start_W);
  targets.reachable_voxels = free.reached();
  if (!targets.start_free) return targets;
  const std::vector<Eigen::Vector3d> cap =
      CapDirections(options.target_rays, camera.max_incidence_rad);
  const double step = 0.5 * options.free_voxel_m;
  for (size_t i = 0; i < samples.size(); ++i) {
    if (options.max_abs_normal_z && std::abs(samples[i].n_W.z()) > *options.max_abs_normal_z) {
      ++targets.other_surface_samples;
      continue;
    }
    for (int side = 0; side < 2 && !targets.is_target[i]; ++side) {
      const Eigen::Vector3d n = side == 0 ? samples[i].n_W : Eigen::Vector3d(-samples[i].n_W);
      const Eigen::Matrix3d frame = FrameAround(n);
      const Eigen::Vector3d o = samples[i].p_W + 1e-4 * n;
      for (const Eigen::Vector3d& c : cap) {
        const Eigen::Vector3d d = frame * c;
        const auto hit = world.CastRay(o, d, camera.max_range_m, 0.0, kLayerReference);
        const double s_max = hit ? hit->distance_m : camera.max_range_m;
        bool found = false;
        for (double s = std::max(step, camera.min_range_m); s < s_max; s += step) {
          if (free.Reached(o + s * d)) {
            found = true;
            break;
          }
        }
        if (found) {
          targets.is_target[i] = 1;
          targets.side_n_W[i] = n;
          ++targets.target_count;
          break;
        }
      }
    }
  }
  return targets;
}

CoverageResult EvaluateCoverage(const World& world, const std::vector<CoverageSample>& samples,
                                const CoverageTargets& targets,
                                const std::vector<CameraFrame>& frames, const CameraModel& camera,
                                const CoverageOptions& options) {
  CoverageResult result;
  result.state.assign(samples.size(), SampleState::kNotTarget);
  const double cell = std::max(0.5, camera.max_range_m / 4.0);
  SampleBuckets open(cell), all(cell);
  for (size_t i = 0; i < samples.size(); ++i) {
    all.Add(samples[i].p_W, static_cast<int>(i));
    if (!targets.is_target[i]) continue;
    ++result.target_samples;
    bool excluded = false;
    for (const OrientedBox& box : world.static_boxes()) {
      if (DistanceToBox(box, samples[i].p_W) <= options.flush_tolerance_m) excluded = true;
    }
    if (excluded) {
      result.state[i] = SampleState::kExcluded;
      ++result.excluded_samples;
    } else {
      result.state[i] = SampleState::kUncovered;
      open.Add(samples[i].p_W, static_cast<int>(i));
    }
  }
  const double tan_h = std::tan(0.5 * camera.horizontal_fov_rad);
  const double tan_v = std::tan(0.5 * camera.vertical_fov_rad);
  const int w = options.zbuffer_width_px, h = options.zbuffer_height_px;
  // Which samples some frame covers, and which win some frame's z-buffer: unions over the
  // frames, so the frames are split between threads (blocks dealt round-robin) and each
  // thread's flags are OR-ed; the result does not depend on the thread count.
  const auto evaluate = [&](int thread, int threads, std::vector<uint8_t>* covered,
                            std::vector<uint8_t>* zseen) {
    std::vector<float> zbuf(static_cast<size_t>(w) * h);
    constexpr size_t kBlock = 32;
    for (size_t block = static_cast<size_t>(thread) * kBlock; block < frames.size();
         block += static_cast<size_t>(threads) * kBlock) {
      for (size_t k = block; k < std::min(frames.size(), block + kBlock); ++k) {
        const CameraFrame& f = frames[k];
        open.ForEachNear(f.p_W, camera.max_range_m, [&](int i) {
          if ((*covered)[i]) return;
          if (!SeesPoint(camera, f.p_W, f.yaw_rad, samples[i].p_W, targets.side_n_W[i])) return;
          if (!world.SegmentIsFree(f.p_W, samples[i].p_W, f.t_s, kLayerAll, 1e-3)) return;
          (*covered)[i] = 1;
        });
        // FC-Planner-style z-buffer over all samples.
        const double cy = std::cos(f.yaw_rad), sy = std::sin(f.yaw_rad);
        const double cp = std::cos(camera.pitch_rad), sp = std::sin(camera.pitch_rad);
        const Eigen::Vector3d fwd(cp * cy, cp * sy, sp), left(-sy, cy, 0.0),
            up(-sp * cy, -sp * sy, cp);
        std::fill(zbuf.begin(), zbuf.end(), std::numeric_limits<float>::infinity());
        auto project = [&](int i, int* px, double* depth) {
          const Eigen::Vector3d d = samples[i].p_W - f.p_W;
          const double range = d.norm();
          if (range < camera.min_range_m || range > camera.max_range_m) return false;
          const double x = d.dot(fwd);
          if (x <= 0.0) return false;
          const double u = -d.dot(left) / (x * tan_h), v = -d.dot(up) / (x * tan_v);
          if (std::abs(u) > 1.0 || std::abs(v) > 1.0) return false;
          const int col = std::min(w - 1, static_cast<int>((u + 1.0) * 0.5 * w));
          const int row = std::min(h - 1, static_cast<int>((v + 1.0) * 0.5 * h));
          *px = row * w + col;
          *depth = x;
          return true;
        };
        all.ForEachNear(f.p_W, camera.max_range_m, [&](int i) {
          int px;
          double depth;
          if (project(i, &px, &depth)) zbuf[px] = std::min(zbuf[px], static_cast<float>(depth));
        });
        all.ForEachNear(f.p_W, camera.max_range_m, [&](int i) {
          if ((*zseen)[i] || result.state[i] < SampleState::kUncovered) return;
          int px;
          double depth;
          if (project(i, &px, &depth) && depth <= zbuf[px] + options.zbuffer_tolerance_m) {
            (*zseen)[i] = 1;
          }
        });
      }
    }
  };
  const int threads = std::max(1, options.threads);
  std::vector<std::vector<uint8_t>> covered(threads, std::vector<uint8_t>(samples.size(), 0));
  std::vector<std::vector<uint8_t>> seen(threads, std::vector<uint8_t>(samples.size(), 0));
  {
    std::vector<std::thread> workers;
    for (int t = 1; t < threads; ++t) {
      workers.emplace_back(evaluate, t, threads, &covered[t], &seen[t]);
    }
    evaluate(0, threads, &covered[0], &seen[0]);
    for (std::thread& worker : workers) worker.join();
  }
  std::vector<uint8_t> zseen(samples.size(), 0);
  for (size_t i = 0; i < samples.size(); ++i) {
    for (int t = 0; t < threads; ++t) {
      zseen[i] |= seen[t][i];
      if (covered[t][i] && result.state[i] == SampleState::kUncovered) {
        result.state[i] = SampleState::kCovered;
        ++result.covered_samples;
      }
    }
  }
  for (size_t i = 0; i < samples.size(); ++i) result.zbuffer_covered_samples += zseen[i];
  const int denom = result.target_samples - result.excluded_samples;
  if (denom > 0) {
    result.coverage = static_cast<double>(result.covered_samples) / denom;
    result.zbuffer_coverage = static_cast<double>(result.zbuffer_covered_samples) / denom;
  }
  return result;
}

}  // namespace vantage
