// The bot programs over loopback against a real midsize-server: reaching
// poses, scoring on an empty goal, coordination over the radio in a whole
// midsize-match, play without the radio, and refusals.
#include <gtest/gtest.h>

#include <functional>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <numbers>
#include <optional>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "child_process.hpp"
#include "midsize/client/connection.hpp"
#include "midsize/replay/eval.hpp"
#include "midsize/v1/team.pb.h"
#include "midsize/wire/log.hpp"
#include "role_fixtures.hpp"
#include "server_process.hpp"

namespace mt = midsize::test;
namespace mr = midsize::replay;
namespace v1 = midsize::v1;

namespace {

const std::string kBin = MIDSIZE_BIN_DIR;

/// One robot of team 0 at `start`, no referee. The other team has no robots, so
/// the server starts the match the moment the bot claims its robot: a join
/// timeout (wall clock) would let a slow start decide the outcome. With
/// `parked_opponent` team 1 has a Sparrow in a far corner that no bot claims.
/// `perception` is the match file's perception section.
std::string lone_robot(
    const std::string& type, const std::string& start, double seconds, bool parked_opponent = false,
    const std::string& perception = "{ball_sigma_m: 0.03, ball_sigma_per_m: 0.04}") {
  return "match: {name: lone, seed: 7, mode: sync, duration_s: " + std::to_string(seconds) +
         "}\nreferee: {mode: off}\nperception: " + perception +
         "\nteams:\n"
         "  - name: Solo\n    robots:\n      - {number: 2, type: " +
         type + ", start: [" + start + "]}\n  - name: Parked\n    robots:" +
         (parked_opponent ? "\n      - {number: 1, type: sparrow, start: [4.9, -2.9, 180]}\n"
                          : " []\n");
}

std::string temp_dir(const std::string& name) {
  const auto d = std::filesystem::temp_directory_path() /
                 ("midsize_bots_" + std::to_string(::getpid()) + name);
  std::filesystem::create_directories(d);
  return d.string();
}

/// Runs one bot process to its end against `server`; its exit status.
int run_bot(const std::string& program, mt::ServerProcess& server, std::vector<std::string> extra,
            std::string* err = nullptr, const std::string& team = "Solo", int number = 2,
            const std::string& token = "") {
  std::vector<std::string> args = {kBin + "/" + program,
                                   "--server",
                                   "127.0.0.1:" + std::to_string(server.port()),
                                   "--team",
                                   team,
                                   "--number",
                                   std::to_string(number),
                                   "--token",
                                   token.empty() ? server.token(0) : token};
  args.insert(args.end(), extra.begin(), extra.end());
  mt::ChildProcess bot(args, temp_dir("bot") + "/" + program + ".err");
  const int status = bot.wait_exit(std::chrono::seconds(120));
  if (err) *err = bot.stderr_text();
  return status;
}

/// The server's match log, once it has ended.
midsize::Result<midsize::wire::LogReader> log_of(mt::ServerProcess& server) {
  server.wait_exit(std::chrono::seconds(30));
  std::string path = server.rest_of_stdout();
  path = path.substr(path.find("midsize-server: log ") + 20);
  path = path.substr(0, path.find('\n'));
  auto log = midsize::wire::LogReader::open(path);
  EXPECT_TRUE(log) << log.error().message();
  return log;
}

/// The match log named on midsize-match's "log: PATH" line.
midsize::Result<midsize::wire::LogReader> log_named_in(const std::string& out) {
  const auto at = out.find("log: ");
  if (at == std::string::npos) {
    return midsize::Error{"no 'log: PATH' line in midsize-match's output"};
  }
  auto log = midsize::wire::LogReader::open(out.substr(at + 5, out.find('\n', at) - at - 5));
  EXPECT_TRUE(log) << log.error().message();
  return log;
}

/// The last world frame of the server's log.
v1::WorldFrame last_world(mt::ServerProcess& server) {
  auto log = log_of(server);
  v1::WorldFrame last;
  v1::LogRecord rec;
  while (log && log->next(rec))
    if (rec.has_world()) last = rec.world().frame();
  return last;
}

}  // namespace

// These two check the motion control, not the self-localization: the own pose
// is nearly exact here (with the default 0.09 m per axis the true pose is
// more than 0.2 m from the believed one in about one cycle in twelve).
const std::string kPreciseOwnPose =
    "{ball_sigma_m: 0.03, ball_sigma_per_m: 0.04, own_position_sigma_m: 0.01, "
    "own_heading_sigma_rad: 0.005}";

TEST(BotScenario, AnAgiloBotReachesPosesWithTheRightHeading) {
  for (const auto& [x, y, deg] : {std::tuple{1.5, 1.0, 90.0}, std::tuple{-2.0, -1.5, 180.0}}) {
    mt::ServerProcess server(lone_robot("agilo", "0, 0, 0", 12, false, kPreciseOwnPose));
    ASSERT_TRUE(server.ready());
    const std::string goal =
        std::to_string(x) + "," + std::to_string(y) + "," + std::to_string(deg);
    EXPECT_EQ(run_bot("midsize-agilo", server, {"--goto", goal}), 0);
    const v1::WorldFrame w = last_world(server);
    ASSERT_EQ(w.robots_size(), 1);
    const v1::Pose2& p = w.robots(0).pose();
    EXPECT_LT(std::hypot(p.x() - x, p.y() - y), 0.1) << goal;
    EXPECT_LT(
        std::abs(std::remainder(p.theta() - deg * std::numbers::pi / 180, 2 * std::numbers::pi)),
        0.1)
        << goal;
  }
}

TEST(BotScenario, ASparrowBotReachesPositions) {
  for (const auto& [x, y] : {std::pair{2.0, -1.0}, std::pair{-3.0, 2.0}}) {
    mt::ServerProcess server(lone_robot("sparrow", "0, 0, 0", 10, false, kPreciseOwnPose));
    ASSERT_TRUE(server.ready());
    EXPECT_EQ(
        run_bot("midsize-sparrow", server, {"--goto", std::to_string(x) + "," + std::to_string(y)}),
        0);
    const v1::WorldFrame w = last_world(server);
    const v1::Pose2& p = w.robots(0).pose();
    EXPECT_LT(std::hypot(p.x() - x, p.y() - y), 0.1);
  }
}

TEST(BotScenario, EitherBotScoresOnAnEmptyGoalFromSeveralStarts) {
  const std::pair<std::string, std::string> runs[] = {
      {"agilo", "-1.0, 1.5, 90"}, {"agilo", "-3, -2, 0"}, {"agilo", "2, 2, 180"},
      {"agilo", "0, -2.5, -90"},  {"sparrow", "1, 0, 0"}, {"sparrow", "2, 2, 180"}};
  for (const auto& [type, start] : runs) {
    mt::ServerProcess server(lone_robot(type, start, 40));
    ASSERT_TRUE(server.ready());
    EXPECT_EQ(run_bot("midsize-" + type, server, {}), 0);
    auto log = log_of(server);
    ASSERT_TRUE(log);
    double goal_at = -1;
    v1::LogRecord rec;
    while (goal_at < 0 && log->next(rec)) {
      if (!rec.has_world()) continue;
      const v1::Vec2& b = rec.world().frame().ball().position();
      if (b.x() > 5.2 + 0.11 && std::abs(b.y()) < 1.0) goal_at = rec.world().frame().sim_time_s();
    }
    EXPECT_GT(goal_at, 0) << type << ": no goal from " << start;
  }
}

// The default match over loopback, eight bot processes: exactly one field
// player per team goes for a free ball, and the printed summary is the log's.
TEST(BotScenario, AWholeMatchCoordinatesInterceptionAndReportsTheLogsResult) {
  const std::string dir = temp_dir("match");
  mt::ChildProcess match({kBin + "/midsize-match", "--half", "40", "--record-dir", dir},
                         dir + "/match.err");
  ASSERT_EQ(match.wait_exit(std::chrono::seconds(300)), 0) << match.stderr_text();
  const std::string out = match.first_line() + match.rest_of_stdout();
  auto log = log_named_in(out);
  ASSERT_TRUE(log) << out;
  const mr::MatchEvaluation e = mr::evaluate(*log);
  const std::string score = "score: Mixed " + std::to_string(e.summary.score[0]) + " : " +
                            std::to_string(e.summary.score[1]) + " AGILO";
  EXPECT_NE(out.find(score), std::string::npos) << out;
  EXPECT_EQ(e.summary.phase, "ENDED");
  for (const mr::TeamEvaluation& t : e.teams) {
    EXPECT_GT(t.free_ball_cycles, 300u) << t.name;
    EXPECT_GE(t.single_interceptor_rate, 0.95) << t.name;
    EXPECT_GT(t.radio_bytes_per_s, 1000.0) << t.name;
    EXPECT_EQ(t.radio_delivery_rate, 1.0) << t.name;
  }
  for (const mr::RobotEvaluation& r : e.robots) EXPECT_GT(r.telemetry_cycles, 1000u) << r.number;
  // the oracle judged the decisions: its report lies beside the log, and the
  // printed share is the report's
  EXPECT_NE(out.find("chose the quickest in"), std::string::npos) << out;
  const auto at = out.find("log: ");
  std::string report = out.substr(at + 5, out.find('\n', at) - at - 5);
  report.replace(report.rfind(".mslog"), 6, ".oracle.json");
  EXPECT_TRUE(std::filesystem::exists(report)) << report;
  // progress on stderr (plain lines, not a terminal): the match's sim seconds, the oracle's roll-outs
  const std::string err = match.stderr_text();
  EXPECT_NE(err.find("midsize-match: 85/85 sim s, "), std::string::npos) << err;  // two halves of 40 s and the break
  EXPECT_NE(err.find("midsize-match: oracle: "), std::string::npos) << err;
  EXPECT_EQ(err.find('\r'), std::string::npos) << "no terminal codes in a file";
}

// A series over two seeds under two time models: every match played and
// recorded, pooled figures and the Mann-Whitney comparison in the report.
TEST(BotScenario, ASeriesComparesTwoOptionSetsOverSeedsWithANamedTest) {
  const std::string dir = temp_dir("series");
  mt::ChildProcess match({kBin + "/midsize-match", "--half", "15", "--seeds", "1-2", "--jobs", "2", "--compare",
                          "--time-model learned", "--time-model distance", "--record-dir", dir},
                         dir + "/series.err");
  ASSERT_EQ(match.wait_exit(std::chrono::seconds(300)), 0) << match.stderr_text();
  const std::string out = match.first_line() + match.rest_of_stdout();
  EXPECT_NE(out.find("--time-model learned against --time-model distance"), std::string::npos) << out;
  EXPECT_NE(match.stderr_text().find("midsize-match: 4/4 matches"), std::string::npos) << match.stderr_text();
  std::ifstream in(dir + "/series.json");
  const nlohmann::json report = nlohmann::json::parse(in);
  ASSERT_EQ(report["series"].size(), 2u);
  for (const auto& series : report["series"]) {
    ASSERT_EQ(series["matches"].size(), 2u) << series["label"];
    for (int k = 0; k < 2; ++k) {
      const auto& m = series["matches"][k];
      EXPECT_EQ(m["seed"], k + 1) << "in seed order";
      auto log = midsize::wire::LogReader::open(m["log"].get<std::string>());
      ASSERT_TRUE(log.ok());
      EXPECT_EQ(log->header().seed(), static_cast<std::uint64_t>(k + 1));
      const mr::MatchEvaluation e = mr::evaluate(*log);
      EXPECT_EQ(m["teams"][0]["goals"], e.summary.score[0]);
      EXPECT_EQ(m["teams"][1]["goals"], e.summary.score[1]);
    }
    EXPECT_TRUE(series["pooled"]["both_teams"].contains("free_ball_to_possession_s"));
  }
  const auto& test = report["comparison"]["measures"]["both_teams"]["free_ball_to_possession_s"];
  EXPECT_NE(test["test"].get<std::string>().find("Mann-Whitney"), std::string::npos);
  EXPECT_GE(test["p"].get<double>(), 0.0);
  EXPECT_LE(test["p"].get<double>(), 1.0);
}

// A series asked for wrongly is refused before any process starts, naming the problem.
TEST(BotScenario, ASeriesWithBadSeedsOrOptionSetsIsRefusedNamingTheProblem) {
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"--seeds", "5-1"}, "runs backwards"},
      {{"--seeds", "1,x"}, "not a seed"},
      {{"--seeds", "1,1"}, "given twice"},
      {{"--seeds", "1", "--seed", "3"}, "exclude each other"},
      {{"--compare", "--time-model distance", "--time-model learned"}, "--seeds"},
      {{"--seeds", "1", "--compare", "--bogus 1", "--time-model distance"}, "--compare '--bogus 1'"},
      {{"--seeds", "1", "--compare", "--time-model nope", "--time-model distance"}, "--time-model must be"},
      {{"--seeds", "1", "--compare", "--time-model distance"}, "two option sets"},
      {{"--seeds", "1", "--compare", "--refine maybe", "--refine on"}, "--compare '--refine maybe'"},
      {{"--seeds", "1", "--jobs", "0"}, "--jobs"},
  };
  int k = 0;
  for (const auto& [extra, why] : cases) {
    const std::string dir = temp_dir("bad_series_" + std::to_string(k++));
    std::vector<std::string> args = {kBin + "/midsize-match", "--record-dir", dir + "/m"};
    args.insert(args.end(), extra.begin(), extra.end());
    mt::ChildProcess match(args, dir + "/err");
    EXPECT_EQ(match.wait_exit(std::chrono::seconds(30)), 2) << why;
    EXPECT_NE(match.stderr_text().find(why), std::string::npos) << match.stderr_text();
    EXPECT_FALSE(std::filesystem::exists(dir + "/m")) << "nothing ran: " << why;
  }
}

TEST(BotScenario, WithoutTheRadioRobotsStillPlayOnTheirOwnSensors) {
  const std::string dir = temp_dir("noradio");
  mt::ChildProcess match(
      {kBin + "/midsize-match", "--half", "25", "--no-radio", "--record-dir", dir},
      dir + "/match.err");
  ASSERT_EQ(match.wait_exit(std::chrono::seconds(300)), 0) << match.stderr_text();
  const std::string out = match.first_line() + match.rest_of_stdout();
  auto log = log_named_in(out);
  ASSERT_TRUE(log) << out;
  const mr::MatchEvaluation e = mr::evaluate(*log);
  for (const mr::TeamEvaluation& t : e.teams) {
    EXPECT_EQ(t.radio_messages, 0u);
    EXPECT_GT(t.free_ball_cycles, 100u);
    EXPECT_GT(t.single_interceptor_rate + t.interceptors_2plus_rate, 0.5)
        << t.name;  // someone goes
  }
  double possession = 0;
  for (const mr::RobotEvaluation& r : e.robots) possession += r.possession_s;
  EXPECT_GT(possession, 1.0);  // they reach the ball
}

// The coordination's utility is chosen on the command line: the learned
// models play like the analytic one, a name that is none is bad usage.
TEST(BotScenario, ABotPlaysWithTheLearnedTimeModelAndRefusesAnUnknownOne) {
  mt::ServerProcess server(lone_robot("agilo", "-1.0, 1.5, 90", 40));
  ASSERT_TRUE(server.ready());
  std::string err;
  EXPECT_EQ(run_bot("midsize-agilo", server, {"--time-model", "learned"}, &err), 0) << err;
  EXPECT_NE(err.find("midsize-agilo: joined match 'lone' as Solo #2"), std::string::npos) << "it says when it joined: " << err;
  auto log = log_of(server);
  ASSERT_TRUE(log);
  bool scored = false;
  v1::LogRecord rec;
  while (!scored && log->next(rec)) {
    if (!rec.has_world()) continue;
    const v1::Vec2& b = rec.world().frame().ball().position();
    scored = b.x() > 5.2 + 0.11 && std::abs(b.y()) < 1.0;
  }
  EXPECT_TRUE(scored) << "no goal with the learned time model";
  mt::ServerProcess other(lone_robot("sparrow", "0, 0, 0", 5));
  ASSERT_TRUE(other.ready());
  EXPECT_EQ(run_bot("midsize-sparrow", other, {"--time-model", "oracle"}, &err), 2);
  EXPECT_NE(err.find("--time-model must be learned, analytic, distance-over-speed or distance, not 'oracle'"),
            std::string::npos) << err;
}

/// Reads a lone robot's recording to its end: whether the ball went into the
/// +x goal, and every command's telemetry to `each`.
bool scored_reading_telemetry(midsize::wire::LogReader& log, const std::function<void(const v1::Telemetry&)>& each) {
  bool scored = false;
  v1::LogRecord rec;
  while (log.next(rec)) {
    if (rec.has_world()) {
      const v1::Vec2& b = rec.world().frame().ball().position();
      scored = scored || (b.x() > 5.2 + 0.11 && std::abs(b.y()) < 1.0);
    }
    if (!rec.has_input() || !rec.input().has_command()) continue;
    v1::Telemetry t;
    if (t.ParseFromString(rec.input().command().telemetry())) each(t);
  }
  return scored;
}

// The refined approach (--refine on): the AGILO plans its heading and speed
// at the ball, says so in its telemetry, still scores; a value that is
// neither on nor off is bad usage.
TEST(BotScenario, AnAgiloWithARefinedApproachPlansItInTheTelemetryAndScores) {
  mt::ServerProcess server(lone_robot("agilo", "-1.0, 1.5, 90", 40));
  ASSERT_TRUE(server.ready());
  std::string err;
  EXPECT_EQ(run_bot("midsize-agilo", server, {"--refine", "on"}, &err), 0) << err;
  auto log = log_of(server);
  ASSERT_TRUE(log);
  std::uint32_t plans = 0, fallbacks = 0, refining_cycles = 0;
  const bool scored = scored_reading_telemetry(*log, [&](const v1::Telemetry& t) {
    if (!t.has_refinement()) return;
    ++refining_cycles;
    plans = std::max(plans, t.refinement().plans());
    fallbacks = std::max(fallbacks, t.refinement().fallbacks());
    EXPECT_LE(t.refinement().predicted_s(), t.refinement().fixed_predicted_s() + 1e-9);
    EXPECT_GE(t.refinement().speed_mps(), 0.0);
    EXPECT_LE(t.refinement().speed_mps(), 0.6);
  });
  EXPECT_TRUE(scored) << "no goal with the refined approach";
  EXPECT_GT(refining_cycles, 10u);
  // planned at the start and then at most every 0.5 s, reused in between
  EXPECT_GE(plans, 1u);
  EXPECT_LT(plans, refining_cycles);
  EXPECT_EQ(fallbacks, 0u);
  mt::ServerProcess other(lone_robot("agilo", "0, 0, 0", 5));
  ASSERT_TRUE(other.ready());
  EXPECT_EQ(run_bot("midsize-agilo", other, {"--refine", "maybe"}, &err), 2);
  EXPECT_NE(err.find("--refine"), std::string::npos) << err;
}

// The asserted approach (--assert on): the AGILO judges its approaches with
// the collision tree, says so in its telemetry, still scores.
TEST(BotScenario, AnAgiloWithAnAssertedApproachJudgesItInTheTelemetryAndScores) {
  mt::ServerProcess server(lone_robot("agilo", "-1.0, 1.5, 90", 40));
  ASSERT_TRUE(server.ready());
  std::string err;
  EXPECT_EQ(run_bot("midsize-agilo", server, {"--assert", "on"}, &err), 0) << err;
  auto log = log_of(server);
  ASSERT_TRUE(log);
  std::uint32_t plans = 0, cycles = 0;
  const bool scored = scored_reading_telemetry(*log, [&](const v1::Telemetry& t) {
    if (!t.has_assertion()) return;
    ++cycles;
    plans = std::max(plans, t.assertion().plans());
    EXPECT_LE(t.assertion().asserted() + t.assertion().no_subgoal(), t.assertion().plans());
    if (t.assertion().to_subgoal()) {
      EXPECT_TRUE(t.assertion().predicted_fail());
    }
  });
  EXPECT_TRUE(scored) << "no goal with the asserted approach";
  EXPECT_GT(cycles, 10u);
  EXPECT_GE(plans, 1u);
  EXPECT_LT(plans, cycles) << "judged when an approach starts or its goal moves, not every cycle";
  mt::ServerProcess other(lone_robot("agilo", "0, 0, 0", 5));
  ASSERT_TRUE(other.ready());
  EXPECT_EQ(run_bot("midsize-agilo", other, {"--assert", "yes"}, &err), 2);
  EXPECT_NE(err.find("--assert"), std::string::npos) << err;
}

TEST(BotScenario, ARefusedBotExitsWithTheServersReason) {
  // no join timeout: refused bots claim nothing, so the server waits for the next
  mt::ServerProcess server(lone_robot("agilo", "0, 0, 0", 5));
  ASSERT_TRUE(server.ready());
  std::string err;
  // what the user gave is wrong: bad input, exit 2 (docs/cli.md)
  EXPECT_EQ(run_bot("midsize-agilo", server, {}, &err, "Solo", 2, "wrong"), 2);
  EXPECT_NE(err.find("refused by the server"), std::string::npos) << err;
  EXPECT_NE(err.find("token"), std::string::npos) << err;
  EXPECT_EQ(run_bot("midsize-agilo", server, {}, &err, "Solo", 9), 2);  // no such robot
  EXPECT_NE(err.find("refused by the server"), std::string::npos) << err;
  EXPECT_EQ(run_bot("midsize-agilo", server, {"--robot-type", "sparrow"}, &err), 2);
  EXPECT_NE(err.find("refused by the server"), std::string::npos) << err;
}

TEST(BotScenario, ABotRetriesWithBackOffUntilTheServerListens) {
  const std::string dir = temp_dir("retry");
  std::ofstream(dir + "/match.yaml") << lone_robot("agilo", "0, 0, 0", 3);
  const std::string port = std::to_string(20000 + ::getpid() % 20000);
  // the server comes up 0.8 s after the bot first tries it
  std::thread late([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(800));
    mt::ChildProcess server(
        {kBin + "/midsize-server", "--config", dir + "/match.yaml", "--port", port, "--token0",
         "t0", "--no-refbox", "--no-ssl-vision", "--record-dir", dir + "/m"},
        dir + "/server.err");
    EXPECT_EQ(server.wait_exit(std::chrono::seconds(60)), 0) << server.stderr_text();
  });
  mt::ChildProcess bot({kBin + "/midsize-agilo", "--server", "127.0.0.1:" + port, "--team", "Solo",
                        "--number", "2", "--token", "t0"},
                       dir + "/bot.err");
  EXPECT_EQ(bot.wait_exit(std::chrono::seconds(60)), 0) << bot.stderr_text();
  late.join();
  EXPECT_NE(bot.stderr_text().find("played 60 cycles"), std::string::npos) << bot.stderr_text();
}

namespace {

/// A loopback TCP relay that cuts its first connection once it has passed a
/// number of bytes from the server to the bot: what a flaky link does to a
/// bot, at a point of the match that does not depend on how fast the bot starts.
class CuttableRelay {
 public:
  CuttableRelay(std::uint16_t target, std::size_t cut_after_bytes)
      : target_(target), cut_after_bytes_(cut_after_bytes) {
    listen_fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    ::bind(listen_fd_, reinterpret_cast<sockaddr*>(&a), sizeof a);
    ::listen(listen_fd_, 4);
    socklen_t len = sizeof a;
    ::getsockname(listen_fd_, reinterpret_cast<sockaddr*>(&a), &len);
    port_ = ntohs(a.sin_port);
    thread_ = std::thread([this] { serve(); });
  }
  ~CuttableRelay() {
    stop_ = true;
    ::shutdown(listen_fd_, SHUT_RDWR);
    ::close(listen_fd_);
    thread_.join();
  }
  std::uint16_t port() const { return port_; }
  int connections() const { return connections_; }
  /// Bytes passed from the server to the bot over the first connection.
  std::size_t first_connection_bytes() const { return first_bytes_; }

 private:
  void serve() {
    while (!stop_) {
      pollfd l{listen_fd_, POLLIN, 0};
      if (::poll(&l, 1, 50) <= 0) continue;
      const int client = ::accept(listen_fd_, nullptr, nullptr);
      if (client < 0) continue;
      ++connections_;
      const int server = ::socket(AF_INET, SOCK_STREAM, 0);
      sockaddr_in a{};
      a.sin_family = AF_INET;
      a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
      a.sin_port = htons(target_);
      if (::connect(server, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0)
        relay(client, server, connections_ == 1);
      ::close(server);
      ::close(client);
    }
  }
  void relay(int bot, int server, bool cut) {
    char buf[65536];
    while (!stop_) {
      pollfd p[2] = {{bot, POLLIN, 0}, {server, POLLIN, 0}};
      if (::poll(p, 2, 20) <= 0) continue;
      for (int k = 0; k < 2; ++k) {
        if (!(p[k].revents & (POLLIN | POLLHUP | POLLERR))) continue;
        const ssize_t n = ::read(p[k].fd, buf, sizeof buf);
        if (n <= 0 || ::write(k == 0 ? server : bot, buf, static_cast<std::size_t>(n)) != n) return;
        if (k == 1 && cut) {
          first_bytes_ += static_cast<std::size_t>(n);
          if (first_bytes_ >= cut_after_bytes_) return;
        }
      }
    }
  }
  std::uint16_t target_, port_ = 0;
  std::size_t cut_after_bytes_;
  std::atomic<std::size_t> first_bytes_{0};
  int listen_fd_ = -1;
  std::atomic<bool> stop_{false};
  std::atomic<int> connections_{0};
  std::thread thread_;
};

}  // namespace

TEST(BotScenario, ABotWhoseConnectionDropsRejoinsAndPlaysOn) {
  // realtime at 4x, so the match goes on while the link is down
  mt::ServerProcess server(lone_robot("agilo", "0, 0, 0", 8),
                           {"--mode", "realtime", "--speed", "4"});
  ASSERT_TRUE(server.ready());
  CuttableRelay relay(server.port(), 4000);  // about 2 s into the match
  mt::ChildProcess bot(
      {kBin + "/midsize-agilo", "--server", "127.0.0.1:" + std::to_string(relay.port()), "--team",
       "Solo", "--number", "2", "--token", server.token(0)},
      temp_dir("drop") + "/bot.err");
  EXPECT_EQ(bot.wait_exit(std::chrono::seconds(60)), 0) << bot.stderr_text();
  // the re-join may take another attempt: a server that has not yet seen the
  // old connection close answers ROBOT_CLAIMED, and the bot tries again (under load)
  EXPECT_GE(relay.connections(), 2);
  EXPECT_LE(relay.connections(), 1 + 8);  // the first, then at most its 8 attempts to re-join
  EXPECT_NE(bot.stderr_text().find("reconnects 1"), std::string::npos) << bot.stderr_text();
  auto log = log_of(server);
  ASSERT_TRUE(log);
  int released = 0, claimed = 0;
  v1::LogRecord rec;
  while (log->next(rec)) {
    if (!rec.has_event()) continue;
    released += rec.event().kind() == v1::EVENT_KIND_ROBOT_RELEASED;
    claimed += rec.event().kind() == v1::EVENT_KIND_ROBOT_CLAIMED;
  }
  EXPECT_EQ(claimed, 2);  // claimed again after the drop
  EXPECT_GE(released, 1);
}

TEST(BotScenario, ABotGivesUpOnAnUnreachableServerAfterItsAttempts) {
  mt::ChildProcess lost({kBin + "/midsize-agilo", "--server", "127.0.0.1:1", "--team", "Solo",
                         "--number", "2", "--attempts", "3"},
                        temp_dir("lost") + "/err");
  EXPECT_EQ(lost.wait_exit(std::chrono::seconds(20)), 3);
  EXPECT_NE(lost.stderr_text().find("cannot reach the server after 3 attempts"), std::string::npos)
      << lost.stderr_text();
}

// A bot process that fails: the match goes on without it, and midsize-match
// says which one failed and exits 1.
TEST(BotScenario, MidsizeMatchNamesAFailedBotAndExitsNonZero) {
  const std::string dir = temp_dir("failing");
  const std::string bin = dir + "/bin";
  std::filesystem::create_directories(bin);
  for (const char* exe : {"midsize-server", "midsize-sparrow"})
    std::filesystem::create_symlink(kBin + "/" + exe, bin + "/" + exe);
  std::ofstream(bin + "/midsize-agilo")
      << "#!/bin/sh\necho 'midsize-agilo: broken on purpose' >&2\nexit 7\n";
  std::filesystem::permissions(bin + "/midsize-agilo", std::filesystem::perms::owner_all);
  std::ofstream(dir + "/match.yaml")
      << lone_robot("agilo", "0, 0, 0", 3, true);  // a Sparrow bot plays Parked
  mt::ChildProcess match({kBin + "/midsize-match", "--config", dir + "/match.yaml", "--bin-dir",
                          bin, "--join-timeout", "1", "--record-dir", dir + "/m"},
                         dir + "/match.err");
  EXPECT_EQ(match.wait_exit(std::chrono::seconds(60)), 1);
  const std::string err = match.stderr_text();
  EXPECT_NE(err.find("midsize-agilo Solo #2 failed (exit 7)"), std::string::npos) << err;
  EXPECT_NE(err.find("broken on purpose"), std::string::npos) << err;
  const std::string out = match.first_line() + match.rest_of_stdout();
  EXPECT_NE(out.find("score: Solo 0 : 0 Parked"), std::string::npos)
      << out;  // the match was played
}

// The disk fills up mid-match (a file size limit stands in for it): the
// server says so and exits 1, the log is named incomplete, and midsize-match
// fails instead of printing a score next to a log that stops early.
TEST(BotScenario, MidsizeMatchFailsWhenTheLogCouldNotBeWritten) {
  const std::string dir = temp_dir("full_disk");
  // dash counts ulimit -f in 512-byte blocks: 128 KiB, a few seconds of this match
  mt::ChildProcess match({"/bin/sh", "-c", "ulimit -f 256 && exec \"$@\"", "sh",
                          kBin + "/midsize-match", "--half", "10", "--record-dir", dir + "/m"},
                         dir + "/match.err");
  EXPECT_EQ(match.wait_exit(std::chrono::seconds(120)), 1);
  const std::string err = match.stderr_text();
  EXPECT_NE(err.find("midsize-server failed (exit 1)"), std::string::npos) << err;
  EXPECT_NE(err.find("is incomplete"), std::string::npos) << err;
  const std::string out = match.first_line() + match.rest_of_stdout();
  EXPECT_NE(out.find("_incomplete.mslog"), std::string::npos) << out;
}

// --record-strategies reaches every bot: each one's telemetry says what
// every strategy with every time model would have it do; without it, nothing
TEST(BotScenario, MidsizeMatchPassesRecordStrategiesToEveryBot) {
  for (const bool record : {true, false}) {
    const std::string dir = temp_dir(record ? "record_strategies" : "no_record_strategies");
    std::vector<std::string> args = {kBin + "/midsize-match", "--half", "5", "--record-dir", dir + "/m"};
    if (record) args.push_back("--record-strategies");
    mt::ChildProcess match(args, dir + "/match.err");
    ASSERT_EQ(match.wait_exit(std::chrono::seconds(120)), 0) << match.stderr_text();
    auto log = log_named_in(match.first_line() + match.rest_of_stdout());
    ASSERT_TRUE(log);
    std::map<std::pair<std::uint32_t, std::uint32_t>, int> judged;  // (team, number) -> cycles with a record
    int commands = 0;
    v1::LogRecord rec;
    while (log->next(rec)) {
      if (!rec.has_input() || !rec.input().has_command()) continue;
      v1::Telemetry t;
      if (!t.ParseFromString(rec.input().command().telemetry())) continue;
      ++commands;
      if (t.would_go_judged() != 0) ++judged[{rec.input().team(), rec.input().number()}];
    }
    ASSERT_GT(commands, 1000);
    if (record) {
      ASSERT_EQ(judged.size(), 8u);  // every robot of both teams
      for (const auto& [robot, cycles] : judged) EXPECT_GT(cycles, 100) << robot.first << " #" << robot.second;
    } else {
      EXPECT_TRUE(judged.empty());
    }
  }
}

TEST(BotScenario, MidsizeMatchRefusesABadMatchFileBeforeAnythingStarts) {
  const std::string dir = temp_dir("badfile");
  std::ofstream(dir + "/bad.yaml")
      << "teams:\n  - name: A\n    robots:\n      - {number: 1, type: hovercraft}\n"
         "  - name: B\n    robots:\n      - {number: 1, type: agilo}\n";
  mt::ChildProcess match(
      {kBin + "/midsize-match", "--config", dir + "/bad.yaml", "--record-dir", dir + "/m"},
      dir + "/match.err");
  EXPECT_EQ(match.wait_exit(std::chrono::seconds(20)), 2);
  EXPECT_NE(match.stderr_text().find("hovercraft"), std::string::npos) << match.stderr_text();
  EXPECT_FALSE(std::filesystem::exists(dir + "/m"));  // nothing started, nothing written
}

TEST(BotScenario, TheMinimalExampleBotPlays) {
  mt::ServerProcess server(lone_robot("agilo", "-2, 0, 0", 8));
  ASSERT_TRUE(server.ready());
  mt::ChildProcess bot({kBin + "/midsize-minimal-bot", "--server", "127.0.0.1:" + std::to_string(server.port()),
                        "--team", "Solo", "--number", "2", "--token", server.token(0)},
                       temp_dir("minimal") + "/err");
  EXPECT_EQ(bot.wait_exit(std::chrono::seconds(60)), 0) << bot.stderr_text();
  const v1::WorldFrame w = last_world(server);
  EXPECT_GT(std::hypot(w.ball().position().x(), w.ball().position().y()),
            0.2);  // it reached the ball
}

TEST(BotScenario, ABotKeepsItsRobotWhileTheMatchIsPausedOrWaitsForAnotherRobot) {
  // the bot plays Solo 2; this test plays Parked 1 and stalls, then pauses the match
  mt::ServerProcess server(lone_robot("agilo", "-2, 0, 0", 12, /*parked_opponent=*/true),
                           {"--control-token", "ctl"});
  ASSERT_TRUE(server.ready());
  int bot_status = -1;
  std::string bot_err;
  std::thread bot([&] {  // run_bot waits for the bot's end
    bot_status = run_bot("midsize-agilo", server, {"--percept-timeout", "2"}, &bot_err);
  });
  midsize::client::AgentSession parked;
  ASSERT_FALSE(parked.join("127.0.0.1", server.port(),
                           midsize::client::AgentIdentity{"Parked", 1, server.token(1), "t", ""}));
  auto play = [&](int cycles) {
    v1::Percept p;
    for (int k = 0; k < cycles; ++k) {
      if (parked.next_percept(p, std::chrono::seconds(5)) != midsize::client::Received::kEnvelope)
        return false;
      v1::Command c;
      c.set_cycle(p.cycle());
      parked.send(c);
    }
    return true;
  };
  ASSERT_TRUE(play(40));
  // a sync cycle that waits 3 s for this robot: longer than the bot's percept time-out
  v1::Percept p;
  ASSERT_EQ(parked.next_percept(p, std::chrono::seconds(5)), midsize::client::Received::kEnvelope);
  std::this_thread::sleep_for(std::chrono::seconds(3));
  v1::Command c;
  c.set_cycle(p.cycle());
  parked.send(c);
  ASSERT_TRUE(play(40));
  // paused by control for 3 s
  midsize::client::Connection control;
  ASSERT_TRUE(mt::join_role(control, server.port(), v1::ROLE_CONTROL, "ctl"));
  v1::Envelope e;
  e.mutable_control()->set_pause(true);
  control.send(e);
  std::this_thread::sleep_for(std::chrono::seconds(3));
  e.Clear();
  e.mutable_control()->set_resume(true);
  control.send(e);
  EXPECT_TRUE(parked.last_heartbeat()) << "the waiting agent heard heartbeats too";
  while (play(1)) {
  }
  bot.join();
  EXPECT_EQ(bot_status, 0) << bot_err;
  EXPECT_NE(bot_err.find("reconnects 0"), std::string::npos) << bot_err;
  auto log = log_of(server);
  ASSERT_TRUE(log);
  int claimed = 0, released = 0, paused = 0;
  v1::LogRecord rec;
  while (log->next(rec)) {
    if (!rec.has_event()) continue;
    claimed += rec.event().kind() == v1::EVENT_KIND_ROBOT_CLAIMED;
    released += rec.event().kind() == v1::EVENT_KIND_ROBOT_RELEASED;
    paused += rec.event().kind() == v1::EVENT_KIND_PAUSED;
  }
  EXPECT_EQ(claimed, 2) << "nobody claimed again";
  EXPECT_EQ(released, 0);
  EXPECT_EQ(paused, 1);
}

TEST(BotScenario, ABotRetriesWhileTheServerIsFull) {
  mt::ServerProcess server(lone_robot("sparrow", "-2, 0, 0", 3),
                           {"--max-pending", "1", "--hello-timeout", "1"});
  ASSERT_TRUE(server.ready());
  midsize::client::Connection idle;  // holds the one place for a connection without a Hello
  ASSERT_FALSE(idle.connect("127.0.0.1", server.port()));
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  std::string err;
  EXPECT_EQ(run_bot("midsize-sparrow", server, {}, &err), 0) << err;
  EXPECT_NE(err.find("played"), std::string::npos) << err;
  EXPECT_NE(server.log().find("have not yet sent their Hello"), std::string::npos)
      << "the bot was refused at first";
}

/// A bot process the test can kill: started with posix_spawn, output to `log_path`.
class KillableBot {
 public:
  KillableBot(const std::vector<std::string>& argv, const std::string& log_path) {
    std::vector<char*> args;
    for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    posix_spawn_file_actions_t io;
    posix_spawn_file_actions_init(&io);
    posix_spawn_file_actions_addopen(&io, 1, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addopen(&io, 2, log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (posix_spawn(&pid_, args[0], &io, nullptr, args.data(), environ) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&io);
  }
  ~KillableBot() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGKILL);
    ::waitpid(pid_, nullptr, 0);
  }
  bool running() const { return pid_ > 0; }
  void kill() {
    ::kill(pid_, SIGKILL);
    ::waitpid(pid_, nullptr, 0);
    pid_ = -1;
  }
  /// Its exit status once it ended on its own.
  int wait() {
    int status = 0;
    ::waitpid(pid_, &status, 0);
    pid_ = -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }

 private:
  pid_t pid_ = -1;
};

// A killed bot's robot stands where it died, next to the ball, and its
// teammates still see it: it is silent on the radio, so it is no candidate,
// and one of the living goes for the ball.
TEST(BotScenario, AKilledBotsTeammatesGoForTheBallItStandsBeside) {
  const std::string yaml =
      "match: {name: killed, seed: 5, mode: realtime, duration_s: 14}\nreferee: {mode: off}\n"
      "teams:\n  - name: Solo\n    robots:\n"
      "      - {number: 1, type: agilo, start: [-4.5, 0, 0]}\n"
      "      - {number: 2, type: agilo, start: [-3, 2, 0]}\n"
      "      - {number: 3, type: agilo, start: [-0.6, 0, 0]}\n"
      "      - {number: 4, type: agilo, start: [-3, -2, 0]}\n"
      "  - name: Parked\n    robots: []\n";
  mt::ServerProcess server(yaml, {"--speed", "2"});
  ASSERT_TRUE(server.ready());
  const std::string dir = temp_dir("killed");
  std::vector<std::unique_ptr<KillableBot>> bots;
  for (int number = 1; number <= 4; ++number) {
    bots.push_back(std::make_unique<KillableBot>(
        std::vector<std::string>{kBin + "/midsize-agilo", "--server",
                                 "127.0.0.1:" + std::to_string(server.port()), "--team", "Solo",
                                 "--number", std::to_string(number), "--token", server.token(0)},
        dir + "/bot" + std::to_string(number) + ".err"));
    ASSERT_TRUE(bots.back()->running());
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(2000));  // about 4 s of the match
  bots[2]->kill();  // number 3, the interceptor, at the ball
  for (int k : {0, 1, 3}) EXPECT_EQ(bots[static_cast<std::size_t>(k)]->wait(), 0);
  auto log = log_of(server);
  ASSERT_TRUE(log);
  double killed_at = -1;
  std::map<std::uint64_t, bool> someone_goes;  // cycle -> a living field player intends the ball
  v1::LogRecord rec;
  while (log->next(rec)) {
    if (rec.has_event() && rec.event().kind() == v1::EVENT_KIND_ROBOT_RELEASED &&
        rec.event().number() == 3) {
      killed_at = rec.event().sim_time_s();
    }
    if (killed_at < 0 || !rec.has_input() || !rec.input().has_command()) continue;
    // a second after the kill the radio timeout has passed
    if (rec.sim_time_s() < killed_at + 1.5) continue;
    const std::uint32_t number = rec.input().number();
    if (number != 2 && number != 4) continue;
    v1::Telemetry t;
    if (!t.ParseFromString(rec.input().command().telemetry())) continue;
    someone_goes[rec.input().effective_cycle()] |= t.intention() == v1::INTENTION_APPROACH_BALL;
  }
  ASSERT_GT(killed_at, 1.0);
  ASSERT_GT(someone_goes.size(), 100u);
  std::size_t going = 0;
  for (const auto& [cycle, goes] : someone_goes) going += goes;
  EXPECT_GE(static_cast<double>(going) / static_cast<double>(someone_goes.size()), 0.95)
      << going << " of " << someone_goes.size() << " cycles after the kill";
}
