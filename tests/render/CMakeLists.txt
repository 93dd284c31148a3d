# The renderer (core/render) and the picture files it is written to (formats/picture_files).
if(TARGET vantage_render AND TARGET vantage_formats_pictures)
  vantage_test(render_test
    SOURCES render_test.cc
    LIBS vantage_render vantage_formats_pictures vantage_formats_scenario)
endif()
