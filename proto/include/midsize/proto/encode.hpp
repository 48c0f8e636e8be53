#pragma once
/// The protobuf wire encoding, by hand, for the few places that build
/// messages around bytes they already hold (the TCP framing, the log's
/// record framing, the recorder's hot records) instead of serializing a
/// message twice. One encoder for all of them; field numbers come from the
/// generated `k…FieldNumber` constants, never as literals.

#include <bit>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace midsize::proto {

/// Protobuf wire types (encoding.md of the protobuf documentation).
enum class WireType : std::uint8_t { kVarint = 0, kFixed64 = 1, kLengthDelimited = 2 };

/// Appends a base-128 varint.
inline void append_varint(std::uint64_t v, std::string& out) {
  do {
    auto byte = static_cast<unsigned char>(v & 0x7f);
    v >>= 7;
    if (v != 0) byte |= 0x80;
    out.push_back(static_cast<char>(byte));
  } while (v != 0);
}

/// The bytes append_varint writes for `v`.
inline std::size_t varint_size(std::uint64_t v) {
  std::size_t n = 1;
  while (v >= 0x80) {
    v >>= 7;
    ++n;
  }
  return n;
}

inline void append_tag(int field, WireType type, std::string& out) {
  append_varint(static_cast<std::uint64_t>(field) << 3 | static_cast<std::uint64_t>(type), out);
}

inline void append_varint_field(int field, std::uint64_t v, std::string& out) {
  append_tag(field, WireType::kVarint, out);
  append_varint(v, out);
}

/// Little-endian 64 bits (fixed64 and double fields).
inline void append_fixed64_field(int field, std::uint64_t v, std::string& out) {
  append_tag(field, WireType::kFixed64, out);
  for (int k = 0; k < 8; ++k) out.push_back(static_cast<char>((v >> (8 * k)) & 0xffu));
}

inline void append_double_field(int field, double v, std::string& out) {
  append_fixed64_field(field, std::bit_cast<std::uint64_t>(v), out);
}

/// A bytes, string or embedded-message field around already serialized bytes.
inline void append_bytes_field(int field, std::string_view bytes, std::string& out) {
  append_tag(field, WireType::kLengthDelimited, out);
  append_varint(bytes.size(), out);
  out.append(bytes);
}

/// What read_length_prefix found.
enum class Prefix { kOk, kNeedMore, kBad };

/// Reads a length prefix: a varint of at most 5 bytes (32 bits) from
/// `bytes`; on kOk, `value` and `used` (its bytes) are set.
inline Prefix read_length_prefix(std::string_view bytes, std::uint64_t& value, std::size_t& used) {
  value = 0;
  for (std::size_t k = 0; k < 5; ++k) {
    if (k >= bytes.size()) return Prefix::kNeedMore;
    const auto b = static_cast<unsigned char>(bytes[k]);
    value |= static_cast<std::uint64_t>(b & 0x7f) << (7 * k);
    if ((b & 0x80) == 0) {
      used = k + 1;
      return Prefix::kOk;
    }
  }
  return Prefix::kBad;
}

}  // namespace midsize::proto
