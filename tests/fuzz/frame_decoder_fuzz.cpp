// Fuzz target: the frame decoder and envelope parser must take any bytes,
// in any chunking, without crashing, and never hand out a frame over the limit.
#include <cstddef>
#include <cstdint>

#include "midsize/proto/frame.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  midsize::proto::FrameDecoder decoder;
  const std::size_t chunk = 1 + data[0] % 64;  // first byte picks the chunk size
  for (std::size_t at = 1; at < size; at += chunk) {
    const std::size_t n = at + chunk <= size ? chunk : size - at;
    decoder.feed(reinterpret_cast<const char*>(data + at), n);
    for (;;) {
      const auto status = decoder.next();
      if (status != midsize::proto::FrameDecoder::Status::kFrame) {
        if (status != midsize::proto::FrameDecoder::Status::kNeedMore) return 0;
        break;
      }
      if (decoder.body().size() > midsize::proto::kMaxFrameBytes) __builtin_trap();
      midsize::v1::Envelope e;
      midsize::proto::parse_envelope(decoder.body(), e);
    }
  }
  return 0;
}
