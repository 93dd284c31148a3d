#include "tests/support/shared_data.h"

#include <gtest/gtest-spi.h>
#include <gtest/gtest.h>

namespace vantage::testing {
namespace {

void NeedsAFileThatIsNotThere() { VANTAGE_SHARED_MISSING("no_such_file.ply is absent"); }

// With ../shared present, a missing file fails the test instead of skipping it.
TEST(SharedDataTest, AMissingFileFailsWhenTheSharedFolderIsPresent) {
  if (!SharedDataPresent()) GTEST_SKIP() << "no shared folder here: the failure path needs one";
  EXPECT_FATAL_FAILURE(NeedsAFileThatIsNotThere(), "a file this test needs is not");
}

}  // namespace
}  // namespace vantage::testing
