# vantage_formats_maps: surface-map readers (PLY, OBJ, STL, OFF, PCD, XYZ, OctoMap), SHA-256 and
# the reference OctoMap writer. PCL, CGAL and OctoMap are private: the headers expose std and
# Eigen types only. PCL and CGAL are included by map_reader.cc alone.
add_library(vantage_formats_maps STATIC
  ${CMAKE_CURRENT_LIST_DIR}/map_reader.cc
  ${CMAKE_CURRENT_LIST_DIR}/octomap_writer.cc
  ${CMAKE_CURRENT_LIST_DIR}/internal/header_text.cc
  ${CMAKE_CURRENT_LIST_DIR}/mesh_header.cc
  ${CMAKE_CURRENT_LIST_DIR}/pcd_header.cc
)
target_link_libraries(vantage_formats_maps
  PUBLIC vantage_common vantage_formats_json
  PRIVATE ${PCL_LIBRARIES} CGAL::CGAL ${OCTOMAP_LIBRARIES})
target_include_directories(vantage_formats_maps SYSTEM PRIVATE
  ${PCL_INCLUDE_DIRS} ${OCTOMAP_INCLUDE_DIRS})
target_compile_definitions(vantage_formats_maps PRIVATE ${PCL_DEFINITIONS})
vantage_target_defaults(vantage_formats_maps)
