#include "core/planning/inspection_targets.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include "core/common/angles.h"
#include "core/planning/segmentation.h"

namespace vantage {
namespace {}  // namespace

bool SideIsVisible(const FreeSpace& space, const CameraModel& camera, double standoff_m,
                   const Eigen::Vector3d& p_W, const Eigen::Vector3d& n_W) {
  Eigen::Vector3d horizontal(n_W.x(), n_W.y(), 0.0);
  const bool mostly_vertical_normal = horizontal.norm() < 0.3;
  const double cos_max = std::cos(camera.max_incidence_rad);
  const double near = std::max(space.clearance_m() + 0.1, camera.min_range_m);
  const double distances[] = {near, standoff_m, 0.5 * (standoff_m + camera.max_range_m)};
  const double fan_deg[] = {0.0, 30.0, -30.0, 55.0, -55.0};
  for (double deg : fan_deg) {
    Eigen::Vector3d dir;
    if (mostly_vertical_normal) {
      if (deg != 0.0) continue;
      dir = n_W;
    } else {
      dir =
          Eigen::AngleAxisd(deg * kPi / 180.0, Eigen::Vector3d::UnitZ()) * horizontal.normalized();
    }
    for (double d : distances) {
      if (d > camera.max_range_m) continue;
      Eigen::Vector3d q = p_W + dir * d;
      if (!mostly_vertical_normal)
        q.z() = space.ClampAltitude(p_W.z());
      else
        q.z() = space.ClampAltitude(q.z());
      const Eigen::Vector3d ray = q - p_W;
      const double range = ray.norm();
      if (range < camera.min_range_m || range > camera.max_range_m) continue;
      const double cos_inc = ray.dot(n_W) / range;
      if (cos_inc < cos_max) continue;
      if (!space.IsReachable(q)) continue;
      if (!space.SurfaceVisibleFrom(q, p_W, n_W)) continue;
      return true;
    }
  }
  return false;
}

void FitSegmentBox(const std::vector<Eigen::Vector3d>& p_W, const std::vector<Eigen::Vector3d>& n_W,
                   Segment* segment) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < p_W.size(); ++i) {
    mean += p_W[i];
    normal += n_W[i];
  }
  mean /= double(p_W.size());
  if (normal.norm() < 1e-9) normal = n_W.front();
  normal.normalize();
  Eigen::Vector3d a1 = Eigen::Vector3d::UnitZ() - normal.z() * normal;
  Eigen::Vector3d a0;
  if (a1.norm() > 0.5) {
    // Vertical-ish patch: rows over the height, the linear pattern along the horizontal.
    a1.normalize();
    a0 = a1.cross(normal).normalized();
  } else {
    // Floor or ceiling: principal in-plane direction from PCA.
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (const auto& p : p_W) cov += (p - mean) * (p - mean).transpose();
    const Eigen::Matrix3d proj = Eigen::Matrix3d::Identity() - normal * normal.transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(proj * cov * proj);
    a0 = es.eigenvectors().col(2).normalized();
    a1 = normal.cross(a0).normalized();
  }
  Eigen::Matrix3d axes;
  axes.col(0) = a0;
  axes.col(1) = a1;
  axes.col(2) = normal;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  for (const auto& p : p_W) {
    const Eigen::Vector3d local = axes.transpose() * (p - mean);
    lo = lo.cwiseMin(local);
    hi = hi.cwiseMax(local);
  }
  segment->axes_W = axes;
  segment->extent_m = hi - lo;
  segment->center_W = mean + axes * (0.5 * (lo + hi));
  segment->normal_W = normal;
}

InspectionTargets BuildInspectionTargets(const SurfaceSamples& samples, const FreeSpace& space,
                                         const PlannerOptions& options, ProgressSink* progress) {
  InspectionTargets out;
  const double sin_tol = std::sin(options.vertical_tolerance_rad);
  std::vector<int> subset;
  for (size_t i = 0; i < samples.size(); ++i) {
    const bool vertical = std::abs(samples.n_W[i].z()) <= sin_tol;
    if (options.targets == TargetSurfaces::kAll || vertical) {
      subset.push_back(static_cast<int>(i));
    } else {
      ++out.excluded_samples;
    }
  }
  progress->BeginStage("segmentation", 0);
  const std::vector<std::vector<int>> clusters =
      SegmentSurface(samples, subset, options.sample_spacing_m, options.segmentation);
  progress->EndStage(std::to_string(clusters.size()) + " regions");

  progress->BeginStage("inspected sides", static_cast<int64_t>(subset.size()));
  // Per sample: can its + side (and, for unoriented normals, its - side) be seen?
  std::vector<uint8_t> plus(samples.size(), 0), minus(samples.size(), 0);
  int64_t done = 0;
  for (int i : subset) {
    const auto& p = samples.p_W[static_cast<size_t>(i)];
    const auto& n = samples.n_W[static_cast<size_t>(i)];
    plus[static_cast<size_t>(i)] = SideIsVisible(space, options.camera, options.standoff_m, p, n);
    if (!samples.oriented)
      minus[static_cast<size_t>(i)] =
          SideIsVisible(space, options.camera, options.standoff_m, p, -n);
    if (++done % 4096 == 0) progress->Update(done);
  }

  const int min_side = options.segmentation.min_segment_samples;
  for (const auto& cluster : clusters) {
    int n_plus = 0, n_minus = 0;
    for (int i : cluster) {
      n_plus += plus[static_cast<size_t>(i)];
      n_minus += minus[static_cast<size_t>(i)];
    }
    const int size = static_cast<int>(cluster.size());
    auto side_active = [&](int count) {
      return count > 0 && (count >= min_side || count * 5 >= size);
    };
    const bool use_plus = side_active(n_plus);
    const bool use_minus = side_active(n_minus);
    int covered_by_sides = 0;
    std::vector<int> made;
    for (int side = 0; side < 2; ++side) {
      if ((side == 0 && !use_plus) || (side == 1 && !use_minus)) continue;
      const std::vector<uint8_t>& ok = side == 0 ? plus : minus;
      const double sign = side == 0 ? 1.0 : -1.0;
      std::vector<Eigen::Vector3d> sp, sn;
      Segment seg;
      seg.id = SegmentId(static_cast<int32_t>(out.segments.size()));
      const int seg_index = static_cast<int>(out.segments.size());
      for (int i : cluster) {
        if (!ok[static_cast<size_t>(i)]) continue;
        sp.push_back(samples.p_W[static_cast<size_t>(i)]);
        sn.push_back(sign * samples.n_W[static_cast<size_t>(i)]);
        out.p_W.push_back(sp.back());
        out.n_W.push_back(sn.back());
        out.area_m2.push_back(samples.area_m2[static_cast<size_t>(i)]);
        out.segment.push_back(seg_index);
        seg.area_m2 += samples.area_m2[static_cast<size_t>(i)];
      }
      seg.sample_count = static_cast<int>(sp.size());
      seg.reachable_fraction = double(sp.size()) / size;
      FitSegmentBox(sp, sn, &seg);
      out.segments.push_back(seg);
      made.push_back(seg_index);
      covered_by_sides += static_cast<int>(sp.size());
    }
    if (made.size() == 2) {
      out.segments[static_cast<size_t>(made[0])].opposite =
          out.segments[static_cast<size_t>(made[1])].id;
      out.segments[static_cast<size_t>(made[1])].opposite =
          out.segments[static_cast<size_t>(made[0])].id;
    }
    // Samples seen from no active side.
    for (int i : cluster) {
      const bool seen = (use_plus && plus[static_cast<size_t>(i)]) ||
                        (use_minus && minus[static_cast<size_t>(i)]);
      if (!seen) {
        ++out.unreachable_samples;
        out.unreachable_area_m2 += samples.area_m2[static_cast<size_t>(i)];
      }
    }
    (void)covered_by_sides;
  }
  progress->EndStage(std::to_string(out.segments.size()) + " segments, " +
                     std::to_string(out.size()) + " target samples, " +
                     std::to_string(out.unreachable_samples) + " not visible from free space");
  return out;
}

}  // namespace vantage
