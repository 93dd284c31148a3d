# Mission executor and flight log of vantage_flight (issue 4, parts 5 and 6).
list(APPEND VANTAGE_FLIGHT_SOURCES
  ${CMAKE_CURRENT_SOURCE_DIR}/flight_log.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/mission_executor.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/track_memory.cc
)
