#include "core/planning/viewpoint_generation.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "core/geometry/camera_view.h"

namespace vantage {

namespace {
// Samples whose normals are within 35 deg of a group's first normal share a viewpoint.
constexpr double kGroupCos = 0.8191520442889918;
}  // namespace

ViewpointSteps ComputeViewpointSteps(const PlannerOptions& options) {
  const double d = options.standoff_m;
  const double width = 2.0 * d * std::tan(0.5 * options.camera.horizontal_fov_rad);
  const double height = 2.0 * d * std::tan(0.5 * options.camera.vertical_fov_rad);
  ViewpointSteps steps;
  steps.along_m = options.fixed_step_horizontal_m.value_or(width * (1.0 - options.overlap));
  steps.across_m = options.fixed_step_vertical_m.value_or(height * (1.0 - options.overlap));
  return steps;
}

bool PlaceViewpoint(const FreeSpace& space, const PlannerOptions& options,
                    const Eigen::Vector3d& q_W, const Eigen::Vector3d& n_W, double distance_m,
                    Eigen::Vector3d* p_W, double* yaw_rad, std::string* why_not) {
  const CameraModel& cam = options.camera;
  Eigen::Vector3d dir(n_W.x(), n_W.y(), 0.0);
  if (dir.norm() < 1e-6) {
    *why_not = "the surface faces straight up or down; the camera turns in yaw only";
    return false;
  }
  dir.normalize();
  // Altitude that centres the target in a pitched camera's view.
  const double res = space.graph().lattice().resolution_m();
  const double lo = std::max(cam.min_range_m, space.clearance_m());
  const double hi = 0.95 * cam.max_range_m;
  std::vector<double> distances{distance_m};
  for (int k = 1; k < 64; ++k) {
    const double nearer = distance_m - k * res, farther = distance_m + k * res;
    if (nearer < lo && farther > hi) break;
    if (nearer >= lo) distances.push_back(nearer);
    if (farther <= hi) distances.push_back(farther);
  }
  const double dz_step = std::max(res, 0.25);
  const double altitude_offsets[] = {0.0, dz_step, -dz_step, 2 * dz_step, -2 * dz_step};
  bool any_free = false;
  for (double dz : altitude_offsets) {
    for (double d : distances) {
      Eigen::Vector3d p = q_W + dir * d;
      p.z() = space.ClampAltitude(q_W.z() - d * std::tan(cam.pitch_rad) + dz);
      if (!space.IsValidPose(p)) continue;
      any_free = true;
      const double yaw = std::atan2(-dir.y(), -dir.x());
      if (!SeesPoint(cam, p, yaw, q_W, n_W)) continue;
      if (!space.SurfaceVisibleFrom(p, q_W, n_W)) continue;
      *p_W = p;
      *yaw_rad = yaw;
      return true;
    }
  }
  *why_not = any_free ? "every free pose within camera range has its view blocked or out of frame"
                      : "no pose within camera range along the normal is clear of obstacles and "
                        "reachable from the start";
  return false;
}

ViewpointGenerationResult GenerateViewpoints(const InspectionTargets& targets,
                                             const FreeSpace& space,
                                             const PlannerOptions& options) {
  ViewpointGenerationResult out;
  const ViewpointSteps steps = ComputeViewpointSteps(options);
  // Samples per segment.
  std::vector<std::vector<int>> members(targets.segments.size());
  for (size_t i = 0; i < targets.size(); ++i)
    members[static_cast<size_t>(targets.segment[i])].push_back(static_cast<int>(i));

  // Patches smaller than a quarter of one camera footprint get no lattice of their own: a
  // lattice viewpoint there would see mostly its neighbours. The repair pass covers them with
  // poses that see several small patches at once (columns, wall ends, clutter).
  const double footprint_m2 = 4.0 * options.standoff_m * options.standoff_m *
                              std::tan(0.5 * options.camera.horizontal_fov_rad) *
                              std::tan(0.5 * options.camera.vertical_fov_rad);
  const double min_area_m2 = options.fixed_step_horizontal_m ? 0.0 : 0.25 * footprint_m2;
  for (const Segment& seg : targets.segments) {
    const auto& idx = members[static_cast<size_t>(seg.id.value())];
    if (static_cast<int>(idx.size()) < options.segmentation.min_segment_samples) continue;
    if (seg.area_m2 < min_area_m2) continue;
    const Eigen::Vector3d a0 = seg.axes_W.col(0), a1 = seg.axes_W.col(1);
    const int nu =
        std::max(1, static_cast<int>(std::ceil(seg.extent_m.x() / steps.along_m - 1e-9)));
    const int nv =
        std::max(1, static_cast<int>(std::ceil(seg.extent_m.y() / steps.across_m - 1e-9)));
    const double du = seg.extent_m.x() / nu, dv = seg.extent_m.y() / nv;
    const Eigen::Vector3d corner =
        seg.center_W - 0.5 * seg.extent_m.x() * a0 - 0.5 * seg.extent_m.y() * a1;
    // Bin the segment's samples into the grid cells.
    std::map<std::pair<int, int>, std::vector<int>> cells;
    for (int i : idx) {
      const Eigen::Vector3d rel = targets.p_W[static_cast<size_t>(i)] - corner;
      const int u =
          std::clamp(static_cast<int>(std::floor(rel.dot(a0) / std::max(du, 1e-9))), 0, nu - 1);
      const int v =
          std::clamp(static_cast<int>(std::floor(rel.dot(a1) / std::max(dv, 1e-9))), 0, nv - 1);
      cells[{u, v}].push_back(i);
    }
    const int sides = options.both_sides ? 2 : 1;
    for (const auto& [uv, cell_all] : cells) {
      // A cell of a region that bends (a corner grown into one region, a noisy scan) holds
      // samples facing different ways: split it by normal direction, one viewpoint per group.
      std::vector<std::vector<int>> groups;
      std::vector<Eigen::Vector3d> group_normal;
      for (int i : cell_all) {
        const Eigen::Vector3d& ni = targets.n_W[static_cast<size_t>(i)];
        size_t g = 0;
        while (g < groups.size() && group_normal[g].dot(ni) < kGroupCos) ++g;
        if (g == groups.size()) {
          groups.emplace_back();
          group_normal.push_back(ni);
        }
        groups[g].push_back(i);
      }
      const size_t min_group = std::max<size_t>(5, cell_all.size() / 10);
      for (const auto& cell : groups) {
        if (cell.size() < min_group) continue;
        Eigen::Vector3d q = Eigen::Vector3d::Zero(), n = Eigen::Vector3d::Zero();
        for (int i : cell) {
          q += targets.p_W[static_cast<size_t>(i)];
          n += targets.n_W[static_cast<size_t>(i)];
        }
        q /= double(cell.size());
        if (n.norm() < 1e-9) n = seg.normal_W;
        n.normalize();
        // The sample nearest the cell centroid is the aim point (the centroid of a curved or
        // L-shaped cell may lie off the surface).
        int aim = cell.front();
        double best = std::numeric_limits<double>::infinity();
        for (int i : cell) {
          const double d2 = (targets.p_W[static_cast<size_t>(i)] - q).squaredNorm();
          if (d2 < best) {
            best = d2;
            aim = i;
          }
        }
        const Eigen::Vector3d aim_p = targets.p_W[static_cast<size_t>(aim)];
        for (int side = 0; side < sides; ++side) {
          const Eigen::Vector3d nn = side == 0 ? n : Eigen::Vector3d(-n);
          Eigen::Vector3d p;
          double yaw = 0.0;
          std::string why;
          Eigen::Vector3d nominal =
              aim_p + Eigen::Vector3d(nn.x(), nn.y(), 0).normalized() * options.standoff_m;
          nominal.z() = space.ClampAltitude(aim_p.z() - options.standoff_m *
                                                            std::tan(options.camera.pitch_rad));
          if (PlaceViewpoint(space, options, aim_p, nn, options.standoff_m, &p, &yaw, &why)) {
            Viewpoint vp;
            vp.segment = seg.id;
            vp.p_W = p;
            vp.yaw_rad = yaw;
            if ((p - nominal).norm() > 1e-9) ++out.moved;
            out.viewpoints.push_back(vp);
          } else {
            DroppedViewpoint d;
            d.segment = seg.id;
            d.p_W = nominal;
            d.yaw_rad = std::atan2(-nn.y(), -nn.x());
            d.reason = why;
            out.dropped.push_back(d);
          }
        }
      }
    }
  }
  return out;
}

}  // namespace vantage
