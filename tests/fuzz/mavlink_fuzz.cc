// libFuzzer harness for the MAVLink v2 stream parser and the payload decoders
// (formats/mavlink.h). The first byte of the input picks a chunk size, so that frames arrive
// split at every boundary; every frame handed out is decoded as each message of the set, and a
// verified frame must re-encode to a frame the parser accepts again; status texts go through
// the chunk assembler.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include "formats/mavlink.h"
#include "formats/tlog.h"

namespace {

template <class Message>
void DecodeEvery(const vantage::mavlink::Frame& frame) {
  Message m;
  vantage::mavlink::DecodePayload(frame.payload, &m);
  (void)vantage::mavlink::DecodeAs<Message>(frame);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace vantage::mavlink;
  if (size == 0) return 0;
  const size_t chunk = 1 + data[0] % 64;
  FrameParser parser;
  StatusTextAssembler assembler;
  Frame frame;
  for (size_t at = 1; at < size; at += chunk) {
    const size_t n = size - at < chunk ? size - at : chunk;
    parser.Push(data + at, n);
    while (parser.Next(&frame)) {
      DecodeEvery<Heartbeat>(frame);
      DecodeEvery<LocalPositionNed>(frame);
      DecodeEvery<CommandLong>(frame);
      DecodeEvery<CommandAck>(frame);
      DecodeEvery<SetPositionTargetLocalNed>(frame);
      DecodeEvery<PositionTargetLocalNed>(frame);
      DecodeEvery<Odometry>(frame);
      DecodeEvery<StatusText>(frame);
      if (const auto text = DecodeAs<StatusText>(frame)) {
        // Whatever chunks come, a text put together stays within the bound.
        std::string line;
        uint8_t severity = 0;
        if (assembler.Add(*text, &line, &severity) && line.size() > kMaxStatusTextBytes) {
          std::abort();
        }
      }
      if (frame.verified && frame.incompat_flags == 0 && frame.payload.size() <= 255) {
        // Re-encoding the payload must give a frame the parser takes again.
        const std::vector<uint8_t> again = EncodeFrame(
            frame.message_id, frame.payload, frame.sequence, frame.system_id, frame.component_id);
        FrameParser check;
        check.Push(again.data(), again.size());
        Frame back;
        if (!check.Next(&back) || !back.verified || back.message_id != frame.message_id) {
          std::abort();
        }
      }
    }
  }
  std::vector<uint8_t> bytes(data, data + size);
  (void)vantage::ParseTlog(bytes);
  return 0;
}
