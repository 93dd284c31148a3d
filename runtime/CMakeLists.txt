# vantage-fly: the onboard runtime. Links the flight library and the PCL-free JSON formats
# only; a CTest test checks with ldd that no PCL, CGAL or VTK library comes in.

# The vehicle adapters and links (docs/onboard.md): UDP and serial links, and the MAVLink v2
# PX4 offboard adapter. The executor's VehicleInterface comes from vantage_flight.
# vantage_runtime_link (links alone) is also what `vantage sim --sitl` talks through.
add_library(vantage_runtime_link STATIC
  link.cc
)
target_link_libraries(vantage_runtime_link PUBLIC vantage_common)
vantage_library(vantage_runtime_link)

add_library(vantage_runtime_mavlink STATIC
  mavlink_vehicle.cc
  sensor_channel_source.cc
  status_reporter.cc
)
target_link_libraries(vantage_runtime_mavlink PUBLIC vantage_flight vantage_common
  vantage_runtime_link PRIVATE vantage_formats_mavlink vantage_formats_sensor_channel)
vantage_library(vantage_runtime_mavlink)

add_executable(vantage-fly
  main.cc
  dry_run_vehicle.cc
)
target_link_libraries(vantage-fly PRIVATE vantage_flight vantage_formats_json vantage_formats_onboard_map
  vantage_formats_mission_check vantage_runtime_mavlink vantage_formats_mavlink
  CLI11::CLI11)
target_compile_definitions(vantage-fly PRIVATE VANTAGE_VERSION="${PROJECT_VERSION}")
vantage_target_defaults(vantage-fly)
install(TARGETS vantage-fly RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
vantage_installed_rpath(vantage-fly)

# dry_run_vehicle.h belongs to vantage-fly, not to a library.
vantage_install_headers(EXCLUDE dry_run_vehicle.h)
