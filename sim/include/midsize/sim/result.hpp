#pragma once
/// The one error type at midsize's API edges: a value, or an Error that
/// says in words what went wrong and, where a file is concerned, where.
/// Loading a match file, decoding a recorded model, opening or creating a
/// log, setting up the cameras or a socket all return a Result; nothing
/// throws across a public API for such a failure (error policy:
/// docs/architecture.md).

#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <variant>

#include "midsize/sim/assert.hpp"

namespace midsize {

/// Progress of long work, for people: `done` of `total` (in whatever the
/// work counts; "%" where it counts a file's bytes). May be empty.
using ProgressFn = std::function<void(std::uint64_t done, std::uint64_t total)>;

struct Error {
  Error() = default;
  explicit Error(std::string why, std::string in_file = {}, int at_line = 0, int at_column = 0)
      : reason(std::move(why)), file(std::move(in_file)), line(at_line), column(at_column) {}

  std::string reason;  // what went wrong, for people
  std::string file;    // the file it is in; "" when none is concerned
  int line = 0;        // 1-based; 0 when not tied to a line
  int column = 0;      // 1-based; 0 when not tied to a column
  /// "file:line:column: reason", with as much of the place as is known.
  std::string message() const {
    if (file.empty()) return reason;
    // appended piece by piece: GCC 12 warns (-Wrestrict, falsely) on "…" + std::string here
    std::string out = file;
    if (line > 0) out.append(":").append(std::to_string(line));
    if (line > 0 && column > 0) out.append(":").append(std::to_string(column));
    out.append(": ").append(reason);
    return out;
  }
};

template <typename T>
class [[nodiscard]] Result {
 public:
  Result(T value) : v_(std::in_place_index<0>, std::move(value)) {}  // NOLINT: implicit on purpose
  Result(Error error) : v_(std::in_place_index<1>, std::move(error)) {}  // NOLINT
  /// A failure from the reason alone.
  static Result failure(std::string reason) { return Error{std::move(reason)}; }

  bool ok() const { return v_.index() == 0; }
  explicit operator bool() const { return ok(); }
  T& operator*() { return value(); }
  const T& operator*() const { return value(); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  T& value() {
    MIDSIZE_ASSERT(ok());
    return std::get<0>(v_);
  }
  const T& value() const {
    MIDSIZE_ASSERT(ok());
    return std::get<0>(v_);
  }
  const Error& error() const {
    MIDSIZE_ASSERT(!ok());
    return std::get<1>(v_);
  }

 private:
  std::variant<T, Error> v_;
};

}  // namespace midsize
