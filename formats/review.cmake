# Mission review (docs/review.md): semantic checks, semantic diff and the line view that
# `vantage validate`, `vantage diff` and `vantage show` print. Only std, Eigen and
# nlohmann-json (private): no PCL, CGAL or OctoMap, so the onboard runtime can link the checks.
add_library(vantage_formats_mission_check STATIC
  ${CMAKE_CURRENT_LIST_DIR}/mission_check.cc
)
target_link_libraries(vantage_formats_mission_check
  PUBLIC vantage_common vantage_formats_json
  PRIVATE nlohmann_json::nlohmann_json)
vantage_target_defaults(vantage_formats_mission_check)
add_library(vantage_formats_mission_diff STATIC
  ${CMAKE_CURRENT_LIST_DIR}/mission_diff.cc
  ${CMAKE_CURRENT_LIST_DIR}/mission_show.cc
)
target_link_libraries(vantage_formats_mission_diff
  PUBLIC vantage_common
  PRIVATE vantage_formats_json nlohmann_json::nlohmann_json)
vantage_target_defaults(vantage_formats_mission_diff)
