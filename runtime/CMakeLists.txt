# vantage-fly: the onboard runtime. Links the flight library and the PCL-free JSON formats
# only; a CTest test checks with ldd that no PCL, CGAL or VTK library comes in.
add_executable(vantage-fly
  main.cc
  dry_run_vehicle.cc
)
target_link_libraries(vantage-fly PRIVATE vantage_flight vantage_formats_json vantage_formats_onboard_map
  vantage_formats_mission_check
  CLI11::CLI11)
target_compile_definitions(vantage-fly PRIVATE VANTAGE_VERSION="${PROJECT_VERSION}")
vantage_target_defaults(vantage-fly)
