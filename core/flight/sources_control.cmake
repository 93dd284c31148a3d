# B-spline static planner and Ceres MPC (issue 4, parts 2 and 3).
list(APPEND VANTAGE_FLIGHT_SOURCES
  ${CMAKE_CURRENT_SOURCE_DIR}/boxed_least_squares.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/bspline.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/bspline_planner.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/give_way.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/mpc_controller.cc
)
