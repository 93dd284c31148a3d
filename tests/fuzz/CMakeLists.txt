# libFuzzer harnesses (docs/reliability.md), built only with -DVANTAGE_FUZZ=ON and clang:
#   CC=clang-14 CXX=clang++-14 cmake -S . -B build-fuzz -DVANTAGE_FUZZ=ON
#   cmake --build build-fuzz --target vantage_fuzzers
# or simply scripts/fuzz.sh. Every target is built with ASan and UBSan (top-level CMakeLists).
add_custom_target(vantage_fuzzers)

function(vantage_fuzzer name)
  cmake_parse_arguments(F "" "" "SOURCES;LIBS;DEFINES" ${ARGN})
  add_executable(${name} ${F_SOURCES})
  target_link_libraries(${name} PRIVATE ${F_LIBS})
  target_compile_definitions(${name} PRIVATE ${F_DEFINES})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  vantage_target_defaults(${name})
  add_dependencies(vantage_fuzzers ${name})
endfunction()

foreach(ext ply pcd obj stl off xyz bt)
  vantage_fuzzer(fuzz_map_${ext}
    SOURCES map_reader_fuzz.cc
    LIBS vantage_formats_maps
    DEFINES VANTAGE_FUZZ_EXTENSION=".${ext}")
endforeach()
vantage_fuzzer(fuzz_mission_json SOURCES json_fuzz.cc
  LIBS vantage_formats_json vantage_formats_scenario DEFINES VANTAGE_FUZZ_JSON=1)
vantage_fuzzer(fuzz_scenario_json SOURCES json_fuzz.cc
  LIBS vantage_formats_json vantage_formats_scenario DEFINES VANTAGE_FUZZ_JSON=2)
vantage_fuzzer(fuzz_options_json SOURCES json_fuzz.cc
  LIBS vantage_formats_json vantage_formats_scenario DEFINES VANTAGE_FUZZ_JSON=3)
vantage_fuzzer(fuzz_tsplib SOURCES tsplib_fuzz.cc LIBS vantage_formats_tsplib)
vantage_fuzzer(fuzz_mavlink SOURCES mavlink_fuzz.cc LIBS vantage_formats_mavlink)
vantage_fuzzer(fuzz_sensor_channel SOURCES sensor_channel_fuzz.cc
  LIBS vantage_formats_sensor_channel)
