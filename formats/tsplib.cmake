# vantage_formats_tsplib: the TSPLIB95 reader (.tsp, .atsp, .tour) of the TSP tests, bench and
# fuzz harness.
add_library(vantage_formats_tsplib STATIC
  ${CMAKE_CURRENT_LIST_DIR}/tsplib.cc
)
target_link_libraries(vantage_formats_tsplib PUBLIC vantage_tsp vantage_common)
vantage_target_defaults(vantage_formats_tsplib)
