#include "core/planning/planner_options.h"

#include <cmath>
#include <limits>
#include <string>

#include <gtest/gtest.h>

namespace vantage {
namespace {

// The field Validate() names, or "" when the options are valid.
std::string Broken(const PlannerOptions& o) {
  const Status s = o.Validate();
  return s.ok() ? "" : s.message();
}

TEST(PlannerOptionsTest, DefaultsAreValid) { EXPECT_EQ(Broken(PlannerOptions()), ""); }

TEST(PlannerOptionsTest, ValidateNamesTheBrokenField) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  struct Case {
    const char* field;
    void (*edit)(PlannerOptions*, double);
    double value;
  };
  const Case cases[] = {
      {"start_yaw_rad", [](PlannerOptions* o, double v) { o->start_yaw_rad = v; }, nan},
      {"sample_spacing_m", [](PlannerOptions* o, double v) { o->sample_spacing_m = v; }, 0.001},
      {"grid_resolution_m", [](PlannerOptions* o, double v) { o->grid_resolution_m = v; }, 1e-6},
      {"bounds_margin_m", [](PlannerOptions* o, double v) { o->bounds_margin_m = v; }, 1000.0},
      {"bounds_margin_m", [](PlannerOptions* o, double v) { o->bounds_margin_m = v; }, nan},
      {"tsp_trials", [](PlannerOptions* o, double v) { o->tsp_trials = static_cast<int>(v); }, 2e9},
      {"cost_neighbours",
       [](PlannerOptions* o, double v) { o->cost_neighbours = static_cast<int>(v); }, 1e6},
      {"capture_hold_s", [](PlannerOptions* o, double v) { o->capture_hold_s = v; }, 1e9},
      {"merge_tau_max", [](PlannerOptions* o, double v) { o->merge_tau_max = static_cast<int>(v); },
       1e6},
      {"merge_max_distance_m", [](PlannerOptions* o, double v) { o->merge_max_distance_m = v; },
       std::numeric_limits<double>::infinity()},
      {"segmentation.normal_neighbours",
       [](PlannerOptions* o, double v) { o->segmentation.normal_neighbours = static_cast<int>(v); },
       1e6},
  };
  for (const Case& c : cases) {
    PlannerOptions o;
    c.edit(&o, c.value);
    EXPECT_EQ(Broken(o).rfind(c.field, 0), 0u) << c.field << " = " << c.value << ": " << Broken(o);
  }
}

TEST(PlannerOptionsTest, EnumNamesRoundTripAndUnknownNamesAreRefused) {
  for (CostModel m : {CostModel::kGeodesic, CostModel::kStraightLine}) {
    CostModel parsed = m == CostModel::kGeodesic ? CostModel::kStraightLine : CostModel::kGeodesic;
    ASSERT_TRUE(ParseCostModel(CostModelName(m), &parsed));
    EXPECT_EQ(parsed, m);
    EXPECT_NE(CostModelNames().find(CostModelName(m)), std::string::npos);
  }
  for (TargetSurfaces t : {TargetSurfaces::kVertical, TargetSurfaces::kAll}) {
    TargetSurfaces parsed =
        t == TargetSurfaces::kAll ? TargetSurfaces::kVertical : TargetSurfaces::kAll;
    ASSERT_TRUE(ParseTargetSurfaces(TargetSurfacesName(t), &parsed));
    EXPECT_EQ(parsed, t);
    EXPECT_NE(TargetSurfacesNames().find(TargetSurfacesName(t)), std::string::npos);
  }
  CostModel model = CostModel::kGeodesic;
  EXPECT_FALSE(ParseCostModel("straight", &model));  // Only the CLI takes the old name.
  EXPECT_FALSE(ParseCostModel("", &model));
  EXPECT_EQ(model, CostModel::kGeodesic);
  TargetSurfaces targets = TargetSurfaces::kVertical;
  EXPECT_FALSE(ParseTargetSurfaces("walls", &targets));
  EXPECT_EQ(targets, TargetSurfaces::kVertical);
  EXPECT_STREQ(CostModelName(PlannerOptions().cost_model), "geodesic");
}

}  // namespace
}  // namespace vantage
