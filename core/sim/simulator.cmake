# vantage_simulator: the closed loop of `vantage sim` (world, sensors and vehicle of vantage_sim
# around the onboard mission executor of vantage_flight), with its fault injection. No PCL, CGAL
# or nlohmann.
add_library(vantage_simulator STATIC ${CMAKE_CURRENT_LIST_DIR}/simulator.cc)
target_link_libraries(vantage_simulator PUBLIC vantage_sim vantage_flight vantage_common)
vantage_target_defaults(vantage_simulator)
