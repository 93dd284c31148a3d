# Tests and bench of the occupancy map and the view-angle planner (issue 4, parts 1 and 4).
vantage_test(flight_occupancy_map_test SOURCES occupancy_map_test.cc LIBS vantage_flight)
vantage_test(flight_view_angle_planner_test SOURCES view_angle_planner_test.cc LIBS vantage_flight)
vantage_bench(flight_map_bench SOURCES flight_map_bench.cc LIBS vantage_flight)
