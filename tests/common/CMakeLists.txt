vantage_test(common_test
  SOURCES angles_test.cc percentiles_test.cc status_test.cc camera_test.cc typed_id_test.cc worker_thread_test.cc
  LIBS vantage_common)
