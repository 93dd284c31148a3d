# vantage_planning_options: the planner's settings, without PCL, so that formats and the
# onboard runtime can read and echo them.
add_library(vantage_planning_options STATIC
  planner_options.cc
)
target_link_libraries(vantage_planning_options PUBLIC vantage_common)
vantage_library(vantage_planning_options)

# vantage_planning: the global planner (Alg. 1). PCL and CGAL appear in .cc files only.
add_library(vantage_planning STATIC
  coverage.cc
  free_space.cc
  global_planner.cc
  inspection_targets.cc
  path_costs.cc
  refinement.cc
  segmentation.cc
  surface_sampling.cc
  viewpoint_generation.cc
)
target_link_libraries(vantage_planning
  PUBLIC vantage_planning_options vantage_geometry vantage_tsp
  PRIVATE ${PCL_LIBRARIES} Threads::Threads)
target_include_directories(vantage_planning SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(vantage_planning PRIVATE ${PCL_DEFINITIONS})
vantage_library(vantage_planning)

vantage_install_headers()
