# Tests of the mission executor, the flight log and vantage-fly (issue 4, parts 5 and 6),
# and the merged flight-stack bench.
vantage_test(flight_mission_executor_test
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/mission_executor_test.cc
  LIBS vantage_flight vantage_formats_json vantage_formats_maps)
vantage_test(flight_track_memory_test
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/track_memory_test.cc
  LIBS vantage_flight)
vantage_test(flight_log_test
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/flight_log_test.cc
  LIBS vantage_flight)
if(TARGET vantage-fly)
  add_dependencies(flight_mission_executor_test vantage-fly)
  target_compile_definitions(flight_mission_executor_test PRIVATE
    VANTAGE_FLY_BINARY="$<TARGET_FILE:vantage-fly>")
  # The onboard binary must not load PCL, CGAL or VTK.
  add_test(NAME vantage_fly_links_no_pcl_cgal_vtk
    COMMAND sh -c "ldd \"$0\" > /dev/null && ! ldd \"$0\" | grep -Ei 'libpcl|libcgal|libvtk'"
            $<TARGET_FILE:vantage-fly>)
endif()
# Merged bench: the scene code of the two part benches, compiled without their main().
vantage_bench(flight_bench
  SOURCES
    ${CMAKE_CURRENT_SOURCE_DIR}/flight_bench.cc
    ${CMAKE_CURRENT_SOURCE_DIR}/flight_control_bench.cc
    ${CMAKE_CURRENT_SOURCE_DIR}/flight_map_bench.cc
  LIBS vantage_flight)
target_compile_definitions(flight_bench PRIVATE VANTAGE_FLIGHT_BENCH_MERGED)
