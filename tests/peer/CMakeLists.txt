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
set_tests_properties(mavlink_peer_test PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120)
