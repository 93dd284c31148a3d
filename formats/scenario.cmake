# vantage_formats_scenario: scenario reader, sim report.json and trajectory.csv writers.
# nlohmann-json stays private; Eigen and std in the header.
add_library(vantage_formats_scenario STATIC
  ${CMAKE_CURRENT_LIST_DIR}/scenario_json.cc
)
target_link_libraries(vantage_formats_scenario
  PUBLIC vantage_sim vantage_common
  PRIVATE vantage_formats_json nlohmann_json::nlohmann_json)
vantage_target_defaults(vantage_formats_scenario)
# The renderer is listed here so that formats/CMakeLists.txt needs a single include line.
include(${CMAKE_CURRENT_LIST_DIR}/pictures.cmake)
