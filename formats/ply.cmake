# vantage_formats_ply: the binary PLY writer of the sample maps and of `vantage scenario
# generate`. Std and Eigen only (the reader is in vantage_formats_maps).
add_library(vantage_formats_ply STATIC
  ${CMAKE_CURRENT_LIST_DIR}/ply_writer.cc
)
target_link_libraries(vantage_formats_ply PUBLIC Eigen3::Eigen)
vantage_target_defaults(vantage_formats_ply)
