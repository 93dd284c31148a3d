// Bench of the B-spline static planner and the Ceres MPC, in scenes built in code.
// Usage: flight_control_bench [--json]
// Measures, single-threaded:
//   mpc_solve_ms       one MpcController::Solve at N = 30, dt = 0.1 s, 5 dynamic obstacles and
//                      static walls and pillars nearby, in a closed loop at 10 Hz;
//   bspline_replan_ms  one BsplinePlanner::Plan of a 10 m segment that passes pillars.
//   Both run with the solvers' wall-time caps lifted: iteration caps decide every solution, so
//   the outcome counts and the checksums are the same on every run of one build, whatever the
//   machine's speed or load, and the times are what a solve to its iteration cap costs.
#include <sys/resource.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "core/common/percentiles.h"
#include "core/flight/bspline_planner.h"
#include "core/flight/mpc_controller.h"

namespace vantage {
namespace {

// Exact distance to boxes and vertical cylinders (pillars), capped at 5 m.
class BenchField final : public DistanceField {
 public:
  void AddBox(const Eigen::Vector3d& center, const Eigen::Vector3d& half) {
    boxes_.push_back({center, half});
  }
  void AddPillar(const Eigen::Vector2d& center_xy, double radius) {
    pillars_.push_back({center_xy, radius});
  }
  double Distance(const Eigen::Vector3d& p_W, Eigen::Vector3d* grad_W) const override {
    double best = 5.0;
    Eigen::Vector3d best_grad = Eigen::Vector3d::Zero();
    for (const Box& b : boxes_) {
      const Eigen::Vector3d rel = p_W - b.center;
      const Eigen::Vector3d outside = (rel.cwiseAbs() - b.half).cwiseMax(0.0);
      const double d = outside.norm();
      if (d < best) {
        best = d;
        best_grad.setZero();
        if (d > 0.0) {
          for (int a = 0; a < 3; ++a) best_grad(a) = (rel(a) >= 0 ? 1.0 : -1.0) * outside(a) / d;
        }
      }
    }
    for (const Pillar& c : pillars_) {
      const Eigen::Vector2d rel = p_W.head<2>() - c.center_xy;
      const double r = rel.norm();
      const double d = std::max(0.0, r - c.radius);
      if (d < best) {
        best = d;
        best_grad =
            r > 0.0 ? Eigen::Vector3d(rel.x() / r, rel.y() / r, 0.0) : Eigen::Vector3d::UnitX();
      }
    }
    if (grad_W) *grad_W = best_grad;
    return best;
  }

 private:
  struct Box {
    Eigen::Vector3d center, half;
  };
  struct Pillar {
    Eigen::Vector2d center_xy;
    double radius;
  };
  std::vector<Box> boxes_;
  std::vector<Pillar> pillars_;
};

// A 14 m corridor, 3.4 m wide, with pillars near its centre line.
BenchField CorridorScene() {
  BenchField field;
  field.AddBox(Eigen::Vector3d(6.0, 1.9, 1.5), Eigen::Vector3d(8.0, 0.2, 1.5));
  field.AddBox(Eigen::Vector3d(6.0, -1.9, 1.5), Eigen::Vector3d(8.0, 0.2, 1.5));
  field.AddPillar(Eigen::Vector2d(2.5, 0.75), 0.2);
  field.AddPillar(Eigen::Vector2d(5.0, -0.8), 0.25);
  field.AddPillar(Eigen::Vector2d(7.5, 0.7), 0.2);
  field.AddPillar(Eigen::Vector2d(9.0, -0.9), 0.2);
  return field;
}

struct Stats {
  double median = 0.0;
  double p99 = 0.0;
  int count = 0;
};

// Wall time and this thread's CPU time: on a shared machine the second shows what the code
// costs when it has the core to itself.
struct Timings {
  std::vector<double> wall_ms;
  std::vector<double> cpu_ms;
};

Stats Summarize(std::vector<double> samples) {
  Stats s;
  s.count = static_cast<int>(samples.size());
  if (samples.empty()) return s;
  const std::vector<double> q = NearestRankPercentiles(std::move(samples), {0.5, 0.99});
  s.median = q[0];
  s.p99 = q[1];
  return s;
}

double NowMs() {
  return std::chrono::duration<double, std::milli>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

double CpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

// Five people walking across and along the corridor, bouncing between its walls.
std::vector<DynamicObstacleTrack> PeopleAt(double t, int variant) {
  std::vector<DynamicObstacleTrack> people;
  for (int i = 0; i < 5; ++i) {
    DynamicObstacleTrack p;
    p.track_id = i;
    p.half_size_m = Eigen::Vector3d(0.25, 0.25, 0.9);
    const double phase = 0.9 * i + 0.37 * variant;
    const double speed = 0.6 + 0.1 * i;
    // Triangle wave in y across the corridor (|y| <= 1.3), slow drift in x.
    const double period = 2.0 * 2.6 / speed;
    const double s = std::fmod(t + phase * period / 6.283, period) / period;
    const double y = s < 0.5 ? -1.3 + 5.2 * s : 3.9 - 5.2 * s;
    const double vy = (s < 0.5 ? 1.0 : -1.0) * speed;
    p.center_W = Eigen::Vector3d(2.0 + 2.2 * i + 0.1 * std::sin(t), y, 0.9);
    p.velocity_W = Eigen::Vector3d(0.1 * std::cos(t), vy, 0.0);
    people.push_back(p);
  }
  return people;
}

struct MpcBench {
  Stats stats;
  Stats cpu;
  int solves = 0;
  int solved = 0;
  int kept = 0;
  int braking = 0;
  int with_violation = 0;
  double mean_iterations = 0.0;
  /// Sum of the closed loop's positions [m]: equal across runs and machines of one build, since
  /// iteration caps, not wall-time caps, decide the solutions.
  double checksum = 0.0;
};

// Solver options of the benches: the wall-time caps lifted (as the executor's deterministic
// mode does), so that the iteration caps alone decide each solution and the outcome counts and
// checksums do not depend on the machine's speed or load; the times are then what a solve to
// its iteration cap costs on this machine.
MpcControllerOptions BenchMpcOptions() {
  MpcControllerOptions options;
  options.horizon_steps = 30;
  options.step_s = 0.1;
  options.max_solver_time_s = 1e3;
  return options;
}

BsplinePlannerOptions BenchSplineOptions() {
  BsplinePlannerOptions options;
  options.max_solver_time_s = 1e3;
  return options;
}

MpcBench RunMpcBench(MpcSolver solver) {
  const BenchField field = CorridorScene();
  MpcControllerOptions options = BenchMpcOptions();
  options.solver = solver;
  // Reference: the static planner's spline through the corridor.
  BsplinePlanner planner(BenchSplineOptions());
  KinematicState start, goal;
  start.p_W = Eigen::Vector3d(0.0, 0.0, 1.2);
  goal.p_W = Eigen::Vector3d(11.0, 0.0, 1.2);
  UniformBSpline reference;
  planner.Plan(start, goal, {}, field, &reference);

  MpcBench bench;
  Timings times;
  double iterations = 0.0;
  for (int variant = 0; variant < 4; ++variant) {
    MpcController mpc(options);
    KinematicState state = start;
    for (int i = 0; i < 150; ++i) {
      const double t = 0.1 * i;
      const auto ref = SampleReference(reference, t, options.horizon_steps, options.step_s, 0.0);
      const auto people = PeopleAt(t, variant);
      const double t0 = NowMs();
      const double c0 = CpuMs();
      const MpcSummary s = mpc.Solve(t, state, ref, &field, people);
      times.cpu_ms.push_back(CpuMs() - c0);
      times.wall_ms.push_back(NowMs() - t0);
      iterations += s.iterations;
      ++bench.solves;
      if (s.outcome == MpcOutcome::kSolved) ++bench.solved;
      if (s.outcome == MpcOutcome::kKeptPrevious) ++bench.kept;
      if (s.outcome == MpcOutcome::kBraking) ++bench.braking;
      if (!s.collision_free) ++bench.with_violation;
      const MpcSetpoint next = mpc.Sample(t + 0.1);
      state.p_W = next.p_W;
      state.v_W = next.v_W;
      bench.checksum += state.p_W.sum();
    }
  }
  bench.stats = Summarize(times.wall_ms);
  bench.cpu = Summarize(times.cpu_ms);
  bench.mean_iterations = iterations / std::max(1, bench.solves);
  return bench;
}

struct SplineBench {
  Stats stats;
  Stats cpu;
  int plans = 0;
  int ok = 0;
  double mean_iterations = 0.0;
  double min_clearance_m = 1e9;
  int control_points = 0;
  /// Sum of the plans' end-of-trajectory positions and durations (see MpcBench::checksum).
  double checksum = 0.0;
};

SplineBench RunSplineBench() {
  const BenchField field = CorridorScene();
  BsplinePlanner planner(BenchSplineOptions());
  SplineBench bench;
  Timings times;
  double iterations = 0.0;
  for (int i = 0; i < 200; ++i) {
    // 10 m segments from slightly different starts, the first ones in motion.
    KinematicState start, goal;
    start.p_W = Eigen::Vector3d(0.0, 0.3 * std::sin(0.7 * i), 1.0 + 0.2 * std::cos(0.3 * i));
    start.v_W = Eigen::Vector3d(0.5 * (i % 3), 0.0, 0.0);
    goal.p_W = start.p_W + Eigen::Vector3d(10.0, 0.3 * std::cos(1.1 * i), 0.0);
    UniformBSpline trajectory;
    const double t0 = NowMs();
    const double c0 = CpuMs();
    const BsplinePlanSummary s = planner.Plan(start, goal, {}, field, &trajectory);
    times.cpu_ms.push_back(CpuMs() - c0);
    times.wall_ms.push_back(NowMs() - t0);
    ++bench.plans;
    if (s.status.ok()) ++bench.ok;
    iterations += s.iterations;
    bench.min_clearance_m = std::min(bench.min_clearance_m, s.min_clearance_m);
    bench.control_points = s.num_control_points;
    if (s.status.ok()) {
      bench.checksum +=
          trajectory.Position(0.5 * trajectory.duration_s()).sum() + trajectory.duration_s();
    }
  }
  bench.stats = Summarize(times.wall_ms);
  bench.cpu = Summarize(times.cpu_ms);
  bench.mean_iterations = iterations / std::max(1, bench.plans);
  return bench;
}

#ifndef VANTAGE_FLIGHT_BENCH_MERGED
double PeakRssMb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss / 1024.0;  // Linux reports kilobytes.
}
#endif

}  // namespace

// Entry point for the merged bench (tests/flight/flight_bench.cc): runs both measurements and
// returns their JSON members (no braces, no peak RSS).
std::string FlightControlBenchJsonFields() {
  const SplineBench spline = RunSplineBench();
  const MpcBench mpc = RunMpcBench(MpcControllerOptions().solver);
  const MpcBench structured = RunMpcBench(MpcSolver::kStructured);
  char buffer[3072];
  std::snprintf(buffer, sizeof(buffer),
                "\"mpc_solve_ms\": {\"median\": %.3f, \"p99\": %.3f}, "
                "\"mpc_solve_cpu_ms\": {\"median\": %.3f, \"p99\": %.3f}, "
                "\"mpc_solves\": %d, \"mpc_solved\": %d, \"mpc_kept_previous\": %d, "
                "\"mpc_braking\": %d, \"mpc_with_violation\": %d, "
                "\"mpc_mean_iterations\": %.2f, "
                "\"bspline_replan_ms\": {\"median\": %.3f, \"p99\": %.3f}, "
                "\"bspline_replan_cpu_ms\": {\"median\": %.3f, \"p99\": %.3f}, "
                "\"bspline_plans\": %d, \"bspline_ok\": %d, \"bspline_control_points\": %d, "
                "\"bspline_mean_iterations\": %.2f, \"bspline_min_clearance_m\": %.3f, "
                "\"mpc_checksum\": %.6f, \"bspline_checksum\": %.6f, "
                "\"mpc_structured_solve_ms\": {\"median\": %.3f, \"p99\": %.3f}, "
                "\"mpc_structured_solved\": %d, \"mpc_structured_kept_previous\": %d, "
                "\"mpc_structured_braking\": %d, \"mpc_structured_mean_iterations\": %.2f",
                mpc.stats.median, mpc.stats.p99, mpc.cpu.median, mpc.cpu.p99, mpc.stats.count,
                mpc.solved, mpc.kept, mpc.braking, mpc.with_violation, mpc.mean_iterations,
                spline.stats.median, spline.stats.p99, spline.cpu.median, spline.cpu.p99,
                spline.stats.count, spline.ok, spline.control_points, spline.mean_iterations,
                spline.min_clearance_m, mpc.checksum, spline.checksum, structured.stats.median,
                structured.stats.p99, structured.solved, structured.kept, structured.braking,
                structured.mean_iterations);
  return buffer;
}

}  // namespace vantage

#ifndef VANTAGE_FLIGHT_BENCH_MERGED
int main(int argc, char** argv) {
  bool json = false;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--json") == 0) {
      json = true;
    } else {
      std::fprintf(stderr, "usage: %s [--json]\n", argv[0]);
      return 2;
    }
  }
  const vantage::SplineBench spline = vantage::RunSplineBench();
  const vantage::MpcBench mpc = vantage::RunMpcBench(vantage::MpcControllerOptions().solver);
  const vantage::MpcBench structured = vantage::RunMpcBench(vantage::MpcSolver::kStructured);
  const double rss = vantage::PeakRssMb();
  if (json) {
    std::printf(
        "{\"mpc_solve_ms\": {\"median\": %.3f, \"p99\": %.3f, \"cpu_median\": %.3f, "
        "\"cpu_p99\": %.3f, \"count\": %d, \"solved\": %d, "
        "\"kept_previous\": %d, \"braking\": %d, \"with_violation\": %d, "
        "\"mean_iterations\": %.2f}, "
        "\"bspline_replan_ms\": {\"median\": %.3f, \"p99\": %.3f, \"cpu_median\": %.3f, "
        "\"cpu_p99\": %.3f, \"count\": %d, \"ok\": %d, "
        "\"control_points\": %d, \"mean_iterations\": %.2f, \"min_clearance_m\": %.3f}, "
        "\"mpc_checksum\": %.6f, \"bspline_checksum\": %.6f, \"peak_rss_mb\": %.1f}\n",
        mpc.stats.median, mpc.stats.p99, mpc.cpu.median, mpc.cpu.p99, mpc.stats.count, mpc.solved,
        mpc.kept, mpc.braking, mpc.with_violation, mpc.mean_iterations, spline.stats.median,
        spline.stats.p99, spline.cpu.median, spline.cpu.p99, spline.stats.count, spline.ok,
        spline.control_points, spline.mean_iterations, spline.min_clearance_m, mpc.checksum,
        spline.checksum, rss);
    return 0;
  }
  std::printf(
      "MPC solve (N = 30, 5 dynamic obstacles, walls and pillars): median %.3f ms, "
      "p99 %.3f ms wall (CPU %.3f / %.3f ms) over %d solves (solved %d, kept %d, "
      "braking %d, with violation %d, mean iterations %.2f)\n",
      mpc.stats.median, mpc.stats.p99, mpc.cpu.median, mpc.cpu.p99, mpc.stats.count, mpc.solved,
      mpc.kept, mpc.braking, mpc.with_violation, mpc.mean_iterations);
  std::printf(
      "  the same with the structured solver (opt-in): median %.3f ms, p99 %.3f ms wall "
      "(solved %d, kept %d, braking %d, mean iterations %.2f)\n",
      structured.stats.median, structured.stats.p99, structured.solved, structured.kept,
      structured.braking, structured.mean_iterations);
  std::printf(
      "B-spline replan (10 m past pillars, %d control points): median %.3f ms, p99 %.3f "
      "ms wall (CPU %.3f / %.3f ms) over %d plans (ok %d, mean iterations %.2f, min "
      "clearance %.3f m)\n",
      spline.control_points, spline.stats.median, spline.stats.p99, spline.cpu.median,
      spline.cpu.p99, spline.stats.count, spline.ok, spline.mean_iterations,
      spline.min_clearance_m);
  std::printf("checksums (equal across runs of one build): MPC %.6f, B-spline %.6f\n", mpc.checksum,
              spline.checksum);
  std::printf("peak RSS %.1f MB\n", rss);
  return 0;
}
#endif  // VANTAGE_FLIGHT_BENCH_MERGED
