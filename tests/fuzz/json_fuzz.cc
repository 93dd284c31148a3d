// libFuzzer harness for the JSON readers: mission (MissionFromJson), scenario
// (ScenarioFromJson) and planner options (ApplyPlannerOptionsJson), chosen by
// VANTAGE_FUZZ_JSON = 1, 2 or 3. Bad input must end in an InputError.
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/common/errors.h"
#include "core/planning/planner_options.h"
#include "formats/mission_json.h"
#include "formats/options_json.h"
#include "formats/scenario_json.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
#if VANTAGE_FUZZ_JSON == 1
    (void)vantage::MissionFromJson(text, "fuzz.json");
#elif VANTAGE_FUZZ_JSON == 2
    (void)vantage::ScenarioFromJson(text, "/nonexistent/fuzz.json");
#else
    vantage::PlannerOptions options;
    vantage::ApplyPlannerOptionsJson(text, "fuzz.json", &options);
    (void)options.Validate();
#endif
  } catch (const vantage::InputError&) {
  }
  return 0;
}
