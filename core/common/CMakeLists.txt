# vantage_common: types shared by every layer. Depends on Eigen only.
add_library(vantage_common STATIC
  angles.cc
  camera.cc
  interrupt.cc
  percentiles.cc
  status.cc
  worker_thread.cc
)
find_package(Threads REQUIRED)
target_link_libraries(vantage_common PUBLIC Eigen3::Eigen Threads::Threads)
vantage_library(vantage_common)

vantage_install_headers()
