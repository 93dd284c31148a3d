# The independent-peer test of the MAVLink v2 codec (issue 14): node-mavlink, pinned in
# tests/peer/package-lock.json and installed by scripts/install-node-deps.sh, decodes the frames
# that mavlink_peer_tool encodes with formats/mavlink.h, and encodes frames that the tool
# decodes (tests/peer/mavlink_peer_test.js says what is compared). mavlink_peer_tool is a
# test-only executable. Without node or tests/peer/node_modules the test skips (exit 77),
# except in CI (CI=true), where it fails.
add_executable(mavlink_peer_tool mavlink_peer_tool.cc)
target_link_libraries(mavlink_peer_tool PRIVATE vantage_formats_mavlink)
vantage_target_defaults(mavlink_peer_tool)

# sh checks for node, so that a machine without it skips (or fails in CI) like one without
# node_modules; the script checks the rest.
add_test(NAME mavlink_peer_test
  COMMAND sh -c "if ! command -v node >/dev/null 2>&1; then echo 'mavlink_peer_test: node is not installed (Debian package nodejs)' >&2; if [ \"$CI\" = true ]; then exit 1; fi; exit 77; fi; exec node \"$0\" \"$1\""
          ${CMAKE_CURRENT_SOURCE_DIR}/mavlink_peer_test.js $<TARGET_FILE:mavlink_peer_tool>)
set_tests_properties(mavlink_peer_test PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120
  LABELS "unit;peer")
add_dependencies(vantage_unit_tests mavlink_peer_tool)

# The independent peer of vantage-fly itself (issue 14): tests/peer/fly_peer_test.js plays PX4
# with node-mavlink alone (the autopilot model in px4_model.js), and the LiDAR on the sensor channel with a sender written from
# docs/onboard.md, for `vantage-fly --connect` over loopback UDP: one flight to the time limit
# and one refusal without LiDAR (the script says what is checked). Skips like mavlink_peer_test.
add_test(NAME fly_peer_test
  COMMAND sh -c "if ! command -v node >/dev/null 2>&1; then echo 'fly_peer_test: node is not installed (Debian package nodejs)' >&2; if [ \"$CI\" = true ]; then exit 1; fi; exit 77; fi; exec node \"$0\" \"$1\" \"$2\""
          ${CMAKE_CURRENT_SOURCE_DIR}/fly_peer_test.js $<TARGET_FILE:vantage-fly>
          ${PROJECT_SOURCE_DIR}/samples/missions/office_floor.mission.json)
set_tests_properties(fly_peer_test PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120
  LABELS "system;peer")
# Tests are not targets: this one makes `make fly_peer_test_deps` (and `make all`) build the
# binary the test runs.
add_custom_target(fly_peer_test_deps ALL)
add_dependencies(fly_peer_test_deps vantage-fly)
