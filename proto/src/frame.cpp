#include "midsize/proto/frame.hpp"

#include <cstring>

namespace midsize::proto {

void append_varint(std::uint64_t v, std::string& out) {
  do {
    auto byte = static_cast<unsigned char>(v & 0x7f);
    v >>= 7;
    if (v != 0) byte |= 0x80;
    out.push_back(static_cast<char>(byte));
  } while (v != 0);
}

void append_envelope_field(int field, std::string_view message_bytes, std::string& out) {
  std::string head;  // the field's tag and length, inside the envelope
  append_varint(static_cast<std::uint64_t>(field) << 3 | 2u, head);
  append_varint(message_bytes.size(), head);
  append_varint(head.size() + message_bytes.size(), out);
  out += head;
  out.append(message_bytes);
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
  for (;;) {
    if (prefix == avail) return Status::kNeedMore;
    if (prefix == 5) return Status::kBadPrefix;
    const auto b = static_cast<std::uint8_t>(buffer_[read_ + prefix]);
    length |= static_cast<std::uint64_t>(b & 0x7f) << (7 * prefix);
    ++prefix;
    if ((b & 0x80) == 0) break;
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
