#pragma once
/// TCP framing: a varint length prefix, then one serialized Envelope (the
/// framing the SSL game controller uses on TCP). The length is checked
/// against the limit before any of the body is read.

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "midsize/proto/encode.hpp"
#include "midsize/v1/midsize.pb.h"

namespace midsize::proto {

inline constexpr std::size_t kMaxFrameBytes = 64 * 1024;
inline constexpr std::uint32_t kProtocolVersion = 1;

/// Appends the framed envelope to `out`.
void append_frame(const v1::Envelope& envelope, std::string& out);
/// Appends the frame of an Envelope whose one field `field` holds the
/// already serialized message: the same bytes append_frame would write,
/// without serializing the message a second time.
void append_envelope_field(int field, std::string_view message_bytes, std::string& out);

/// Incremental decoder: feed it what the socket gave, take frames out.
class FrameDecoder {
 public:
  enum class Status {
    kNeedMore,   // no complete frame buffered
    kFrame,      // one frame's body is in `body()`
    kTooLarge,   // the length prefix exceeds kMaxFrameBytes: the stream is unusable
    kBadPrefix,  // the length prefix is not a valid varint of at most 5 bytes
  };

  explicit FrameDecoder(std::size_t max_frame = kMaxFrameBytes) : max_frame_(max_frame) {}

  void feed(std::span<const std::byte> bytes);
  void feed(const char* data, std::size_t size);
  /// Looks for the next frame; after kFrame, body() holds it until the next call.
  Status next();
  std::span<const std::byte> body() const { return body_; }
  std::uint64_t announced_length() const { return announced_; }
  std::size_t buffered() const { return buffer_.size() - read_; }

 private:
  std::size_t max_frame_;
  std::vector<std::byte> buffer_;
  std::size_t read_ = 0;  // consumed prefix of buffer_
  std::span<const std::byte> body_;
  std::uint64_t announced_ = 0;
};

/// Parses a frame body into an envelope; false when the bytes are not one.
bool parse_envelope(std::span<const std::byte> body, v1::Envelope& out);

}  // namespace midsize::proto
