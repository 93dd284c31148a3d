#include "formats/sha256.h"

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "core/common/errors.h"
#include "tests/support/shared_data.h"

namespace vantage {
namespace {

// Test vectors from NIST (FIPS 180-4 examples, "SHA256.pdf" and the CAVP short messages).
TEST(Sha256Test, EmptyMessage) {
  EXPECT_EQ(Sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
}

TEST(Sha256Test, Abc) {
  EXPECT_EQ(Sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
}

TEST(Sha256Test, TwoBlockMessage448Bits) {
  EXPECT_EQ(Sha256Hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
}

TEST(Sha256Test, OneMillionA) {
  EXPECT_EQ(Sha256Hex(std::string(1000000, 'a')),
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST(Sha256Test, PaddingBoundaries) {
  // 55, 56 and 64 bytes straddle the point where the length no longer fits in the block.
  EXPECT_EQ(Sha256Hex(std::string(55, 'a')),
            "9f4390f8d30c2dd92ec9f095b65e2b9ae9b0a925a5258e241c9f1e910f734318");
  EXPECT_EQ(Sha256Hex(std::string(56, 'a')),
            "b35439a4ac6f0948b6d6f9e3c6af0f5f590ce20f1bde7090ef7970686ec6738a");
  EXPECT_EQ(Sha256Hex(std::string(64, 'a')),
            "ffe054fe7ae0cb6dc65c3af9b61d5209f439851db43d0ba5997337df154668eb");
}

TEST(Sha256Test, FileMatchesInMemoryHash) {
  const std::filesystem::path path =
      std::filesystem::temp_directory_path() / "vantage_sha256_test.bin";
  std::string bytes;
  for (int i = 0; i < 200000; ++i) bytes.push_back(static_cast<char>((i * 7919) & 0xff));
  {
    std::ofstream out(path, std::ios::binary);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  }
  EXPECT_EQ(Sha256OfFile(path.string()), Sha256Hex(bytes));
  std::filesystem::remove(path);
}

TEST(Sha256Test, SharedMapChecksumsMatchSha256Sums) {
  const std::string dir = std::string(VANTAGE_SHARED_DIR) + "/maps";
  std::ifstream sums(dir + "/SHA256SUMS");
  if (!sums) VANTAGE_SHARED_MISSING("shared maps not found at " << dir);
  std::string hash, name;
  int checked = 0;
  while (sums >> hash >> name) {
    EXPECT_EQ(Sha256OfFile(dir + "/" + name), hash) << name;
    ++checked;
  }
  EXPECT_EQ(checked, 9);
}

TEST(Sha256Test, MissingFileThrowsInputError) {
  EXPECT_THROW(Sha256OfFile("/nonexistent/vantage/file.ply"), InputError);
  EXPECT_THROW(Sha256OfFile(std::filesystem::temp_directory_path().string()), InputError);
}

}  // namespace
}  // namespace vantage
