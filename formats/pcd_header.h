#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace vantage {

/// The header of a PCD file (PCL's point-cloud format, v0.7), as written before the data.
struct PcdHeader {
  std::vector<std::string> fields;
  std::vector<int> sizes;   ///< Bytes per element: 1, 2, 4 or 8.
  std::vector<char> types;  ///< 'I' (signed), 'U' (unsigned) or 'F' (float).
  std::vector<int> counts;  ///< Elements per field (1 when COUNT is absent).
  int64_t width = 0;
  int64_t height = 0;
  int64_t points = 0;
  std::string data;         ///< "ascii", "binary" or "binary_compressed".
  int64_t data_offset = 0;  ///< Where the data starts in the file, bytes.
  int64_t point_bytes = 0;  ///< Bytes per point: the sum of size * count.
};

/// Reads and checks the header of the PCD file at `path` before PCL sees it: PCL 1.13 crashes
/// on some malformed headers (a one-byte file, a line of text) and allocates whatever a lying
/// POINTS or COUNT asks for. Checks that every required line (FIELDS, SIZE, TYPE, WIDTH,
/// HEIGHT, POINTS, DATA) is present, well-formed and in order, that FIELDS, SIZE, TYPE and
/// COUNT agree in length, that WIDTH * HEIGHT = POINTS <= `max_points`, and, for binary
/// data, that the file holds the bytes the header promises (binary_compressed: its two size
/// words, the compressed bytes, and an uncompressed size of POINTS * point size). Throws
/// InputError(path, ...) naming the line and the fix.
PcdHeader CheckPcdFile(const std::string& path, int64_t max_points);

/// A PCD file's points: `records` holds header.points records of header.point_bytes bytes,
/// each the fields in header order (field i at the sum of size * count of the fields before
/// it), little-endian.
struct PcdData {
  PcdHeader header;
  std::vector<uint8_t> records;
};

/// Reads a whole PCD file (ascii, binary or binary_compressed), after CheckPcdFile: our own
/// reader, since PCL 1.13's crashes on inputs its header parser misreads (binary data that
/// happens to start with a header keyword). ascii: each value parsed and range-checked for its
/// field's type, exactly header.points * (values per point) of them; binary_compressed: the
/// LZF block decoded with every back reference checked, then the field-by-field layout turned
/// into records. Throws InputError(path, ...) naming what is wrong.
PcdData ReadPcdFile(const std::string& path, int64_t max_points);

}  // namespace vantage
