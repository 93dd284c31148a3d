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

// The three data layouts of the same four points read to the same records.
TEST(PcdReadTest, AsciiBinaryAndCompressedDataGiveTheSameRecords) {
  const float xyz[4][3] = {{0, 0, 0}, {1.5f, 0, 0}, {0, -2.25f, 0}, {0, 0, 3}};
  std::string ascii, binary, by_field;
  for (const auto& p : xyz) {
    ascii += std::to_string(p[0]) + " " + std::to_string(p[1]) + " " + std::to_string(p[2]) + "\n";
    binary.append(reinterpret_cast<const char*>(p), 12);
  }
  for (int k = 0; k < 3; ++k) {
    for (const auto& p : xyz) by_field.append(reinterpret_cast<const char*>(&p[k]), 4);
  }
  // LZF: the 48 bytes as literal runs of 32 and 16 (control bytes 31 and 15).
  std::string lzf = std::string(1, '\x1f') + by_field.substr(0, 32) + '\x0f' + by_field.substr(32);
  auto compressed = [](const std::string& block, uint32_t raw) {
    std::string s = Header("4", "binary_compressed");
    const uint32_t n = static_cast<uint32_t>(block.size());
    s.append(reinterpret_cast<const char*>(&n), 4);
    s.append(reinterpret_cast<const char*>(&raw), 4);
    return s + block;
  };
  const PcdData a = ReadPcdFile(WriteTemp("r_ascii.pcd", Header("4", "ascii") + ascii), 1000);
  const PcdData b = ReadPcdFile(WriteTemp("r_binary.pcd", Header("4", "binary") + binary), 1000);
  const PcdData c = ReadPcdFile(WriteTemp("r_lzf.pcd", compressed(lzf, 48)), 1000);
  ASSERT_EQ(a.records.size(), 48u);
  EXPECT_EQ(a.records, b.records);
  EXPECT_EQ(b.records, c.records);
  // A back reference: 24 zero bytes as 12 literals (control 0x0b), then a copy of 12 bytes
  // from 12 back: control 0xe0 (length 7, so a length byte follows: 3; 7 + 3 + 2 = 12) and
  // the offset byte 0x0b (0x0b + 1 = 12).
  const std::string zeros_lzf = std::string(1, '\x0b') + std::string(12, '\0') + '\xe0' +
                                std::string(1, '\x03') + std::string(1, '\x0b');
  std::string hz = Header("2", "binary_compressed");
  const uint32_t zn = static_cast<uint32_t>(zeros_lzf.size()), zraw = 24;
  hz.append(reinterpret_cast<const char*>(&zn), 4);
  hz.append(reinterpret_cast<const char*>(&zraw), 4);
  EXPECT_EQ(ReadPcdFile(WriteTemp("r_zeros.pcd", hz + zeros_lzf), 1000).records,
            std::vector<uint8_t>(24, 0));
  // A reference before the start of the output is corrupt data, not a read out of bounds.
  std::string bad = Header("2", "binary_compressed");
  const std::string bad_lzf = std::string(1, '\xe0') + std::string(1, '\x03') + '\x0b';
  const uint32_t bn = 3;
  bad.append(reinterpret_cast<const char*>(&bn), 4);
  bad.append(reinterpret_cast<const char*>(&zraw), 4);
  EXPECT_THROW(ReadPcdFile(WriteTemp("r_bad.pcd", bad + bad_lzf), 1000), InputError);
}

TEST(PcdReadTest, AsciiValuesAreCheckedAndCounted) {
  auto refusal = [](const std::string& name, const std::string& bytes) {
    try {
      ReadPcdFile(WriteTemp(name, bytes), 1000);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(refusal("a_short.pcd", Header("2", "ascii") + "0 0 0\n1 1\n").find("truncated"),
            std::string::npos);
  EXPECT_NE(refusal("a_long.pcd", Header("1", "ascii") + "0 0 0 7\n").find("more values"),
            std::string::npos);
  EXPECT_NE(refusal("a_word.pcd", Header("1", "ascii") + "0 zero 0\n").find("not a valid value"),
            std::string::npos);
  // Integer fields: in range only.
  const std::string u8 =
      "FIELDS x y z i\nSIZE 4 4 4 1\nTYPE F F F U\nWIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA ascii\n";
  EXPECT_EQ(refusal("a_u8.pcd", u8 + "0 0 0 255\n"), "");
  EXPECT_NE(refusal("a_u8_big.pcd", u8 + "0 0 0 256\n").find("not a valid value"),
            std::string::npos);
  EXPECT_NE(refusal("a_u8_neg.pcd", u8 + "0 0 0 -1\n").find("not a valid value"),
            std::string::npos);
  // NaN is a value (a sensor's no-return); the map reader drops such points later.
  EXPECT_EQ(refusal("a_nan.pcd", Header("1", "ascii") + "nan 0 0\n"), "");
}

}  // namespace
}  // namespace vantage
