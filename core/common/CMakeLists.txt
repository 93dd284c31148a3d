# vantage_common: types shared by every layer. Depends on Eigen only.
add_library(vantage_common STATIC
  camera.cc
  interrupt.cc
  status.cc
)
target_link_libraries(vantage_common PUBLIC Eigen3::Eigen)
vantage_target_defaults(vantage_common)
