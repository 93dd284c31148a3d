# vantage_tsp: TSP / open-path solver (iterated Lin-Kernighan). The TSPLIB reader is in formats/.
# Depends on vantage_common only; no PCL/CGAL.
add_library(vantage_tsp STATIC
  candidates.cc
  local_search.cc
  tour_array.cc
  tsp_solver.cc
)
target_link_libraries(vantage_tsp PUBLIC vantage_common PRIVATE Threads::Threads)
vantage_library(vantage_tsp)

vantage_install_headers()
