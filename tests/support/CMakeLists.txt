# Helpers shared by the tests (tests/support/*.h) and their own test.
vantage_test(test_support_test
  SOURCES shared_data_test.cc
  LIBS)

# The executor's scripted corridor world (executor_test_world.h): the executor's tests
# (tests/flight/mission_executor*_test.cc) and the vantage-fly end-to-end test fly it.
add_library(vantage_test_executor_world STATIC executor_test_world.cc)
target_link_libraries(vantage_test_executor_world PUBLIC vantage_flight GTest::gtest)
vantage_target_defaults(vantage_test_executor_world)
