# The published JSON Schemas against ajv-cli (tests/schema/package.json, installed by
# scripts/install-node-deps.sh) and the C++ readers. Without node the tests skip, except in CI
# (CI=true), where they fail.
vantage_test(mission_schema_test
  SOURCES mission_schema_test.cc
  LIBS vantage_formats_mission_check vantage_formats_json vantage_formats_scenario
       nlohmann_json::nlohmann_json)
