# vantage_formats_render: top-down PNG (libpng) and SVG pictures, coloured coverage PLY.
# libpng stays private; the header exposes std and Eigen types only.
find_package(PNG REQUIRED)
add_library(vantage_formats_render STATIC
  ${CMAKE_CURRENT_LIST_DIR}/render.cc
)
target_link_libraries(vantage_formats_render
  PUBLIC vantage_sim vantage_common
  PRIVATE vantage_formats_json PNG::PNG)
vantage_target_defaults(vantage_formats_render)
