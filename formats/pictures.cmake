# vantage_formats_pictures: the renderer's pictures (core/render) as files, written atomically.
add_library(vantage_formats_pictures STATIC
  ${CMAKE_CURRENT_LIST_DIR}/picture_files.cc
)
target_link_libraries(vantage_formats_pictures
  PUBLIC vantage_render vantage_sim vantage_common
  PRIVATE vantage_formats_json)
vantage_target_defaults(vantage_formats_pictures)
