// libFuzzer harness for the TSPLIB reader (formats/tsplib.h). Bad input must end in an
// InputError; distances of an accepted instance are read too (indices, weight types).
#include <cstddef>
#include <cstdint>

#include "core/common/errors.h"
#include "formats/tsplib.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = vantage::fuzz::WriteInput(data, size, ".tsp");
  try {
    const vantage::TsplibInstance instance = vantage::ReadTsplib(path);
    const int n = instance.dimension;
    for (int i = 0; i < n && i < 64; ++i) {
      for (int j = 0; j < n && j < 64; ++j) (void)instance.Distance(i, j);
    }
  } catch (const vantage::InputError&) {
  }
  return 0;
}
