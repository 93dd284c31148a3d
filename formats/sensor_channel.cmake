# vantage_formats_sensor_channel: the sensor channel's datagrams (LiDAR scans and obstacle
# tracks over UDP; docs/onboard.md). Eigen only.
add_library(vantage_formats_sensor_channel STATIC
  ${CMAKE_CURRENT_LIST_DIR}/sensor_channel.cc
)
target_link_libraries(vantage_formats_sensor_channel PUBLIC Eigen3::Eigen)
vantage_target_defaults(vantage_formats_sensor_channel)
