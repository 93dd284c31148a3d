# vantage_formats_onboard_map: loads a mission's reference OctoMap into the onboard map (shared
# by vantage-fly and vantage sim). OctoMap through vantage_flight; no PCL or CGAL.
add_library(vantage_formats_onboard_map STATIC
  ${CMAKE_CURRENT_LIST_DIR}/onboard_map.cc
)
target_link_libraries(vantage_formats_onboard_map
  PUBLIC vantage_flight vantage_common
  PRIVATE vantage_formats_json)
vantage_target_defaults(vantage_formats_onboard_map)
