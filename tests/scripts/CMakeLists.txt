# scripts/montecarlo.py (docs/montecarlo.md) and scripts/fault_table.py (docs/reliability.md).
# Python 3 standard library only; test_fault_table.py runs in both tests below (its smoke test,
# one room and two 20 s flights, in the second).
#  montecarlo_script_test: its statistics and bookkeeping, and its orchestration (run, resume,
#    shards, merge, table) on tests/scripts/fake_vantage.py, a test double of the CLI that
#    writes canned files (no simulation; a few seconds).
#  montecarlo_smoke_test: end to end with the real vantage on one small room, 20 s flights
#    (about 15 s).
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME montecarlo_script_test
    COMMAND ${Python3_EXECUTABLE} -m unittest discover -s ${CMAKE_CURRENT_SOURCE_DIR}
            -p "test_*.py" -v)
  set_tests_properties(montecarlo_script_test PROPERTIES TIMEOUT 300 LABELS "unit;script")
  if(TARGET vantage)
    add_test(NAME montecarlo_smoke_test
      COMMAND ${Python3_EXECUTABLE} -m unittest discover -s ${CMAKE_CURRENT_SOURCE_DIR}
              -p "test_*.py" -k SmokeTest -v)
    set_tests_properties(montecarlo_smoke_test PROPERTIES TIMEOUT 300 LABELS "system;script"
      ENVIRONMENT "VANTAGE_BIN=$<TARGET_FILE:vantage>")
  endif()
else()
  message(STATUS "python3 not found: the montecarlo script tests are not registered")
endif()
