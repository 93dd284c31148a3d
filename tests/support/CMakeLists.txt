# Helpers shared by the tests (tests/support/*.h) and their own test.
vantage_test(test_support_test
  SOURCES shared_data_test.cc
  LIBS)
