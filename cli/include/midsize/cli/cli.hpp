#pragma once
// The command-line convention every midsize program follows (docs/cli.md):
//
//   --version             prints "PROGRAM VERSION (protocol midsize.v1)", exit 0
//   --help                prints the options, exit 0
//   --config FILE         the match file
//   --server HOST:PORT    the server a client talks to
//   exit 0 success, 1 the work failed, 2 bad usage or bad input (every
//   option-parser error too), 3 a server cannot be reached.

#include <CLI/CLI.hpp>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace midsize::cli {

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailed = 1;       ///< the work was done and failed (a test, a goal, a refusal)
inline constexpr int kExitUsage = 2;        ///< bad usage or bad input: nothing was done
inline constexpr int kExitUnreachable = 3;  ///< a server cannot be reached

inline constexpr std::uint16_t kDefaultServerPort = 28700;

/// "0.1.0": the project's version.
std::string_view version();

/// "PROGRAM 0.1.0 (protocol midsize.v1)".
std::string version_line(std::string_view program);

/// Gives `app` the convention's --version and help formatting.
void follow_convention(CLI::App& app, std::string_view program);

/// Parses the command line. Nothing: go on. A number: exit with it now —
/// 0 after --help or --version, kExitUsage after any parser error (printed
/// with the program's name and the hint to --help).
std::optional<int> parse(CLI::App& app, int argc, char** argv);
/// The same for arguments already split off (first argument first).
std::optional<int> parse(CLI::App& app, std::vector<std::string> args);

/// A server's address as the user wrote it: HOST:PORT, [V6]:PORT.
struct ServerAddress {
  std::string host = "127.0.0.1";
  std::uint16_t port = kDefaultServerPort;
  std::string text() const;  ///< back to HOST:PORT
};

/// Parses HOST:PORT (port 1 .. 65535); nothing, with `why` set, when it is not that.
std::optional<ServerAddress> parse_server_address(std::string_view text, std::string* why = nullptr);

/// Adds `--server HOST:PORT` (default: `address` as it is), checked by the
/// parser so a malformed address is bad usage like any other option error.
CLI::Option* add_server_option(CLI::App& app, ServerAddress& address,
                               std::string_view what = "the match server");

/// Adds `--quiet`: no progress lines.
CLI::Option* add_quiet_flag(CLI::App& app, bool& quiet);

}  // namespace midsize::cli
