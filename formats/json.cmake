# vantage_formats_json: mission, options (and later scenario and flight-log) JSON.
# nlohmann-json stays private; no PCL or CGAL, so the onboard runtime can link it.
add_library(vantage_formats_json STATIC
  ${CMAKE_CURRENT_LIST_DIR}/atomic_file.cc
  ${CMAKE_CURRENT_LIST_DIR}/internal/json_util.cc
  ${CMAKE_CURRENT_LIST_DIR}/mission_json.cc
  ${CMAKE_CURRENT_LIST_DIR}/mission_structure.cc
  ${CMAKE_CURRENT_LIST_DIR}/options_json.cc
  ${CMAKE_CURRENT_LIST_DIR}/sha256.cc
)
target_link_libraries(vantage_formats_json
  PUBLIC vantage_common vantage_planning_options
  PRIVATE nlohmann_json::nlohmann_json)
vantage_target_defaults(vantage_formats_json)
