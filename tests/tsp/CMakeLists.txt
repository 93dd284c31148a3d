vantage_test(tsp_test
  SOURCES tsp_solver_test.cc tour_array_test.cc
  LIBS vantage_tsp vantage_formats_tsplib)

vantage_bench(tsp_bench
  SOURCES tsp_bench.cc
  LIBS vantage_tsp vantage_formats_tsplib)
