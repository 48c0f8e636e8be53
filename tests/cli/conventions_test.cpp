// One command-line convention for every midsize program (docs/cli.md):
// --version, --help without build-machine paths and with a description for
// every option, every parser error and every bad input is exit 2 naming the
// program, an unreachable server is exit 3. The table below is the list of
// programs; a new program gets a row.

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <memory>
#include <set>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "midsize/cli/cli.hpp"
#include "midsize/cli/progress.hpp"
#include "support/child_process.hpp"
#include "support/loopback.hpp"

namespace mc = midsize::cli;
namespace mt = midsize::test;

namespace {

const std::string kBin = MIDSIZE_BIN_DIR;

struct Program {
  std::string binary;                       // in the build's bin folder
  std::string name;                         // what it calls itself
  std::vector<std::string> subcommands;     // each one's --help is checked too
  std::vector<std::string> bad_value;       // a malformed option value: exit 2
  std::vector<std::string> missing_config;  // a match file that is not there: exit 2 (empty: takes none)
  std::vector<std::string> as_client;       // a client's arguments after --server (empty: not a client)
  std::vector<std::string> complete;        // a command line that lacks nothing (but is not run)
};

const std::vector<Program>& programs() {
  static const std::vector<Program> table = {
      {"midsize-server", "midsize-server", {}, {"--port", "many"}, {"--config", "/nonexistent/m.yaml"}, {}, {"--duration", "1"}},
      {"midsize-match", "midsize-match", {}, {"--jobs", "some"}, {"--config", "/nonexistent/m.yaml"}, {}, {"--half", "1"}},
      {"midsize-agilo", "midsize-agilo", {}, {"--team", "A", "--number", "one"}, {},
       {"--team", "A", "--number", "1", "--attempts", "1"}, {"--team", "A", "--number", "1"}},
      {"midsize-sparrow", "midsize-sparrow", {}, {"--team", "A", "--number", "0"}, {},
       {"--team", "A", "--number", "1", "--attempts", "1"}, {"--team", "A", "--number", "1"}},
      {"midsize-referee", "midsize-referee", {}, {"--token", "t"}, {}, {"--token", "t", "STOP"}, {"--token", "t", "STOP"}},
      {"midsize-control", "midsize-control", {"pause", "step", "speed", "seek", "place-ball", "place-robot"},
       {"--token", "t", "speed", "fast"}, {}, {"--token", "t", "pause"}, {"--token", "t", "pause"}},
      {"midsize-replay", "midsize-replay",
       {"info", "validate", "eval", "oracle", "groundtruth", "play", "export", "render"},
       {"render", "x.mslog", "--width", "wide"}, {}, {}, {"info", "x.mslog"}},
      {"midsize-groundtruth", "midsize-groundtruth", {"check", "eval", "calibrate"},
       {"eval", "--static-frames", "few"}, {"check", "--config", "/nonexistent/m.yaml"}, {}, {"check"}},
      {"midsize-sim", "midsize-sim", {}, {"--duration", "long"}, {"--config", "/nonexistent/m.yaml"}, {}, {"--duration", "1"}},
      {"midsize-learn", "midsize-learn", {"gather", "train", "eval", "show", "import", "reproduce", "merge"},
       {"gather", "--episodes", "many", "--out", "x"}, {}, {}, {"show", "--model", "x.json"}},
      {"midsize-minimal-bot", "minimal_bot", {}, {"--number", "x"}, {},
       {"--team", "A", "--number", "1", "--token", "t"}, {"--team", "A", "--number", "1", "--token", "t"}},
#ifdef MIDSIZE_HAVE_BENCH  // the benchmarks are not built in every tree (not in the sanitizer build)
      {"midsize-bench", "midsize-bench", {}, {"--suite", "everything"}, {"--config", "/nonexistent/m.yaml"}, {}, {"--suite", "sim"}},
      {"midsize-bench-client", "midsize-bench-client", {}, {"--team", "A", "--number", "x"}, {},
       {"--team", "A", "--number", "1", "--token", "t"}, {"--server", "127.0.0.1:1", "--team", "A", "--number", "1", "--token", "t"}},
#endif
  };
  return table;
}

struct Outcome {
  int status = -1;
  std::string out, err;
};

Outcome run(const std::string& binary, const std::vector<std::string>& args) {
  static int counter = 0;
  const std::string err_path = testing::TempDir() + "/cli_" + std::to_string(::getpid()) + "_" +
                               std::to_string(++counter) + ".err";
  std::vector<std::string> argv = {kBin + "/" + binary};
  argv.insert(argv.end(), args.begin(), args.end());
  mt::ChildProcess p(argv, err_path);
  Outcome r;
  r.out = p.first_line();
  r.status = p.wait_exit(std::chrono::seconds(60));
  r.out += p.rest_of_stdout();
  r.err = p.stderr_text();
  std::filesystem::remove(err_path);
  return r;
}

/// A loopback port nothing listens on (bound, then closed again).
std::uint16_t closed_port() {
  std::uint16_t port = 0;
  ::close(mt::bound_loopback_socket(SOCK_STREAM, port));
  return port;
}

/// Option and positional lines of a help text that have no description.
std::vector<std::string> undescribed(const std::string& help) {
  std::vector<std::string> lines, missing;
  std::istringstream in(help);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  bool in_list = false;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const std::string& l = lines[i];
    if (l == "Options:" || l == "Positionals:") {
      in_list = true;
      continue;
    }
    if (l.empty() || l[0] != ' ') {
      in_list = false;
      continue;
    }
    if (!in_list || l.rfind("   ", 0) == 0) continue;  // a description's own line
    // "  NAMES TYPE    description": the description starts at the column
    // the convention sets, or on the next line when the names are longer
    constexpr std::size_t kColumn = 36;
    const bool described = l.size() > kColumn && l[kColumn - 1] == ' ' && l[kColumn] != ' ';
    const bool next_is_description = i + 1 < lines.size() && lines[i + 1].rfind("       ", 0) == 0 &&
                                     lines[i + 1].find_first_not_of(' ') != std::string::npos;
    if (!described && !next_is_description) missing.push_back(l);
  }
  return missing;
}

}  // namespace

TEST(CliConventions, EveryProgramPrintsItsVersion) {
  for (const Program& p : programs()) {
    SCOPED_TRACE(p.binary);
    const Outcome r = run(p.binary, {"--version"});
    EXPECT_EQ(r.status, 0) << r.err;
    EXPECT_EQ(r.out, p.name + " " + std::string(mc::version()) + " (protocol midsize.v1)\n");
  }
}

TEST(CliConventions, EveryHelpDescribesEveryOptionAndNamesNoBuildPath) {
  const std::string source_dir = MIDSIZE_SOURCE_DIR, bin_dir = kBin;
  for (const Program& p : programs()) {
    std::vector<std::vector<std::string>> helps = {{"--help"}};
    for (const std::string& s : p.subcommands) helps.push_back({s, "--help"});
    for (const auto& args : helps) {
      SCOPED_TRACE(p.binary + " " + args.front());
      const Outcome r = run(p.binary, args);
      EXPECT_EQ(r.status, 0) << r.err;
      EXPECT_NE(r.out.find("Usage: " + p.name), std::string::npos) << r.out;
      EXPECT_EQ(r.out.find(source_dir), std::string::npos) << "a build-machine path in\n" << r.out;
      EXPECT_EQ(r.out.find(bin_dir), std::string::npos) << "a build-machine path in\n" << r.out;
      for (const std::string& line : undescribed(r.out)) ADD_FAILURE() << "no description: " << line;
    }
    const Outcome top = run(p.binary, {"--help"});
    EXPECT_NE(top.out.find("Exit status: 0 done, 1 the work failed, 2 bad usage"), std::string::npos);
  }
}

TEST(CliConventions, EveryParserErrorIsBadUsageNamingTheProgram) {
  for (const Program& p : programs()) {
    SCOPED_TRACE(p.binary);
    std::vector<std::string> unknown_args = p.complete;
    unknown_args.push_back("--no-such-option");
    const Outcome unknown = run(p.binary, unknown_args);
    EXPECT_EQ(unknown.status, 2) << unknown.err;  // never CLI11's own 104 … 114
    EXPECT_EQ(unknown.err.rfind(p.name, 0), 0u) << unknown.err;
    EXPECT_NE(unknown.err.find("--no-such-option"), std::string::npos) << unknown.err;
    const Outcome bad = run(p.binary, p.bad_value);
    EXPECT_EQ(bad.status, 2) << bad.err;
    EXPECT_EQ(bad.err.rfind(p.name, 0), 0u) << bad.err;
  }
}

// Chapter 5's optimiser: a name it does not know, and the analytic one where
// it is not exact, are bad usage with the reason — before any episode runs.
TEST(CliConventions, AnOptimiserChapter5CannotUseIsBadUsageWithTheReason) {
  const std::string out = ::testing::TempDir() + "ch5_cli";
  const Outcome unknown = run("midsize-learn", {"reproduce", "ch5", "--optimizer", "simplex", "--out", out});
  EXPECT_EQ(unknown.status, 2) << unknown.err;
  EXPECT_NE(unknown.err.find("simplex"), std::string::npos) << unknown.err;
  const Outcome analytic = run("midsize-learn", {"reproduce", "ch5", "--optimizer", "analytic", "--out", out});
  EXPECT_EQ(analytic.status, 2) << analytic.err;
  EXPECT_NE(analytic.err.find("not exact"), std::string::npos) << analytic.err;
  EXPECT_FALSE(std::filesystem::exists(out + "/table_5_1.json"));
}

TEST(CliConventions, AMissingMatchFileIsBadInputWithTheSystemsReason) {
  for (const Program& p : programs()) {
    if (p.missing_config.empty()) continue;
    SCOPED_TRACE(p.binary);
    const Outcome r = run(p.binary, p.missing_config);
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_NE(r.err.find("/nonexistent/m.yaml"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("No such file or directory"), std::string::npos) << r.err;
  }
}

TEST(CliConventions, EveryClientTakesServerHostPortAndSaysWhenItCannotReachIt) {
  const std::string closed = "127.0.0.1:" + std::to_string(closed_port());
  int clients = 0;
  for (const Program& p : programs()) {
    if (p.as_client.empty()) continue;
    ++clients;
    SCOPED_TRACE(p.binary);
    std::vector<std::string> malformed = {"--server", "127.0.0.1"};
    malformed.insert(malformed.end(), p.as_client.begin(), p.as_client.end());
    const Outcome bad = run(p.binary, malformed);
    EXPECT_EQ(bad.status, 2) << bad.err;
    EXPECT_NE(bad.err.find("HOST:PORT"), std::string::npos) << bad.err;
    std::vector<std::string> unreachable = {"--server", closed};
    unreachable.insert(unreachable.end(), p.as_client.begin(), p.as_client.end());
    const Outcome none = run(p.binary, unreachable);
    EXPECT_EQ(none.status, 3) << none.err;
    EXPECT_NE(none.err.find(closed), std::string::npos) << none.err;
  }
#ifdef MIDSIZE_HAVE_BENCH
  EXPECT_EQ(clients, 6);
#else
  EXPECT_EQ(clients, 5);
#endif
}

TEST(CliServerAddress, ParsesHostPortAndRefusesTheRestWithTheReason) {
  auto a = mc::parse_server_address("10.0.0.2:28701");
  ASSERT_TRUE(a);
  EXPECT_EQ(a->host, "10.0.0.2");
  EXPECT_EQ(a->port, 28701);
  auto v6 = mc::parse_server_address("[::1]:5");
  ASSERT_TRUE(v6);
  EXPECT_EQ(v6->host, "::1");
  EXPECT_EQ(v6->text(), "[::1]:5");
  std::string why;
  for (const char* bad : {"", "host", ":28700", "host:", "host:0", "host:65536", "host:12ab", "a b:1"}) {
    EXPECT_FALSE(mc::parse_server_address(bad, &why)) << bad;
    EXPECT_NE(why.find("HOST"), std::string::npos) << bad << ": " << why;
  }
}

TEST(CliProgress, SaysDoneTotalRateAndTimeLeft) {
  EXPECT_EQ(mc::Progress::format(250, 1000, "episodes", 10.0), "250/1000 episodes, 25.0/s, 30 s left");
  EXPECT_EQ(mc::Progress::format(1000, 1000, "episodes", 40.0), "1000/1000 episodes, 25.0/s, took 40 s");
  EXPECT_EQ(mc::Progress::format(3, 0, "cycles", 0.0), "3 cycles, -/s");
  EXPECT_EQ(mc::Progress::format(30, 100, "matches", 600.0), "30/100 matches, 3.0/min, 23 min 20 s left");
  EXPECT_EQ(mc::Progress::format(40, 100, "%", 8.0), "40 %, 12 s left");
}

TEST(CliProgress, WritesPlainLinesToAFileAndNothingWhenQuiet) {
  const std::string path = testing::TempDir() + "/progress.txt";
  {
    std::FILE* f = std::fopen(path.c_str(), "w");
    mc::Progress p("job", 10, "steps", false, f, 0.0);
    for (int i = 1; i <= 10; ++i) p.update(static_cast<std::uint64_t>(i));
    p.note("half way there");
    p.finish();
    p.update(11);  // after the end: nothing
    std::fclose(f);
  }
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  ASSERT_GE(lines.size(), 3u);
  for (const std::string& l : lines) {
    EXPECT_EQ(l.rfind("job: ", 0), 0u) << l;
    EXPECT_EQ(l.find('\r'), std::string::npos) << "no terminal codes in a file";
  }
  EXPECT_EQ(lines.back().rfind("job: 10/10 steps", 0), 0u) << lines.back();
  {
    std::FILE* f = std::fopen(path.c_str(), "w");
    mc::Progress p("job", 10, "steps", true, f, 0.0);
    p.update(5);
    p.finish();
    std::fclose(f);
  }
  EXPECT_EQ(std::filesystem::file_size(path), 0u);
}

TEST(CliConventions, ServersOnPortZeroRunSideBySideOnFreeRefBoxAndMonitorPorts) {
  // the default match names RefBox ports and the monitor has its default port:
  // with --port 0 and nothing else, each server takes free ones
  const std::string config = MIDSIZE_SOURCE_DIR "/config/matches/default.yaml";
  std::vector<std::unique_ptr<mt::ChildProcess>> servers;
  std::set<std::string> ports;
  for (int k = 0; k < 2; ++k) {
    servers.push_back(std::make_unique<mt::ChildProcess>(
        std::vector<std::string>{kBin + "/midsize-server", "--config", config, "--port", "0", "--no-record"},
        testing::TempDir() + "/side_by_side_" + std::to_string(k) + ".err"));
    const mt::ChildProcess& s = *servers.back();
    ASSERT_NE(s.first_line().find("midsize-server ready:"), std::string::npos) << s.stderr_text();
    for (const char* key : {"listen=", "refbox0=", "refbox1=", "http="}) {
      const std::string value = s.field(key);
      EXPECT_FALSE(value.empty() || value == "0" || value == "-") << key << " in " << s.first_line();
      EXPECT_TRUE(ports.insert(value).second) << key << value << " taken twice";
    }
  }
  for (auto& s : servers) EXPECT_EQ(s->terminate(), 0) << s->stderr_text();
}
