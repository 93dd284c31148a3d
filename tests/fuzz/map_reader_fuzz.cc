// libFuzzer harness for the surface-map readers (formats/map_reader.h), one binary per file
// extension (VANTAGE_FUZZ_EXTENSION, e.g. ".pcd"). Bad input must end in an InputError; any
// crash, sanitizer report, other exception, or allocation beyond -malloc_limit_mb is a bug.
#include <cstddef>
#include <cstdint>

#include "core/common/errors.h"
#include "formats/map_reader.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = vantage::fuzz::WriteInput(data, size, VANTAGE_FUZZ_EXTENSION);
  vantage::MapReadOptions options;
  // Small enough that every accepted input stays within the fuzzer's memory limit; a header
  // that claims more is refused before anything is allocated.
  options.max_points = 200'000;
  try {
    (void)vantage::ReadSurfaceMap(path, options);
  } catch (const vantage::InputError&) {
  }
  return 0;
}
