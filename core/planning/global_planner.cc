#include "core/planning/global_planner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <thread>

#include "core/common/angles.h"
#include "core/geometry/camera_view.h"
#include "core/planning/coverage.h"
#include "core/planning/free_space.h"
#include "core/planning/inspection_targets.h"
#include "core/planning/path_costs.h"
#include "core/planning/refinement.h"
#include "core/planning/viewpoint_generation.h"
#include "core/tsp/tsp_solver.h"

namespace vantage {
namespace {

class StageClock {
 public:
  explicit StageClock(PlanSummary* summary) : summary_(summary), start_(Now()), last_(start_) {}
  void Mark(const std::string& stage) {
    const auto now = Now();
    summary_->timings.push_back({stage, Seconds(last_, now)});
    last_ = now;
    summary_->total_seconds = Seconds(start_, now);
  }

 private:
  using Clock = std::chrono::steady_clock;
  static Clock::time_point Now() { return Clock::now(); }
  static double Seconds(Clock::time_point a, Clock::time_point b) {
    return std::chrono::duration<double>(b - a).count();
  }
  PlanSummary* summary_;
  Clock::time_point start_, last_;
};

std::vector<int> SolvePath(const CostMatrix& costs, TourKind kind, int trials, uint64_t seed,
                           bool baseline, PlanSummary* summary) {
  const int n = costs.size();
  if (n == 1) return {0};
  TspOptions o;
  o.kind = kind;
  o.start = 0;
  o.max_trials = trials;
  o.seed = seed;
  o.num_threads = 1;
  const TspSummary s = baseline ? SolveTspBaseline(costs, o) : SolveTsp(costs, o);
  if (summary) {
    summary->tsp_trials += s.trials;
    summary->tsp_termination = s.termination;
  }
  // An Infeasible status still carries a valid order (it uses a forbidden edge, which the
  // planner's finite costs never produce); only a missing order falls back to the identity.
  if (static_cast<int>(s.order.size()) != n) {
    std::vector<int> identity(static_cast<size_t>(n));
    for (int i = 0; i < n; ++i) identity[static_cast<size_t>(i)] = i;
    return identity;
  }
  return s.order;
}

}  // namespace

std::string PlanSummary::BriefReport() const {
  char buf[512];
  std::snprintf(buf, sizeof(buf),
                "%d surface samples, %d targets; %d lattice viewpoints; TSP %d trials (%s); "
                "clusters %d -> %d; reorder %.1f s -> %.1f s; planned in %.2f s",
                surface_samples, target_samples, lattice_viewpoints, tsp_trials,
                tsp_termination.c_str(), clusters_after_remap, clusters_after_merge,
                cost_before_reorder_s, cost_after_reorder_s, total_seconds);
  return buf;
}

PlanSummary PlanMission(const ReferenceSurface& map, const PlannerOptions& options,
                        ProgressSink* progress, Mission* mission,
                        std::vector<Eigen::Vector3d>* obstacle_points_W) {
  PlanSummary summary;
  summary.status = options.Validate();
  if (!summary.status.ok()) return summary;
  StageClock clock(&summary);
  NullProgress null_progress;
  if (!progress) progress = &null_progress;

  // 1. Surface samples, and dense obstacle points for the free space.
  progress->BeginStage("surface sampling", 0);
  SurfaceSamples samples;
  std::vector<Eigen::Vector3d> obstacles;
  if (map.is_mesh()) {
    samples = SampleMesh(map, options.sample_spacing_m);
    // Obstacle points must be dense enough to mark every planning-grid cell a surface crosses.
    const double dense = std::min(options.sample_spacing_m, 0.5 * options.grid_resolution_m);
    obstacles = dense < options.sample_spacing_m ? SampleMesh(map, dense).p_W : samples.p_W;
    obstacles.insert(obstacles.end(), map.points_W.begin(), map.points_W.end());
  } else {
    samples = SampleCloud(map, options.sample_spacing_m, options.segmentation.normal_neighbours);
    obstacles = map.points_W;
  }
  summary.surface_samples = static_cast<int>(samples.size());
  progress->EndStage(std::to_string(samples.size()) + " samples");
  clock.Mark("sampling");
  if (samples.size() == 0) {
    summary.status = Status::Infeasible("the map has no surface to sample");
    return summary;
  }
  Eigen::Vector3d lo = obstacles.front(), hi = obstacles.front();
  for (const auto& p : obstacles) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }

  // 2. Free space.
  progress->BeginStage("free space", 0);
  std::unique_ptr<FreeSpace> space;
  summary.status = FreeSpace::Build(obstacles, lo, hi, options, &space);
  if (!summary.status.ok()) return summary;
  progress->EndStage(std::to_string(space->reachable_cells()) + " reachable cells");
  clock.Mark("free space");

  // 3. Targets and segments.
  const InspectionTargets targets = BuildInspectionTargets(samples, *space, options, progress);
  summary.target_samples = static_cast<int>(targets.size());
  summary.excluded_samples = targets.excluded_samples;
  clock.Mark("segmentation");
  if (targets.segments.empty()) {
    summary.status = Status::Infeasible(
        "no segment found: no " +
        std::string(options.targets == TargetSurfaces::kVertical ? "vertical " : "") +
        "surface can be seen from the free space reachable from the start; check --start, "
        "--targets and the altitude band");
    return summary;
  }

  // 4. Viewpoints.
  progress->BeginStage("viewpoints", 0);
  ViewpointGenerationResult gen = GenerateViewpoints(targets, *space, options);
  summary.lattice_viewpoints = static_cast<int>(gen.viewpoints.size());
  progress->EndStage(std::to_string(gen.viewpoints.size()) + " viewpoints, " +
                     std::to_string(gen.moved) + " moved, " + std::to_string(gen.dropped.size()) +
                     " dropped");
  clock.Mark("viewpoints");

  // 5. Predicted coverage and repair.
  progress->BeginStage("coverage", 0);
  const CoverageModel coverage(targets, *space, options.camera);
  std::vector<uint8_t> covered;
  coverage.MarkCovered(gen.viewpoints, &covered);
  progress->EndStage("");
  RepairSummary repair;
  if (options.coverage_repair) {
    repair =
        RepairCoverage(coverage, targets, *space, options, &gen.viewpoints, &covered, progress);
  }
  clock.Mark("coverage");
  std::vector<Viewpoint>& vps = gen.viewpoints;
  if (vps.empty()) {
    summary.status = Status::Infeasible(
        "no feasible viewpoint: every candidate pose is blocked or too close to a surface (" +
        std::to_string(gen.dropped.size()) +
        " dropped); try a smaller --standoff, --drone-radius or --safety-margin");
    return summary;
  }
  for (size_t i = 0; i < vps.size(); ++i) vps[i].id = ViewpointId(static_cast<int32_t>(i));

  // 6. Costs: node 0 is the start, node i + 1 is viewpoint i.
  std::vector<Eigen::Vector3d> nodes{space->start_p_W()};
  std::vector<double> yaws{options.start_yaw_rad};
  for (const auto& v : vps) {
    nodes.push_back(v.p_W);
    yaws.push_back(v.yaw_rad);
  }
  CostMatrix lengths;
  summary.status = ComputePathLengths(*space, nodes, options.cost_model, options.cost_neighbours,
                                      progress, &lengths);
  if (!summary.status.ok()) return summary;
  const CostMatrix costs = TravelTimeCosts(lengths, yaws, options.limits.max_speed_mps,
                                           options.limits.max_yaw_rate_radps);
  clock.Mark("costs");

  // 7. TSP over all viewpoints from the fixed start.
  progress->BeginStage("tsp", 0);
  const std::vector<int> tour =
      SolvePath(costs, options.return_to_start ? TourKind::kClosed : TourKind::kOpenFixedStart,
                options.tsp_trials, options.tsp_seed, options.tsp_baseline, &summary);
  progress->EndStage(summary.tsp_termination);
  clock.Mark("tsp");

  // 8. Remap, MergeOutlier, LocalReorder (over viewpoint indices).
  std::vector<int> order;
  for (int node : tour)
    if (node != 0) order.push_back(node - 1);
  std::vector<SegmentId> segment_of;
  for (const auto& v : vps) segment_of.push_back(v.segment);
  std::vector<ViewpointCluster> clusters = Remap(order, segment_of);
  summary.clusters_after_remap = static_cast<int>(clusters.size());
  auto dist = [&](int a, int b) { return lengths.at(a + 1, b + 1); };
  for (int tau = options.merge_tau_initial; tau <= options.merge_tau_max; ++tau)
    clusters = MergeOutliers(std::move(clusters), tau, dist, options.merge_max_distance_m);
  summary.clusters_after_merge = static_cast<int>(clusters.size());
  auto cost = [&](int a, int b) { return costs.at(a + 1, b + 1); };  // a = -1 is the start
  auto sequence_cost = [&](const std::vector<ViewpointCluster>& cs) {
    double total = 0.0;
    int prev = -1;
    for (int v : Flatten(cs)) {
      total += cost(prev, v);
      prev = v;
    }
    return total;
  };
  summary.cost_before_reorder_s = sequence_cost(clusters);
  if (options.local_reorder) {
    const PathSolver solver = [&](int n, const std::function<double(int, int)>& c) {
      const CostMatrix m = CostMatrix::FromFunction(n, c);
      return SolvePath(m, TourKind::kOpenFixedStart, 50, options.tsp_seed, options.tsp_baseline,
                       nullptr);
    };
    clusters = LocalReorder(std::move(clusters), cost, solver);
  }
  summary.cost_after_reorder_s = sequence_cost(clusters);
  clock.Mark("refinement");

  // 9. Mission in flight order, with legs.
  *mission = Mission();
  mission->camera = options.camera;
  mission->limits = options.limits;
  mission->start_p_W = space->start_p_W();
  mission->start_yaw_rad = options.start_yaw_rad;
  mission->return_to_start = options.return_to_start;
  mission->bounds_min_W = space->bounds_min_W();
  mission->bounds_max_W = space->bounds_max_W();
  mission->segments = targets.segments;
  int cluster_id = 0;
  for (const auto& c : clusters) {
    for (int v : c.members) {
      Viewpoint vp = vps[static_cast<size_t>(v)];
      vp.cluster = ClusterId(cluster_id);
      mission->viewpoints.push_back(vp);
    }
    ++cluster_id;
  }
  progress->BeginStage("legs", static_cast<int64_t>(mission->viewpoints.size()));
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> ends;
  std::vector<std::pair<ViewpointId, ViewpointId>> ids;
  Eigen::Vector3d prev = space->start_p_W();
  ViewpointId prev_id;
  for (const auto& vp : mission->viewpoints) {
    ends.push_back({prev, vp.p_W});
    ids.push_back({prev_id, vp.id});
    prev = vp.p_W;
    prev_id = vp.id;
  }
  if (options.return_to_start) {
    ends.push_back({prev, space->start_p_W()});
    ids.push_back({prev_id, ViewpointId()});
  }
  mission->legs.resize(ends.size());
  const FlightGraph& graph = space->graph();
  auto make_leg = [&](size_t i) {
    Leg& leg = mission->legs[i];
    leg.from = ids[i].first;
    leg.to = ids[i].second;
    const auto& [a, b] = ends[i];
    if (options.cost_model == CostModel::kStraightLine || graph.SegmentIsFlyable(a, b)) {
      leg.path_W = {a, b};
    } else {
      const auto cells = graph.ShortestPath(graph.lattice().CellOf(a), graph.lattice().CellOf(b));
      leg.path_W = cells.empty() ? std::vector<Eigen::Vector3d>{a, b} : graph.Shortcut(cells, a, b);
    }
    for (size_t k = 1; k < leg.path_W.size(); ++k)
      leg.length_m += (leg.path_W[k] - leg.path_W[k - 1]).norm();
  };
  {
    std::thread other([&] {
      for (size_t i = 1; i < ends.size(); i += 2) make_leg(i);
    });
    for (size_t i = 0; i < ends.size(); i += 2) make_leg(i);
    other.join();
  }
  progress->EndStage(std::to_string(mission->legs.size()) + " legs");
  clock.Mark("legs");

  // 10. Statistics.
  MissionStats& st = mission->stats;
  double prev_yaw = options.start_yaw_rad;
  for (size_t i = 0; i < mission->legs.size(); ++i) {
    const Leg& leg = mission->legs[i];
    st.path_length_m += leg.length_m;
    const double yaw =
        i < mission->viewpoints.size() ? mission->viewpoints[i].yaw_rad : options.start_yaw_rad;
    st.flight_time_s +=
        std::max(leg.length_m / options.limits.max_speed_mps,
                 std::abs(WrapAngle(yaw - prev_yaw)) / options.limits.max_yaw_rate_radps);
    prev_yaw = yaw;
    for (size_t k = 1; k < leg.path_W.size(); ++k) {
      if (!space->LineOfSight(leg.path_W[k - 1], leg.path_W[k], 0.0)) {
        ++st.legs_through_walls;
        break;
      }
    }
  }
  st.flight_time_s += options.capture_hold_s * double(mission->viewpoints.size());
  st.target_samples = static_cast<int>(targets.size());
  st.covered_samples = static_cast<int>(std::count(covered.begin(), covered.end(), uint8_t{1}));
  st.predicted_coverage =
      targets.size() ? double(st.covered_samples) / double(targets.size()) : 0.0;
  st.unreachable_samples = targets.unreachable_samples;
  st.viewpoints_moved = gen.moved;
  st.viewpoints_repair = repair.added;
  st.dropped = gen.dropped;
  st.uncovered = SummarizeUncovered(targets, covered, 1.0, 50);
  if (obstacle_points_W) *obstacle_points_W = std::move(obstacles);
  clock.Mark("stats");
  return summary;
}

}  // namespace vantage
