#include "midsize/proto/frame.hpp"

#include <cstring>

namespace midsize::proto {

void append_envelope_field(int field, std::string_view message_bytes, std::string& out) {
  // the frame's length: the field's tag, its length and the message
  const std::size_t tag_bytes = varint_size(static_cast<std::uint64_t>(field) << 3);
  append_varint(tag_bytes + varint_size(message_bytes.size()) + message_bytes.size(), out);
  append_bytes_field(field, message_bytes, out);
}

void append_frame(const v1::Envelope& envelope, std::string& out) {
  const std::size_t size = envelope.ByteSizeLong();
  append_varint(size, out);
  const std::size_t at = out.size();
  out.resize(at + size);
  envelope.SerializeWithCachedSizesToArray(reinterpret_cast<std::uint8_t*>(out.data() + at));
}

void FrameDecoder::feed(std::span<const std::byte> bytes) {
  // drop what was consumed before growing, so the buffer stays bounded
  if (read_ > 0) {
    buffer_.erase(buffer_.begin(), buffer_.begin() + static_cast<long>(read_));
    read_ = 0;
  }
  buffer_.insert(buffer_.end(), bytes.begin(), bytes.end());
}

void FrameDecoder::feed(const char* data, std::size_t size) {
  feed(std::span<const std::byte>(reinterpret_cast<const std::byte*>(data), size));
}

FrameDecoder::Status FrameDecoder::next() {
  const std::size_t avail = buffer_.size() - read_;
  std::uint64_t length = 0;
  std::size_t prefix = 0;
  switch (read_length_prefix(
      std::string_view(reinterpret_cast<const char*>(buffer_.data() + read_), avail), length,
      prefix)) {
    case Prefix::kNeedMore:
      return Status::kNeedMore;
    case Prefix::kBad:
      return Status::kBadPrefix;
    case Prefix::kOk:
      break;
  }
  announced_ = length;
  if (length > max_frame_) return Status::kTooLarge;
  if (avail - prefix < length) return Status::kNeedMore;
  body_ = std::span<const std::byte>(buffer_.data() + read_ + prefix, length);
  read_ += prefix + length;
  return Status::kFrame;
}

bool parse_envelope(std::span<const std::byte> body, v1::Envelope& out) {
  return out.ParseFromArray(body.data(), static_cast<int>(body.size()));
}

}  // namespace midsize::proto
