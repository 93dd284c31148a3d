# vantage_formats_mavlink: the MAVLink v2 codec for the messages vantage-fly uses, and the
# .tlog telemetry log (docs/onboard.md). std only: vantage-fly and the SITL peer link it.
add_library(vantage_formats_mavlink STATIC
  ${CMAKE_CURRENT_LIST_DIR}/mavlink.cc
  ${CMAKE_CURRENT_LIST_DIR}/tlog.cc
)
vantage_target_defaults(vantage_formats_mavlink)
