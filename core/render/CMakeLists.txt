# vantage_render: top-down pictures of a mission or a flight (RGB image, PNG and SVG bytes) and
# the coloured coverage PLY, all in memory; formats/picture_files writes them. Drawing is not a
# file format, so the renderer is a library of its own. libpng stays private; the header
# exposes std and Eigen types only.
find_package(PNG REQUIRED)
add_library(vantage_render STATIC
  render.cc
  render_png.cc
  render_svg.cc
)
target_link_libraries(vantage_render
  PUBLIC vantage_sim vantage_common
  PRIVATE PNG::PNG)
vantage_library(vantage_render)

vantage_install_headers()
