# Occupancy map and view-angle planner sources of vantage_flight (issue 4, parts 1 and 4).
list(APPEND VANTAGE_FLIGHT_SOURCES
  ${CMAKE_CURRENT_SOURCE_DIR}/occupancy_map.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/view_angle_planner.cc
)
