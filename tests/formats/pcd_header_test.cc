#include "formats/pcd_header.h"

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "core/common/errors.h"

namespace vantage {
namespace {

namespace fs = std::filesystem;

// Writes `bytes` to a file in the test's temporary folder and returns its path.
std::string WriteTemp(const std::string& name, const std::string& bytes) {
  const fs::path dir = fs::temp_directory_path() / "vantage_pcd_header_test";
  fs::create_directories(dir);
  const fs::path p = dir / name;
  std::ofstream(p, std::ios::binary) << bytes;
  return p.string();
}

std::string Header(const std::string& points, const std::string& data,
                   const std::string& count = "COUNT 1 1 1\n") {
  return "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\n"
         "TYPE F F F\n" +
         count + "WIDTH " + points + "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + points +
         "\nDATA " + data + "\n";
}

// The message of the InputError that CheckPcdFile throws, or "" when it accepts the file.
std::string Refusal(const std::string& name, const std::string& bytes) {
  try {
    CheckPcdFile(WriteTemp(name, bytes), 1000);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(PcdHeaderTest, AcceptsWellFormedAsciiAndBinaryFiles) {
  const PcdHeader h =
      CheckPcdFile(WriteTemp("ok.pcd", Header("2", "ascii") + "0 0 0\n1 1 1\n"), 1000);
  EXPECT_EQ(h.fields, (std::vector<std::string>{"x", "y", "z"}));
  EXPECT_EQ(h.points, 2);
  EXPECT_EQ(h.point_bytes, 12);
  EXPECT_EQ(h.data, "ascii");
  // Binary: 2 points of 12 bytes; COUNT may be left out.
  const std::string binary = Header("2", "binary", "") + std::string(24, '\0');
  EXPECT_EQ(Refusal("binary.pcd", binary), "");
  EXPECT_EQ(CheckPcdFile(WriteTemp("binary.pcd", binary), 1000).counts,
            (std::vector<int>{1, 1, 1}));
}

// The inputs that crashed PCL 1.13 (SIGSEGV) or made it allocate what the header claimed.
TEST(PcdHeaderTest, RefusesWhatCrashedPclWithAMessage) {
  EXPECT_NE(Refusal("one_byte.pcd", "x").find("not a PCD file"), std::string::npos);
  EXPECT_NE(Refusal("text.pcd", "hello world\n").find("starts with \"hello\""), std::string::npos);
  EXPECT_NE(Refusal("empty.pcd", "").find("header ends"), std::string::npos);
  // POINTS that the data does not hold.
  EXPECT_NE(Refusal("lying.pcd", Header("500", "binary") + std::string(24, '\0')).find("truncated"),
            std::string::npos);
  // More points than the reader takes.
  EXPECT_NE(Refusal("huge.pcd", Header("200000000", "binary")).find("more than the 1000"),
            std::string::npos);
  // COUNT lists more fields than FIELDS, or a huge count.
  EXPECT_NE(Refusal("count.pcd", Header("1", "ascii", "COUNT 1 1 1 1\n")).find("FIELDS lists 3"),
            std::string::npos);
  EXPECT_NE(
      Refusal("count2.pcd", Header("1", "ascii", "COUNT 1 1 99999999\n")).find("out of range"),
      std::string::npos);
  // WIDTH * HEIGHT against POINTS; a negative or non-numeric count.
  std::string h = Header("4", "ascii");
  h.replace(h.find("WIDTH 4"), 7, "WIDTH 3");
  EXPECT_NE(Refusal("wh.pcd", h).find("is not POINTS"), std::string::npos);
  EXPECT_NE(Refusal("neg.pcd", Header("-3", "ascii")).find("whole number"), std::string::npos);
  EXPECT_NE(Refusal("nan.pcd", Header("1e3", "ascii")).find("whole number"), std::string::npos);
  // Keys out of order, unknown DATA.
  std::string swapped = Header("1", "ascii");
  swapped.replace(swapped.find("SIZE 4 4 4\nTYPE F F F\n"), 22, "TYPE F F F\nSIZE 4 4 4\n");
  EXPECT_NE(Refusal("order.pcd", swapped).find("out of order"), std::string::npos);
  EXPECT_NE(Refusal("data.pcd", Header("1", "zip")).find("is not ascii"), std::string::npos);
  EXPECT_NE(Refusal("size.pcd", "FIELDS x\nSIZE 3\n").find("not 1, 2, 4 or 8"), std::string::npos);
}

TEST(PcdHeaderTest, ChecksTheSizesOfCompressedData) {
  auto compressed = [](uint32_t compressed_bytes, uint32_t raw_bytes, size_t payload) {
    std::string s = Header("2", "binary_compressed");
    s.append(reinterpret_cast<const char*>(&compressed_bytes), 4);
    s.append(reinterpret_cast<const char*>(&raw_bytes), 4);
    s.append(payload, '\0');
    return s;
  };
  EXPECT_EQ(Refusal("c_ok.pcd", compressed(10, 24, 10)), "");
  EXPECT_NE(Refusal("c_short.pcd", compressed(4000000, 24, 10)).find("compressed block claims"),
            std::string::npos);
  EXPECT_NE(Refusal("c_raw.pcd", compressed(10, 4000000, 10)).find("uncompressed size"),
            std::string::npos);
  EXPECT_NE(Refusal("c_none.pcd", Header("2", "binary_compressed") + "ab").find("size words"),
            std::string::npos);
}

}  // namespace
}  // namespace vantage
