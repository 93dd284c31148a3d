# The installed CMake package (docs/architecture.md, "Using Vantage from another project"):
# package_test.sh installs this build tree into a temporary prefix, then configures, builds
# and runs tests/package/consumer, a project of its own that finds the package with
# find_package(vantage) and links vantage::flight and vantage::planning. It needs the whole
# tree built (what `cmake --install` copies). About 11 s on the 2-core machine, most of it
# PCL's CMake config and the consumer's compile.
# An instrumented build (VANTAGE_SANITIZE) passes its sanitizers to the consumer's link.
set(consumer_link_flags "")
if(VANTAGE_SANITIZE)
  set(consumer_link_flags "-fsanitize=${VANTAGE_SANITIZE}")
endif()
add_test(NAME package_consumer_test
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/package_test.sh ${PROJECT_BINARY_DIR}
          ${CMAKE_CURRENT_SOURCE_DIR}/consumer ${PROJECT_SOURCE_DIR} ${CMAKE_CXX_COMPILER}
          "${consumer_link_flags}")
set_tests_properties(package_consumer_test PROPERTIES LABELS "system;package" TIMEOUT 600)
