#include "formats/tlog.h"

#include "formats/mavlink.h"

namespace vantage {

void TlogWriter::Write(uint64_t time_us, const std::vector<uint8_t>& frame) {
  char stamp[8];
  for (int i = 0; i < 8; ++i) stamp[i] = static_cast<char>((time_us >> (56 - 8 * i)) & 0xFF);
  out_->write(stamp, 8);
  out_->write(reinterpret_cast<const char*>(frame.data()),
              static_cast<std::streamsize>(frame.size()));
  ++frames_;
}

std::vector<TlogRecord> ParseTlog(const std::vector<uint8_t>& bytes, bool* complete) {
  std::vector<TlogRecord> records;
  size_t at = 0;
  while (at < bytes.size()) {
    if (bytes.size() - at < 8 + 2) break;
    TlogRecord record;
    for (int i = 0; i < 8; ++i) record.time_us = (record.time_us << 8) | bytes[at + i];
    const uint8_t* p = bytes.data() + at + 8;
    size_t length = 0;
    if (p[0] == mavlink::kStxV2) {
      if (bytes.size() - at - 8 < 3) break;
      length = mavlink::kHeaderBytes + p[1] + mavlink::kChecksumBytes +
               ((p[2] & mavlink::kIncompatSigned) != 0 ? mavlink::kSignatureBytes : 0);
    } else if (p[0] == mavlink::kStxV1) {
      length = 6 + static_cast<size_t>(p[1]) + mavlink::kChecksumBytes;
    } else {
      break;
    }
    if (bytes.size() - at - 8 < length) break;
    record.frame.assign(p, p + length);
    records.push_back(std::move(record));
    at += 8 + length;
  }
  if (complete != nullptr) *complete = at == bytes.size();
  return records;
}

}  // namespace vantage
