# The onboard runtime's adapters (docs/onboard.md): links, and the MAVLink PX4 offboard adapter
# against a model of PX4's offboard behaviour (fake_px4.h) over an in-memory link and a manual
# clock, so the handshake and the failsafes run in simulated time; the status lines for the
# ground station.
vantage_test(runtime_mavlink_test
  SOURCES link_test.cc mavlink_vehicle_test.cc status_reporter_test.cc
  LIBS vantage_runtime_mavlink vantage_formats_mavlink)

# vantage-fly itself: a tiny mission flown end to end with --dry-run, and what it refuses; and
# the lean binary's link line.
if(TARGET vantage-fly)
  vantage_test(runtime_vantage_fly_test
    SOURCES vantage_fly_test.cc
    LIBS vantage_test_executor_world vantage_formats_json vantage_formats_maps)
  add_dependencies(runtime_vantage_fly_test vantage-fly)
  target_compile_definitions(runtime_vantage_fly_test PRIVATE
    VANTAGE_FLY_BINARY="$<TARGET_FILE:vantage-fly>")
  # The onboard binary must not load PCL, CGAL or VTK.
  add_test(NAME vantage_fly_links_no_pcl_cgal_vtk
    COMMAND sh -c "ldd \"$0\" > /dev/null && ! ldd \"$0\" | grep -Ei 'libpcl|libcgal|libvtk'"
            $<TARGET_FILE:vantage-fly>)
  set_tests_properties(vantage_fly_links_no_pcl_cgal_vtk PROPERTIES LABELS unit)
  add_dependencies(vantage_unit_tests vantage-fly)
endif()
