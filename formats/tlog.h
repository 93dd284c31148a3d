#pragma once

// The .tlog telemetry log as QGroundControl and MAVProxy write it: for every MAVLink frame, an
// 8-byte big-endian timestamp in microseconds, then the raw frame. vantage-fly stamps frames on
// the executor's clock (docs/onboard.md).

#include <cstddef>
#include <cstdint>
#include <ostream>
#include <vector>

namespace vantage {

/// Appends frames to a stream. The stream's errors are the caller's to check.
class TlogWriter {
 public:
  explicit TlogWriter(std::ostream* out) : out_(out) {}
  void Write(uint64_t time_us, const std::vector<uint8_t>& frame);
  uint64_t frames_written() const { return frames_; }

 private:
  std::ostream* out_;
  uint64_t frames_ = 0;
};

struct TlogRecord {
  uint64_t time_us = 0;
  std::vector<uint8_t> frame;
};

/// Splits a .tlog's bytes into records, each frame's length taken from its own header (v2 and
/// v1). Stops at the first record that is cut short or does not start a frame; `complete` (if
/// given) says whether every byte was used.
std::vector<TlogRecord> ParseTlog(const std::vector<uint8_t>& bytes, bool* complete = nullptr);

}  // namespace vantage
