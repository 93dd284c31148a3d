#include "core/planning/coverage.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <thread>
#include <tuple>

#include <Eigen/Geometry>

#include "core/common/angles.h"
#include "core/geometry/camera_view.h"

namespace vantage {

CoverageModel::CoverageModel(const InspectionTargets& targets, const FreeSpace& space,
                             const CameraModel& camera)
    : targets_(targets), space_(space), camera_(camera), index_(targets.p_W) {}

bool CoverageModel::Sees(const Eigen::Vector3d& p_W, double yaw_rad, int sample) const {
  const Eigen::Vector3d& q = targets_.p_W[static_cast<size_t>(sample)];
  const Eigen::Vector3d& n = targets_.n_W[static_cast<size_t>(sample)];
  if (!SeesPoint(camera_, p_W, yaw_rad, q, n)) return false;
  return space_.SurfaceVisibleFrom(p_W, q, n);
}

std::vector<int> CoverageModel::Visible(const Eigen::Vector3d& p_W, double yaw_rad) const {
  std::vector<int> seen;
  for (int i : index_.WithinRadius(p_W, camera_.max_range_m)) {
    if (Sees(p_W, yaw_rad, i)) seen.push_back(i);
  }
  return seen;
}

std::vector<int> CoverageModel::VisibleUncovered(const Eigen::Vector3d& p_W, double yaw_rad,
                                                 const std::vector<uint8_t>& covered) const {
  std::vector<int> seen;
  for (int i : index_.WithinRadius(p_W, camera_.max_range_m)) {
    if (!covered[static_cast<size_t>(i)] && Sees(p_W, yaw_rad, i)) seen.push_back(i);
  }
  return seen;
}

void CoverageModel::MarkCovered(const std::vector<Viewpoint>& viewpoints,
                                std::vector<uint8_t>* covered) const {
  covered->assign(targets_.size(), 0);
  const size_t n = viewpoints.size();
  const int threads = 2;
  std::vector<std::vector<int>> seen(n);
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) {
    pool.emplace_back([&, t] {
      for (size_t v = static_cast<size_t>(t); v < n; v += threads)
        seen[v] = Visible(viewpoints[v].p_W, viewpoints[v].yaw_rad);
    });
  }
  for (auto& th : pool) th.join();
  for (const auto& s : seen)
    for (int i : s) (*covered)[static_cast<size_t>(i)] = 1;
}

RepairSummary RepairCoverage(const CoverageModel& model, const InspectionTargets& targets,
                             const FreeSpace& space, const PlannerOptions& options,
                             std::vector<Viewpoint>* viewpoints, std::vector<uint8_t>* covered,
                             ProgressSink* progress) {
  RepairSummary summary;
  const CameraModel& cam = options.camera;
  const int64_t uncovered_at_start = std::count(covered->begin(), covered->end(), uint8_t{0});
  progress->BeginStage("coverage repair", uncovered_at_start);
  int64_t handled = 0;
  const double fan_deg[] = {0.0, 25.0, -25.0, 50.0, -50.0};
  const double dist_scale[] = {1.0, 0.7, 1.3, 0.45};
  for (size_t s = 0; s < targets.size(); ++s) {
    if ((*covered)[s]) continue;
    const Eigen::Vector3d& q = targets.p_W[s];
    const Eigen::Vector3d& n = targets.n_W[s];
    Eigen::Vector3d horizontal(n.x(), n.y(), 0.0);
    if (horizontal.norm() < 1e-6) horizontal = Eigen::Vector3d::UnitX();
    horizontal.normalize();
    std::vector<int> best_seen;
    Eigen::Vector3d best_p = Eigen::Vector3d::Zero();
    double best_yaw = 0.0;
    for (double scale : dist_scale) {
      const double d = std::min(options.standoff_m * scale, 0.95 * cam.max_range_m);
      if (d < cam.min_range_m) continue;
      for (double deg : fan_deg) {
        const Eigen::Vector3d dir =
            Eigen::AngleAxisd(deg * kPi / 180.0, Eigen::Vector3d::UnitZ()) * horizontal;
        Eigen::Vector3d p = q + dir * d;
        p.z() = space.ClampAltitude(q.z() - d * std::tan(cam.pitch_rad));
        if (!space.IsValidPose(p)) continue;
        const double yaw = std::atan2(q.y() - p.y(), q.x() - p.x());
        if (!model.Sees(p, yaw, static_cast<int>(s))) continue;
        std::vector<int> seen = model.VisibleUncovered(p, yaw, *covered);
        if (seen.size() > best_seen.size()) {
          best_seen = std::move(seen);
          best_p = p;
          best_yaw = yaw;
        }
      }
      if (best_seen.size() >= 50) break;  // good enough at this distance
    }
    if (best_seen.empty()) {
      ++summary.unrepairable_samples;
      ++handled;
      continue;
    }
    Viewpoint vp;
    vp.segment = SegmentId(targets.segment[s]);
    vp.p_W = best_p;
    vp.yaw_rad = best_yaw;
    vp.repair = true;
    viewpoints->push_back(vp);
    ++summary.added;
    for (int i : best_seen) (*covered)[static_cast<size_t>(i)] = 1;
    handled += static_cast<int64_t>(best_seen.size());
    progress->Update(handled);
  }
  progress->EndStage(std::to_string(summary.added) + " viewpoints added, " +
                     std::to_string(summary.unrepairable_samples) + " samples unrepairable");
  return summary;
}

std::vector<UncoveredRegion> SummarizeUncovered(const InspectionTargets& targets,
                                                const std::vector<uint8_t>& covered, double cell_m,
                                                size_t max_regions) {
  std::map<std::tuple<int, int, int>, UncoveredRegion> cells;
  for (size_t i = 0; i < targets.size(); ++i) {
    if (covered[i]) continue;
    const Eigen::Vector3d& p = targets.p_W[i];
    const auto key = std::make_tuple(static_cast<int>(std::floor(p.x() / cell_m)),
                                     static_cast<int>(std::floor(p.y() / cell_m)),
                                     static_cast<int>(std::floor(p.z() / cell_m)));
    UncoveredRegion& r = cells[key];
    r.center_W += p;
    ++r.sample_count;
    r.area_m2 += targets.area_m2[i];
  }
  std::vector<UncoveredRegion> out;
  for (auto& [key, r] : cells) {
    r.center_W /= double(r.sample_count);
    out.push_back(r);
  }
  std::stable_sort(out.begin(), out.end(), [](const UncoveredRegion& a, const UncoveredRegion& b) {
    return a.sample_count > b.sample_count;
  });
  if (out.size() > max_regions) out.resize(max_regions);
  return out;
}

}  // namespace vantage
