// Referee scenarios over the network: a real midsize-server process, RefBox
// 2020 team clients on each team's port, the manual referee tool, agents.

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <nlohmann/json.hpp>
#include <algorithm>
#include <cstdlib>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "midsize/client/connection.hpp"
#include "midsize/proto/frame.hpp"
#include "midsize/wire/log.hpp"
#include "server_process.hpp"

namespace v1 = midsize::v1;
using midsize::client::AgentIdentity;
using midsize::client::AgentSession;
using midsize::client::Connection;
using midsize::client::Received;
using midsize::test::ServerProcess;
using namespace std::chrono_literals;

namespace {

// a short refereed match in real time at 10x: two halves of 2 s
const std::string kShortMatch = R"(match: {name: refbox, seed: 11, mode: realtime}
field: {preset: msl}
referee: {half_duration_s: 2, half_time_break_s: 1, restart_delay_s: 0.2, prepare_timeout_s: 0.5,
          kick_timeout_s: 0.5}
teams:
  - name: blue
    token: blue-secret
    robots:
      - {number: 1, type: agilo, start: [-3, 0, 0]}
  - name: red
    color: magenta
    token: red-secret
    robots:
      - {number: 1, type: sparrow, start: [3, 0, 180]}
)";

/// A team base station as the league's RefBox sees one: plain TCP,
/// NUL-terminated JSON both ways.
class RefBoxClient {
 public:
  explicit RefBoxClient(std::uint16_t port) {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(port);
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (::connect(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
      ::close(fd_);
      fd_ = -1;
    }
  }
  ~RefBoxClient() {
    if (fd_ >= 0) ::close(fd_);
  }
  bool connected() const { return fd_ >= 0; }

  bool send(const std::string& bytes) {
    return ::send(fd_, bytes.data(), bytes.size(), MSG_NOSIGNAL) ==
           static_cast<ssize_t>(bytes.size());
  }

  /// The next NUL-terminated message; nullopt on timeout or close.
  std::optional<nlohmann::json> next(std::chrono::milliseconds timeout = 5s) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    for (;;) {
      const auto nul = buffer_.find('\0');
      if (nul != std::string::npos) {
        const std::string text = buffer_.substr(0, nul);
        buffer_.erase(0, nul + 1);
        return nlohmann::json::parse(text, nullptr, false);
      }
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
          deadline - std::chrono::steady_clock::now());
      if (left.count() <= 0 || closed_) return std::nullopt;
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, static_cast<int>(left.count())) <= 0) continue;
      char buf[4096];
      const ssize_t n = ::recv(fd_, buf, sizeof buf, 0);
      if (n <= 0) {
        closed_ = true;
        continue;
      }
      buffer_.append(buf, static_cast<std::size_t>(n));
    }
  }

  /// True once the server has closed the connection.
  bool closed_by_server(std::chrono::milliseconds timeout = 5s) {
    while (next(timeout)) {
    }
    return closed_;
  }

 private:
  int fd_ = -1;
  std::string buffer_;
  bool closed_ = false;
};

std::string worldstate(bool with_age) {
  nlohmann::json w = {{"type", "worldstate"},
                      {"teamName", "blue"},
                      {"intention", "attack"},
                      {"robots",
                       {{{"id", 1},
                         {"pose", {-3.0, 0.0, 0.0}},
                         {"targetPose", {-2.0, 0.0, 0.0}},
                         {"velocity", {0.0, 0.0, 0.0}},
                         {"intention", "approach ball"},
                         {"batteryLevel", 90},
                         {"ballEngaged", 0}}}},
                      {"balls", {{{"position", {0.0, 0.0, 0.0}}, {"confidence", 0.9}}}},
                      {"obstacles", nlohmann::json::array()}};
  if (with_age) w["ageMs"] = 20;
  return w.dump() + std::string(1, '\0');
}

/// Runs the manual referee tool; its exit status and what it printed.
std::pair<int, std::string> run_referee_tool(const std::vector<std::string>& args) {
  int out[2];
  if (::pipe(out) != 0) return {-1, ""};
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::dup2(out[1], STDOUT_FILENO);
    ::dup2(out[1], STDERR_FILENO);
    ::close(out[0]);
    std::vector<std::string> all = {std::string(MIDSIZE_BIN_DIR) + "/midsize-referee"};
    all.insert(all.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& a : all) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execv(argv[0], argv.data());
    std::_Exit(127);
  }
  ::close(out[1]);
  std::string text;
  char buf[1024];
  ssize_t n;
  while ((n = ::read(out[0], buf, sizeof buf)) > 0) text.append(buf, static_cast<std::size_t>(n));
  ::close(out[0]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, text};
}

}  // namespace

TEST(RefBoxScenario, TeamsReceiveTheMatchCommandsAndTheirWorldStatesAreChecked) {
  ServerProcess srv(kShortMatch, {"--speed", "10", "--join-timeout", "0.5"});
  ASSERT_TRUE(srv.ready()) << srv.log();
  ASSERT_NE(srv.refbox_port(0), 0);
  ASSERT_NE(srv.refbox_port(1), 0);
  ASSERT_NE(srv.refbox_port(0), srv.refbox_port(1));
  RefBoxClient blue(srv.refbox_port(0)), red(srv.refbox_port(1));
  ASSERT_TRUE(blue.connected() && red.connected());
  const auto welcome = blue.next();
  ASSERT_TRUE(welcome);
  EXPECT_EQ((*welcome)["command"], "WELCOME");
  // the default ids: multicast groups, the form stock base stations compare targetTeam with
  EXPECT_EQ((*welcome)["targetTeam"], "224.16.32.74");
  EXPECT_EQ((*red.next())["targetTeam"], "224.16.32.201");

  // world states: a good one is taken silently, a bad one is refused with the key
  ASSERT_TRUE(blue.send(worldstate(true)));
  ASSERT_TRUE(blue.send(worldstate(false)));
  ASSERT_TRUE(blue.send(std::string("not json") + '\0'));
  std::vector<std::string> errors, commands;
  std::vector<std::string> targets;
  while (auto m = blue.next(10s)) {
    if (m->is_discarded()) {
      ADD_FAILURE() << "the server sent something that is not JSON";
      break;
    }
    if (m->contains("type") && (*m)["type"] == "error") {
      errors.push_back((*m)["message"]);
      continue;
    }
    commands.push_back((*m)["command"]);
    targets.push_back((*m)["targetTeam"]);
    if (commands.back() == "GAMEOVER") break;
  }
  ASSERT_EQ(errors.size(), 2u);
  EXPECT_EQ(errors[0], "worldstate refused: missing key 'ageMs'");
  EXPECT_EQ(errors[1], "worldstate refused: not valid JSON");

  std::string seq;
  for (const auto& c : commands) seq += c + " ";
  ASSERT_GE(commands.size(), 8u) << seq;
  EXPECT_EQ(commands[0], "FIRST_HALF") << seq;
  EXPECT_EQ(commands[1], "KICKOFF") << seq;
  EXPECT_EQ(commands[2], "START") << seq;
  EXPECT_EQ(commands[commands.size() - 2], "END_GAME") << seq;
  EXPECT_EQ(commands.back(), "GAMEOVER") << seq;
  EXPECT_EQ(targets[0], "");  // for both teams
  // the second half is kicked off by the other team
  std::vector<std::string> kickoff_targets;
  bool half_time = false;
  for (std::size_t k = 0; k < commands.size(); ++k) {
    if (commands[k] == "HALF_TIME") half_time = true;
    if (commands[k] == "KICKOFF") kickoff_targets.push_back(targets[k]);
  }
  EXPECT_TRUE(half_time) << seq;
  ASSERT_EQ(kickoff_targets.size(), 2u) << seq;
  EXPECT_NE(kickoff_targets[0], kickoff_targets[1]);
  EXPECT_EQ(srv.wait_exit(10s), 0);
  EXPECT_NE(srv.log().find("worldstate refused: missing key 'ageMs'"), std::string::npos);
}

TEST(RefBoxScenario, ARunawayClientIsDroppedAndTheOthersGoOn) {
  ServerProcess srv(kShortMatch, {"--speed", "10", "--join-timeout", "0.5"});
  ASSERT_TRUE(srv.ready()) << srv.log();
  RefBoxClient runaway(srv.refbox_port(0)), blue(srv.refbox_port(0)), red(srv.refbox_port(1));
  ASSERT_TRUE(runaway.next() && blue.next() && red.next());  // the WELCOMEs
  // 64 KiB and more without a NUL
  ASSERT_TRUE(runaway.send(std::string(70 * 1024, '{')));
  EXPECT_TRUE(runaway.closed_by_server());
  {
    RefBoxClient quitter(srv.refbox_port(1));  // connects and goes away mid-match
    ASSERT_TRUE(quitter.next());
  }
  std::string last_blue, last_red;
  while (auto m = blue.next(10s)) {
    if (m->contains("command")) last_blue = (*m)["command"];
    if (last_blue == "GAMEOVER") break;
  }
  while (auto m = red.next(10s)) {
    if (m->contains("command")) last_red = (*m)["command"];
    if (last_red == "GAMEOVER") break;
  }
  EXPECT_EQ(last_blue, "GAMEOVER");
  EXPECT_EQ(last_red, "GAMEOVER");
  EXPECT_NE(srv.log().find("without a NUL terminator"), std::string::npos);
}

TEST(RefereeScenario, AnOperatorCommandsThroughTheServerWithItsOwnToken) {
  const std::string match = R"(match: {name: manual, seed: 5, duration_s: 600}
field: {preset: msl}
referee: {restart_delay_s: 0.2, prepare_timeout_s: 0.5, kick_timeout_s: 0.5}
teams:
  - {name: blue, token: blue-secret, robots: [{number: 1, type: agilo, start: [-3, 0, 0]}]}
  - {name: red, color: magenta, token: red-secret,
     robots: [{number: 1, type: sparrow, start: [3, 0, 180]}]}
)";
  ServerProcess srv(match, {"--referee-token", "whistle"});
  ASSERT_TRUE(srv.ready()) << srv.log();
  EXPECT_EQ(srv.referee_token(), "whistle");
  Connection watcher;
  {
    ASSERT_FALSE(watcher.connect("127.0.0.1", srv.port()));
    v1::Envelope hello;
    hello.mutable_hello()->set_protocol_version(1);
    hello.mutable_hello()->set_role(v1::ROLE_OBSERVER);
    watcher.send(hello);
  }
  AgentSession blue, red;
  ASSERT_FALSE(
      blue.join("127.0.0.1", srv.port(), AgentIdentity{"blue", 1, "blue-secret", "t", ""}));
  ASSERT_FALSE(red.join("127.0.0.1", srv.port(), AgentIdentity{"red", 1, "red-secret", "t", ""}));
  auto play = [&](int cycles) {
    v1::Percept p;
    for (int k = 0; k < cycles; ++k) {
      for (AgentSession* a : {&blue, &red}) {
        if (a->next_percept(p, 5s) != Received::kEnvelope) return std::optional<v1::Percept>{};
        v1::Command c;
        c.set_cycle(p.cycle());
        a->send(c);
      }
    }
    return std::optional<v1::Percept>{p};
  };
  // the kick-off, START, then play on after the kick time-out
  auto p = play(40);
  ASSERT_TRUE(p);
  EXPECT_EQ(p->referee().play(), v1::PLAY_STATE_RUNNING);
  EXPECT_EQ(p->referee().phase(), v1::MATCH_PHASE_FIRST_HALF);
  EXPECT_GT(p->referee().half_time_left_s(), 0.0);

  const std::string server = "127.0.0.1:" + std::to_string(srv.port());
  auto [wrong, wrong_text] = run_referee_tool({"--server", server, "--token", "guess", "STOP"});
  EXPECT_EQ(wrong, 2);  // a refused token is bad input (docs/cli.md)
  EXPECT_NE(wrong_text.find("wrong referee token"), std::string::npos) << wrong_text;

  auto [ok, ok_text] = run_referee_tool({"--server", server, "--token", "whistle", "STOP"});
  EXPECT_EQ(ok, 0) << ok_text;
  EXPECT_NE(ok_text.find("STOP given"), std::string::npos) << ok_text;
  p = play(2);
  ASSERT_TRUE(p);
  EXPECT_EQ(p->referee().command(), v1::REFEREE_COMMAND_STOP);
  EXPECT_EQ(p->referee().play(), v1::PLAY_STATE_STOPPED);

  auto [corner, corner_text] =
      run_referee_tool({"--server", server, "--token", "whistle", "CORNER", "--team", "red"});
  EXPECT_EQ(corner, 0) << corner_text;
  p = play(2);  // the percept already on its way, then one made after the command
  ASSERT_TRUE(p);
  // the corner, or already its START (the distances were kept at once)
  EXPECT_TRUE(p->referee().command() == v1::REFEREE_COMMAND_CORNER ||
              p->referee().command() == v1::REFEREE_COMMAND_START)
      << p->referee().command();
  EXPECT_FALSE(p->referee().for_both_teams());
  EXPECT_EQ(p->referee().target_team(), 1u);
  ASSERT_TRUE(p->referee().has_designated_position());
  EXPECT_LT(p->referee().designated_position().x(), -8.0);  // red attacks the -x goal

  auto [refused, refused_text] =
      run_referee_tool({"--server", server, "--token", "whistle", "SUBGOAL", "--team", "blue"});
  EXPECT_EQ(refused, 1);
  EXPECT_NE(refused_text.find("blue has no goal to take back"), std::string::npos) << refused_text;

  // observers see each decision with its reason
  bool saw_stop = false, saw_corner = false;
  v1::Envelope e;
  const auto deadline = std::chrono::steady_clock::now() + 5s;
  while (!(saw_stop && saw_corner) && std::chrono::steady_clock::now() < deadline) {
    if (watcher.receive(e, 200ms) != Received::kEnvelope || !e.has_event()) continue;
    if (e.event().kind() != v1::EVENT_KIND_REFEREE) continue;
    if (e.event().referee_command() == v1::REFEREE_COMMAND_STOP && e.event().text() == "operator") {
      saw_stop = true;
    }
    if (e.event().referee_command() == v1::REFEREE_COMMAND_CORNER) saw_corner = true;
  }
  EXPECT_TRUE(saw_stop);
  EXPECT_TRUE(saw_corner);
  EXPECT_TRUE(play(5));  // the match goes on
}

namespace {

/// Every RefBox world-state record of a finished match's log.
std::vector<v1::RefBoxWorldStateRecord> refbox_records(const std::string& path) {
  std::vector<v1::RefBoxWorldStateRecord> out;
  auto log = midsize::wire::LogReader::open(path);
  EXPECT_TRUE(log) << log.error().message();
  if (!log) return out;
  v1::LogRecord r;
  while (log->next(r)) {
    if (r.has_refbox()) out.push_back(r.refbox());
  }
  EXPECT_EQ(log->report().summary().find("all whole") != std::string::npos, true)
      << log->report().summary();
  return out;
}

int replay_tool(const std::string& args) {
  const int status = std::system(
      (std::string(MIDSIZE_BIN_DIR) + "/midsize-replay " + args + " > /dev/null 2>&1").c_str());
  return WEXITSTATUS(status);
}

}  // namespace

TEST(RefBoxScenario, AFloodOfWorldStatesIsCutAtTheRateAndLatin1TextIsRecordedAsItCame) {
  ServerProcess srv(kShortMatch, {"--speed", "10", "--join-timeout", "0.5"});
  ASSERT_TRUE(srv.ready()) << srv.log();
  RefBoxClient blue(srv.refbox_port(0));
  ASSERT_TRUE(blue.next());  // WELCOME
  std::string latin1 = worldstate(true);
  latin1.pop_back();  // its NUL
  latin1.replace(latin1.find("\"blue\""), 6, "\"Bl\xe9u\"");  // é in Latin-1: not UTF-8
  std::string flood = latin1 + '\0';
  for (int k = 0; k < 5000; ++k) flood += std::string("{\"type\":\"worldstate\"}") + '\0';
  ASSERT_TRUE(blue.send(flood));
  int refusals = 0, rate_limited = 0;
  while (auto m = blue.next(10s)) {
    if (m->contains("command") && (*m)["command"] == "GAMEOVER") break;
    if (!m->contains("type") || (*m)["type"] != "error") continue;
    const std::string text = (*m)["message"];
    if (text.rfind("rate limited: more than 30 world states in a second", 0) == 0) {
      ++rate_limited;
    } else {
      ++refusals;
    }
  }
  EXPECT_EQ(rate_limited, 1) << "one refusal says the rest of the second is dropped";
  EXPECT_EQ(refusals, 30) << "the Latin-1 one and 29 of the flood were checked";
  EXPECT_EQ(srv.wait_exit(10s), 0);
  const std::string path = srv.final_log_path();
  const auto records = refbox_records(path);
  ASSERT_EQ(records.size(), 31u) << "30 checked, one for the rate limit";
  EXPECT_EQ(records[0].json(), latin1) << "recorded byte for byte";
  EXPECT_EQ(records[0].refusal(), "not valid JSON");
  EXPECT_EQ(replay_tool("info " + path), 0);
  EXPECT_EQ(replay_tool("eval " + path), 0);
  EXPECT_EQ(replay_tool("export " + path + " --csv " + path + ".csv"), 0);
}

TEST(RefBoxScenario, AMatchEndedByItsDurationOrASignalSendsGameOver) {
  std::string by_duration = kShortMatch;
  by_duration.replace(by_duration.find("mode: realtime}"), 15, "mode: realtime, duration_s: 1}");
  for (const bool signal : {false, true}) {
    SCOPED_TRACE(signal ? "SIGTERM" : "duration");
    ServerProcess srv(signal ? kShortMatch : by_duration,
                      {"--speed", "10", "--join-timeout", "0.1"});
    ASSERT_TRUE(srv.ready()) << srv.log();
    RefBoxClient blue(srv.refbox_port(0)), red(srv.refbox_port(1));
    ASSERT_TRUE(blue.next() && red.next());  // the WELCOMEs
    if (signal) {
      std::this_thread::sleep_for(200ms);
      EXPECT_EQ(srv.terminate(), 0);
    }
    for (RefBoxClient* c : {&blue, &red}) {
      std::vector<std::string> commands;
      while (auto m = c->next(10s)) {
        if (m->contains("command")) commands.push_back((*m)["command"]);
      }
      ASSERT_FALSE(commands.empty());
      EXPECT_EQ(commands.back(), "GAMEOVER");
      EXPECT_EQ(std::count(commands.begin(), commands.end(), "END_GAME"), 0);
    }
  }
}
