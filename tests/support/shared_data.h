#pragma once
// Tests that read ../shared (VANTAGE_SHARED_DIR): skipped when the folder is absent (a checkout
// without the shared data), failed when it is present but a file the test needs is missing, so
// that a renamed or deleted file cannot turn a test into a silent skip.

#include <filesystem>

#include <gtest/gtest.h>

namespace vantage::testing {

/// Whether the shared data folder exists at all.
inline bool SharedDataPresent() { return std::filesystem::is_directory(VANTAGE_SHARED_DIR); }

}  // namespace vantage::testing

/// Use where a test would skip for want of shared data: `if (!exists(p))
/// VANTAGE_SHARED_MISSING("map " << p << " not found");`
#define VANTAGE_SHARED_MISSING(message)                                        \
  do {                                                                         \
    if (::vantage::testing::SharedDataPresent()) {                             \
      FAIL() << VANTAGE_SHARED_DIR                                             \
             << " is present, but a file this test needs is not: " << message; \
    } else {                                                                   \
      GTEST_SKIP() << message;                                                 \
    }                                                                          \
  } while (0)
