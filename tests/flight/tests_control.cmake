# Tests and bench of the B-spline planner and the MPC (issue 4, parts 2 and 3).
vantage_test(flight_control_test
  SOURCES
    ${CMAKE_CURRENT_SOURCE_DIR}/boxed_least_squares_test.cc
    ${CMAKE_CURRENT_SOURCE_DIR}/bspline_test.cc
    ${CMAKE_CURRENT_SOURCE_DIR}/bspline_planner_test.cc
    ${CMAKE_CURRENT_SOURCE_DIR}/give_way_test.cc
    ${CMAKE_CURRENT_SOURCE_DIR}/mpc_controller_test.cc
  LIBS vantage_flight)
vantage_bench(flight_control_bench
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/flight_control_bench.cc
  LIBS vantage_flight)
