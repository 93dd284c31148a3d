#pragma once

// Helpers shared by mpc_controller_test.cc and mpc_problem_test.cc.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <random>
#include <vector>
#include "core/common/angles.h"
#include "core/flight/mpc_controller.h"

#include <gtest/gtest.h>

namespace vantage {
namespace mpc_test {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Exact distance to a union of spheres and axis-aligned boxes (outside only), capped at 5 m.
class AnalyticField final : public DistanceField {
 public:
  void AddSphere(const Eigen::Vector3d& center, double radius) {
    spheres_.push_back({center, radius});
  }
  void AddBox(const Eigen::Vector3d& center, const Eigen::Vector3d& half) {
    boxes_.push_back({center, half});
  }
  double Distance(const Eigen::Vector3d& p_W, Eigen::Vector3d* grad_W) const override {
    double best = 5.0;
    Eigen::Vector3d best_grad = Eigen::Vector3d::Zero();
    for (const Sphere& s : spheres_) {
      const Eigen::Vector3d rel = p_W - s.center;
      const double r = rel.norm();
      const double d = std::max(0.0, r - s.radius);
      if (d < best) {
        best = d;
        best_grad = r > 0.0 ? Eigen::Vector3d(rel / r) : Eigen::Vector3d::UnitX();
      }
    }
    for (const Box& b : boxes_) {
      const Eigen::Vector3d rel = p_W - b.center;
      const Eigen::Vector3d outside = (rel.cwiseAbs() - b.half).cwiseMax(0.0);
      const double d = outside.norm();
      if (d < best) {
        best = d;
        best_grad.setZero();
        for (int a = 0; a < 3; ++a) {
          if (d > 0.0) best_grad(a) = (rel(a) >= 0.0 ? 1.0 : -1.0) * outside(a) / d;
        }
      }
    }
    if (grad_W) *grad_W = best_grad;
    return best;
  }

 private:
  struct Sphere {
    Eigen::Vector3d center;
    double radius;
  };
  struct Box {
    Eigen::Vector3d center, half;
  };
  std::vector<Sphere> spheres_;
  std::vector<Box> boxes_;
};

class NanField final : public DistanceField {
 public:
  double Distance(const Eigen::Vector3d&, Eigen::Vector3d* grad_W) const override {
    if (grad_W) grad_W->setConstant(kNaN);
    return kNaN;
  }
};

// Straight line along +x at `speed` from `origin`, holding at x = length.
inline std::vector<MpcReferencePoint> LineReference(double t0, const MpcControllerOptions& options,
                                                    const Eigen::Vector3d& origin, double speed,
                                                    double length = 1e9, double yaw = 0.0) {
  std::vector<MpcReferencePoint> ref(options.horizon_steps + 1);
  for (int k = 0; k <= options.horizon_steps; ++k) {
    const double t = t0 + k * options.step_s;
    const double x = std::min(speed * t, length);
    ref[k].p_W = origin + Eigen::Vector3d(x, 0.0, 0.0);
    ref[k].v_W = speed * t < length ? Eigen::Vector3d(speed, 0.0, 0.0) : Eigen::Vector3d::Zero();
    ref[k].yaw_rad = yaw;
  }
  return ref;
}

struct Trace {
  std::vector<MpcSetpoint> setpoints;  // At 50 Hz.
  std::vector<MpcSummary> summaries;   // One per solve.
};

// Closed loop: solve at 10 Hz, the vehicle follows the setpoints exactly; setpoints sampled
// at 50 Hz. `obstacles_at(t)` gives the tracks as perception would report them at t.
inline Trace RunLoop(MpcController* mpc, KinematicState state, double duration_s,
                     const std::function<std::vector<MpcReferencePoint>(double)>& reference,
                     const DistanceField* field,
                     const std::function<std::vector<DynamicObstacleTrack>(double)>& obstacles_at) {
  Trace trace;
  const double period = 0.1;
  for (int i = 0; i * period < duration_s; ++i) {
    const double t = i * period;
    trace.summaries.push_back(mpc->Solve(t, state, reference(t), field, obstacles_at(t)));
    for (int j = 0; j < 5; ++j) trace.setpoints.push_back(mpc->Sample(t + j * 0.02));
    const MpcSetpoint next = mpc->Sample(t + period);
    state.p_W = next.p_W;
    state.v_W = next.v_W;
  }
  return trace;
}

inline bool AllFinite(const MpcSetpoint& s) {
  return s.p_W.allFinite() && s.v_W.allFinite() && s.a_W.allFinite() && std::isfinite(s.yaw_rad);
}

inline std::vector<DynamicObstacleTrack> NoObstacles(double) { return {}; }

// Tests must not depend on the machine's speed: lift the wall-clock cap so that only the
// iteration cap ends a solve (the timeout test sets its own).
inline MpcControllerOptions TestOptions() {
  MpcControllerOptions options;
  options.max_solver_time_s = 100.0;
  return options;
}

// Distance from p to the axis-aligned box (c, half), 0 inside.
inline double DistanceToBox(const Eigen::Vector3d& p, const Eigen::Vector3d& c,
                            const Eigen::Vector3d& half) {
  return ((p - c).cwiseAbs() - half).cwiseMax(0.0).norm();
}

}  // namespace mpc_test
}  // namespace vantage
