#include "midsize/cli/cli.hpp"

#include <charconv>
#include <iostream>

#ifndef MIDSIZE_VERSION
#define MIDSIZE_VERSION "0.0.0"
#endif

namespace midsize::cli {

std::string_view version() { return MIDSIZE_VERSION; }

std::string version_line(std::string_view program) {
  return std::string(program) + " " + MIDSIZE_VERSION + " (protocol midsize.v1)";
}

void follow_convention(CLI::App& app, std::string_view program) {
  app.name(std::string(program));  // the usage line names the program, not the path it ran from
  app.set_version_flag("--version", version_line(program), "print the version and exit");
  app.get_formatter()->column_width(36);
  // the exit codes are the same for every program; say so where people look
  app.footer("\nExit status: 0 done, 1 the work failed, 2 bad usage or bad input, 3 cannot reach a "
             "server (docs/cli.md).\n");
  // a parser error names the program, as every other error does (CLI11 asks
  // the top-level app for the message, whichever subcommand failed)
  app.failure_message([name = std::string(program)](const CLI::App*, const CLI::Error& e) {
    return name + ": " + e.what() + "\nRun with --help for more information.\n";
  });
}

namespace {

int exit_for(CLI::App& app, const CLI::ParseError& e) {
  // CLI11 prints the help or the version for a "success" error and the
  // problem otherwise; its own codes (104 …) are not ours: every parser
  // error is bad usage
  const int code = app.exit(e);
  return code == 0 ? kExitOk : kExitUsage;
}

}  // namespace

std::optional<int> parse(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return exit_for(app, e);
  }
  return std::nullopt;
}

std::optional<int> parse(CLI::App& app, std::vector<std::string> args) {
  try {
    std::vector<std::string> reversed(args.rbegin(), args.rend());  // CLI11 takes the last first
    app.parse(reversed);
  } catch (const CLI::ParseError& e) {
    return exit_for(app, e);
  }
  return std::nullopt;
}

std::string ServerAddress::text() const {
  const bool v6 = host.find(':') != std::string::npos;
  return (v6 ? "[" + host + "]" : host) + ":" + std::to_string(port);
}

std::optional<ServerAddress> parse_server_address(std::string_view text, std::string* why) {
  auto fail = [&](const std::string& reason) -> std::optional<ServerAddress> {
    if (why != nullptr) *why = reason;
    return std::nullopt;
  };
  const auto colon = text.rfind(':');
  if (colon == std::string_view::npos || colon == 0 || colon + 1 == text.size())
    return fail("must be HOST:PORT (e.g. 127.0.0.1:28700), not '" + std::string(text) + "'");
  const std::string_view port_text = text.substr(colon + 1);
  unsigned port = 0;
  const auto [end, ec] = std::from_chars(port_text.data(), port_text.data() + port_text.size(), port);
  if (ec != std::errc() || end != port_text.data() + port_text.size() || port < 1 || port > 65535)
    return fail("must be HOST:PORT with a port 1 .. 65535, not '" + std::string(text) + "'");
  std::string host(text.substr(0, colon));
  if (host.size() > 2 && host.front() == '[' && host.back() == ']') host = host.substr(1, host.size() - 2);
  if (host.find_first_of(" \t") != std::string::npos)
    return fail("HOST must not contain spaces, not '" + std::string(text) + "'");
  return ServerAddress{host, static_cast<std::uint16_t>(port)};
}

CLI::Option* add_server_option(CLI::App& app, ServerAddress& address, std::string_view what) {
  auto* option = app.add_option_function<std::string>(
      "--server",
      [&address](const std::string& text) {
        if (auto parsed = parse_server_address(text)) address = *parsed;
      },
      std::string(what) + ", HOST:PORT (default " + address.text() + ")");
  option->type_name("HOST:PORT");
  option->check(CLI::Validator(
      [](std::string& text) {
        std::string why;
        return parse_server_address(text, &why) ? std::string() : why;
      },
      "HOST:PORT"));
  return option;
}

CLI::Option* add_quiet_flag(CLI::App& app, bool& quiet) {
  return app.add_flag("--quiet,-q", quiet, "no progress lines on stderr");
}

}  // namespace midsize::cli
