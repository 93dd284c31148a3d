// Uses one public API of vantage::flight and one of vantage::planning through the installed
// package, and checks what they return. Exits 0 when both behave, 1 otherwise.
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/common/mission.h"
#include "core/common/status.h"
#include "core/flight/bspline.h"
#include "core/planning/global_planner.h"
#include "core/planning/planner_options.h"

namespace {

int failures = 0;

void Expect(bool condition, const char* what) {
  if (!condition) {
    std::fprintf(stderr, "vantage_consumer: FAILED: %s\n", what);
    ++failures;
  }
}

// A cubic uniform B-spline over evenly spaced control points on the x axis is that line,
// flown at the control-point spacing over the knot span: here 1 m / 0.5 s = 2 m/s, starting
// at (Q0 + 4 Q1 + Q2) / 6 = 1 m.
void CheckBSpline() {
  Eigen::Matrix3Xd control_points_W = Eigen::Matrix3Xd::Zero(3, 6);
  for (int i = 0; i < 6; ++i) control_points_W(0, i) = i;
  Expect(vantage::UniformBSpline::Check(4, control_points_W, 0.5).ok(),
         "the spline's arguments are valid");
  const vantage::UniformBSpline spline(4, control_points_W, 0.5);
  Expect(!spline.empty(), "the spline is not empty");
  Expect(std::abs(spline.duration_s() - 1.5) < 1e-12, "three spans of 0.5 s");
  const Eigen::Vector3d p = spline.Position(0.75);
  const Eigen::Vector3d v = spline.Velocity(0.75);
  Expect((p - Eigen::Vector3d(2.5, 0.0, 0.0)).norm() < 1e-9, "position 2.5 m at 0.75 s");
  Expect((v - Eigen::Vector3d(2.0, 0.0, 0.0)).norm() < 1e-9, "velocity 2 m/s");
}

// The default planner options are valid, and PlanMission refuses a broken one before it
// looks at the map.
void CheckPlanner() {
  vantage::PlannerOptions options;
  Expect(options.Validate().ok(), "the default planner options are valid");
  options.sample_spacing_m = -1.0;
  vantage::ReferenceSurface map;
  vantage::Mission mission;
  std::vector<Eigen::Vector3d> obstacles_W;
  const vantage::PlanSummary summary =
      vantage::PlanMission(map, options, nullptr, &mission, &obstacles_W);
  Expect(summary.status.code() == vantage::StatusCode::kInvalidArgument,
         "PlanMission refuses a negative sample spacing");
  Expect(summary.status.message().find("sample_spacing_m") != std::string::npos,
         "the refusal names sample_spacing_m");
}

}  // namespace

int main() {
  CheckBSpline();
  CheckPlanner();
  if (failures == 0) std::printf("vantage_consumer: ok\n");
  return failures == 0 ? 0 : 1;
}
