#pragma once
/// The MSL Referee Box 2020 wire format: NUL-terminated JSON objects in both
/// directions (docs/referee.md). Commands go to the teams; world states
/// come back and are checked against the keys the league's RefBox requires.

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

#include "midsize/referee/referee.hpp"

namespace midsize::referee::refbox {

/// The longest message accepted before its NUL; a longer one ends the connection.
constexpr std::size_t kMaxMessageBytes = 64 * 1024;

/// `{"command":"KICKOFF","targetTeam":"..."}` followed by its NUL; an empty
/// target means both teams.
std::string command_message(Command command, std::string_view target_team);

/// `{"type":"error","message":"..."}` followed by its NUL: what a team is told
/// when its world state is refused.
std::string error_message(std::string_view text);

/// Cuts a byte stream into NUL-terminated messages.
class MessageSplitter {
 public:
  enum class Status { kMessage, kNeedMore, kTooLong };
  void feed(const char* data, std::size_t size);
  /// The next whole message (without its NUL) into `out`.
  Status next(std::string& out);

 private:
  std::string buffer_;
  std::size_t start_ = 0;  // first byte of the next message
};

/// Checks a team's message: valid JSON, an object with `type` "worldstate"
/// and every required key of the right kind. The first problem in words
/// (naming the key), or nullopt when it is a valid world state.
std::optional<std::string> check_worldstate(std::string_view text);

}  // namespace midsize::referee::refbox
