// Recording scenarios: a real midsize-server records its match; the log is
// read back, summarized and re-simulated; killed servers leave readable logs.

#include <signal.h>

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include "midsize/client/connection.hpp"
#include "midsize/replay/analysis.hpp"
#include "midsize/replay/eval.hpp"
#include "midsize/replay/render.hpp"

#include <opencv2/imgcodecs.hpp>
#include "midsize/v1/team.pb.h"
#include "role_fixtures.hpp"
#include "server_process.hpp"
#include "result_fixtures.hpp"

namespace v1 = midsize::v1;
namespace mr = midsize::replay;
using midsize::client::AgentIdentity;
using midsize::client::AgentSession;
using midsize::client::Connection;
using midsize::client::Received;
using midsize::test::ServerProcess;
using namespace std::chrono_literals;

namespace {

std::string match_yaml(const std::string& mode) {
  return "match: {name: recorded, seed: 17, mode: " + mode + R"(, duration_s: 600}
field: {preset: msl}
referee: {restart_delay_s: 0.2, prepare_timeout_s: 0.5, kick_timeout_s: 0.5}
radio: {quality: 0.7}
teams:
  - {name: blue, token: blue-secret, robots: [{number: 1, type: agilo, start: [-1, 0, 0]},
                                             {number: 2, type: sparrow, start: [-3, 2, 0]}]}
  - {name: red, color: magenta, token: red-secret,
     robots: [{number: 1, type: sparrow, start: [3, 0, 180]}]}
)";
}

/// Three agents that drive, turn, kick and talk on the radio, so every kind
/// of input and radio traffic is in the log.
struct Players {
  static inline const AgentIdentity kWho[3] = {{"blue", 1, "blue-secret", "t", ""},
                                               {"blue", 2, "blue-secret", "t", ""},
                                               {"red", 1, "red-secret", "t", ""}};
  std::unique_ptr<AgentSession> sessions[3];
  v1::Percept last;  // the last percept blue 1 was sent
  bool join(const ServerProcess& srv) {
    for (int k = 0; k < 3; ++k) {
      if (!rejoin(k, srv)) return false;
    }
    return true;
  }
  /// Player k's session closes (if it had one) and a new one claims its robot.
  bool rejoin(int k, const ServerProcess& srv) {
    const bool had_one = sessions[k] != nullptr;
    sessions[k].reset();
    // the server may not have seen the old session close yet: then the robot is still claimed
    for (int attempt = 0; attempt < (had_one ? 100 : 1); ++attempt) {
      sessions[k] = std::make_unique<AgentSession>();
      if (!sessions[k]->join("127.0.0.1", srv.port(), kWho[k])) return true;
      std::this_thread::sleep_for(20ms);
    }
    return false;
  }
  bool play(int cycles) {
    v1::Percept p;
    for (int k = 0; k < cycles; ++k) {
      int i = 0;
      for (const auto& s : sessions) {
        if (s->next_percept(p, 5s) != Received::kEnvelope) return false;
        if (i == 0) last = p;
        v1::Command c;
        c.set_cycle(p.cycle());
        c.set_v_mps(0.8 - 0.3 * i);
        c.set_omega_radps(((p.cycle() / 20) % 2 == 0 ? 0.6 : -0.6) * (i + 1));
        c.set_kick_speed_mps(p.cycle() % 37 == 0 ? 3.0 : 0.0);
        if (p.cycle() % 2 == 0) c.set_radio_payload("belief " + std::to_string(p.cycle()));
        v1::Telemetry t;
        *t.mutable_own_pose() = p.own_pose();
        t.set_intention(i == 0 ? v1::INTENTION_APPROACH_BALL : v1::INTENTION_SUPPORT);
        c.set_telemetry(t.SerializeAsString());
        s->send(c);
        ++i;
      }
    }
    return true;
  }
};

bool control_request(Connection& c, const ServerProcess& srv, const v1::ControlRequest& req) {
  v1::Envelope e;
  *e.mutable_control() = req;
  c.send(e);
  v1::Envelope in;
  const auto deadline = std::chrono::steady_clock::now() + 5s;
  while (std::chrono::steady_clock::now() < deadline) {
    if (c.receive(in, 200ms) != Received::kEnvelope) continue;
    if (in.has_control_reply()) return in.control_reply().ok();
    if (in.has_error()) return false;
  }
  (void)srv;
  return false;
}

/// Plays a recorded match with inputs of every kind; returns the final log path.
std::string record_a_match(const std::string& mode, std::vector<std::string> args = {}) {
  args.insert(args.end(), {"--control-token", "ctl", "--referee-token", "ref"});
  ServerProcess srv(match_yaml(mode), args);
  EXPECT_TRUE(srv.ready()) << srv.log();
  Connection control;
  EXPECT_FALSE(control.connect("127.0.0.1", srv.port()));
  v1::Envelope hello;
  hello.mutable_hello()->set_protocol_version(1);
  hello.mutable_hello()->set_role(v1::ROLE_CONTROL);
  hello.mutable_hello()->set_token("ctl");
  control.send(hello);
  Players players;
  EXPECT_TRUE(players.join(srv));
  EXPECT_TRUE(players.play(60));
  v1::ControlRequest place;
  place.mutable_place_ball()->mutable_position()->set_x(0.5);
  place.mutable_place_ball()->mutable_position()->set_y(-0.25);
  place.mutable_place_ball()->mutable_velocity()->set_x(2.0);
  EXPECT_TRUE(control_request(control, srv, place));
  EXPECT_TRUE(players.play(40));
  Connection referee;
  EXPECT_FALSE(referee.connect("127.0.0.1", srv.port()));
  hello.mutable_hello()->set_role(v1::ROLE_REFEREE);
  hello.mutable_hello()->set_token("ref");
  referee.send(hello);
  v1::Envelope stop;
  stop.mutable_referee_request()->set_command(v1::REFEREE_COMMAND_STOP);
  stop.mutable_referee_request()->set_for_both_teams(true);
  referee.send(stop);
  EXPECT_TRUE(players.play(40));
  v1::Envelope drop;
  drop.mutable_referee_request()->set_command(v1::REFEREE_COMMAND_DROP_BALL);
  drop.mutable_referee_request()->set_for_both_teams(true);
  referee.send(drop);
  EXPECT_TRUE(players.play(60));
  EXPECT_EQ(srv.terminate(), 0);
  const std::string out = srv.rest_of_stdout();
  const auto at = out.find("midsize-server: log ");
  EXPECT_NE(at, std::string::npos) << out;
  if (at == std::string::npos) return "";
  return out.substr(at + 20, out.find('\n', at) - at - 20);
}

}  // namespace

TEST(RecordingScenario, ASyncMatchIsRecordedAndReSimulatesIdentically) {
  const std::string path = record_a_match("sync");
  ASSERT_FALSE(path.empty());
  EXPECT_NE(path.find("_blue_vs_red_0-0.mslog"), std::string::npos) << path;
  auto log = midsize::wire::LogReader::open(path);
  ASSERT_TRUE(log) << log.error().message();
  const mr::LogSummary s = mr::summarize(*log);
  EXPECT_EQ(s.teams[0], "blue");
  EXPECT_EQ(s.robot_types.at("agilo"), 1);
  EXPECT_EQ(s.robot_types.at("sparrow"), 2);
  EXPECT_EQ(s.seed, 17u);
  EXPECT_GE(s.cycles, 200u);
  // the operator's three inputs took effect between cycles the wall clock chose
  ASSERT_EQ(s.not_reproducible.size(), 3u);
  EXPECT_EQ(s.not_reproducible[0],
            "cycle 60: an operator's ball placement took effect between two cycles the wall "
            "clock chose");
  EXPECT_NE(s.not_reproducible[1].find(": an operator's referee command took effect"),
            std::string::npos)
      << s.not_reproducible[1];
  for (const char* kind : {"world", "percept", "input", "event", "radio", "index"}) {
    EXPECT_GT(s.records.count(kind), 0u) << kind;
  }
  EXPECT_EQ(s.referee_commands.at("DROP_BALL"), 1);
  EXPECT_EQ(s.read.summary().find("all whole") != std::string::npos, true) << s.read.summary();
  const mr::ValidationResult v = mr::validate(*log);
  EXPECT_TRUE(v.identical) << v.message;
  EXPECT_EQ(v.cycles_checked, s.cycles);
}

TEST(RecordingScenario, ARealtimeMatchReSimulatesIdentically) {
  const std::string path = record_a_match("realtime", {"--speed", "5"});
  ASSERT_FALSE(path.empty());
  auto log = midsize::wire::LogReader::open(path);
  ASSERT_TRUE(log) << log.error().message();
  const mr::LogSummary s = mr::summarize(*log);
  ASSERT_FALSE(s.reproducible());
  EXPECT_EQ(s.not_reproducible.front().rfind("cycle 0: realtime mode", 0), 0u)
      << s.not_reproducible.front();
  const mr::ValidationResult v = mr::validate(*log);
  EXPECT_TRUE(v.identical) << v.message;
  EXPECT_GT(v.cycles_checked, 100u);
}

TEST(RecordingScenario, ValidateNamesTheCycleWhereARecordedStateWasAltered) {
  const std::string path = record_a_match("sync");
  ASSERT_FALSE(path.empty());
  auto log = midsize::wire::LogReader::open(path);
  ASSERT_TRUE(log) << log.error().message();
  // copy the log, moving the ball of the world record of cycle 120 by a millimetre
  const std::string altered = path + ".altered.mslog";
  {
    auto w = midsize::test::created_or_fail(midsize::wire::LogWriter::create(altered, log->header()));
    ASSERT_TRUE(w);
    v1::LogRecord r;
    while (log->next(r)) {
      if (r.has_world() && r.world().frame().cycle() == 120) {
        auto* pos = r.mutable_world()->mutable_frame()->mutable_ball()->mutable_position();
        pos->set_x(pos->x() + 0.001);
      }
      w->write(r);
    }
  }
  auto changed = midsize::wire::LogReader::open(altered);
  ASSERT_TRUE(changed) << changed.error().message();
  const mr::ValidationResult v = mr::validate(*changed);
  EXPECT_FALSE(v.identical);
  ASSERT_TRUE(v.first_divergent_cycle);
  EXPECT_EQ(*v.first_divergent_cycle, 120u) << v.message;
  EXPECT_NE(v.message.find("ball at"), std::string::npos) << v.message;
}

TEST(RecordingScenario, AServerKilledMidMatchLeavesALogReadableToItsLastSecond) {
  ServerProcess srv(match_yaml("sync"), {});
  ASSERT_TRUE(srv.ready()) << srv.log();
  const std::string path = srv.log_path();
  ASSERT_NE(path, "-");
  Players players;
  ASSERT_TRUE(players.join(srv));
  ASSERT_TRUE(players.play(130));  // 6.5 s of sim time
  ::kill(srv.pid(), SIGKILL);
  EXPECT_EQ(srv.wait_exit(5s), 128 + SIGKILL);
  auto log = midsize::wire::LogReader::open(path);
  ASSERT_TRUE(log) << log.error().message();
  const mr::LogSummary s = mr::summarize(*log);
  EXPECT_TRUE(s.reproducible()) << s.not_reproducible.front();
  // flushed once per simulated second: at most the last second is lost
  EXPECT_GE(s.duration_s, 6.5 - 1.0 - 1e-9) << s.read.summary();
  EXPECT_LE(s.duration_s, 6.5 + 1e-9);
  const mr::ValidationResult v = mr::validate(*log);
  EXPECT_TRUE(v.identical) << v.message;
  const mr::MatchEvaluation e = mr::evaluate(*log);
  EXPECT_EQ(e.summary.duration_s, s.duration_s);
  for (const mr::RobotEvaluation& r : e.robots) {
    // every command carried telemetry; those of the lost last second are gone
    EXPECT_GE(r.telemetry_cycles, static_cast<std::uint64_t>(s.duration_s / 0.05) - 1);
    EXPECT_LT(r.loc_err_mean_m, 0.5) << "the percept's own pose is near the truth";
  }
}

/// Where in a match a server is killed; `cycles` it played first (-1: before anyone joined).
struct KillMoment {
  const char* name;
  int cycles;
  bool goal_first = false;  // the control role shoots the ball into a goal at cycle 120
};

TEST(RecordingScenario, AServerKilledAtAnyMomentLosesAtMostASecondAndNoRecord) {
  // halves of 10 s and a break of 3 s: half time is cycles 200..260
  std::string yaml = match_yaml("sync");
  yaml.replace(yaml.find("restart_delay_s"), 0, "half_duration_s: 10, half_time_break_s: 3, ");
  const KillMoment moments[] = {{"pre-game", -1},         {"at the start", 0},
                                {"in the first cycle", 1}, {"before the first flush", 19},
                                {"at the first flush", 20}, {"after it", 21},
                                {"in play", 117},          {"mid-goal", 130, true},
                                {"at half time", 230},     {"in the second half", 300}};
  for (const KillMoment& m : moments) {
    SCOPED_TRACE(m.name);
    ServerProcess srv(yaml, {"--control-token", "ctl"});
    ASSERT_TRUE(srv.ready()) << srv.log();
    const std::string path = srv.log_path();
    Players players;
    if (m.cycles >= 0) {
      ASSERT_TRUE(players.join(srv));
      if (m.goal_first) {
        ASSERT_TRUE(players.play(120));
        Connection control;
        ASSERT_TRUE(midsize::test::join_role(control, srv.port(), v1::ROLE_CONTROL, "ctl"));
        v1::ControlRequest shot;
        shot.mutable_place_ball()->mutable_position()->set_x(8.5);
        shot.mutable_place_ball()->mutable_velocity()->set_x(4.0);
        ASSERT_TRUE(control_request(control, srv, shot));
      }
      ASSERT_TRUE(players.play(m.cycles - (m.goal_first ? 120 : 0)));
    }
    ::kill(srv.pid(), SIGKILL);
    EXPECT_EQ(srv.wait_exit(5s), 128 + SIGKILL);
    auto log = midsize::wire::LogReader::open(path);
    ASSERT_TRUE(log) << log.error().message();
    const mr::LogSummary s = mr::summarize(*log);
    EXPECT_FALSE(s.ended);
    // the last answers sent, the server is in that cycle or still one before it
    const double killed_at_s = 0.05 * std::max(0, m.cycles - 1);
    EXPECT_GE(s.duration_s, killed_at_s - 1.0 - 1e-9);
    EXPECT_LE(s.duration_s, killed_at_s + 0.05 + 1e-9);
    EXPECT_EQ(s.read.damaged_stretches, 0u) << s.read.summary();
    const v1::RefereeState& referee = players.last.referee();
    if (m.goal_first) {
      EXPECT_EQ(referee.score_team0() + referee.score_team1(), 1u) << "the kill came mid-goal";
      EXPECT_NE(referee.command(), v1::REFEREE_COMMAND_START) << "the kill came mid-goal";
    }
    if (m.cycles == 230) {
      EXPECT_EQ(referee.phase(), v1::MATCH_PHASE_HALF_TIME);
    }
    const std::string out = (std::filesystem::path(path).parent_path() / "info.txt").string();
    const int status = std::system(
        (std::string(MIDSIZE_BIN_DIR) + "/midsize-replay info " + path + " > " + out).c_str());
    EXPECT_EQ(WEXITSTATUS(status), 0);
    std::ifstream in(out);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_NE(text.find("without an end record"), std::string::npos) << text;
  }
}

TEST(RecordingScenario, ARobotReleasedAndReclaimedMidMatchMakesItNotReproducible) {
  ServerProcess srv(match_yaml("sync"), {});
  ASSERT_TRUE(srv.ready()) << srv.log();
  Players players;
  ASSERT_TRUE(players.join(srv));
  ASSERT_TRUE(players.play(40));
  ASSERT_TRUE(players.rejoin(2, srv));  // red 1's session closes; a new one claims the robot
  ASSERT_TRUE(players.play(40));
  EXPECT_EQ(srv.terminate(), 0);
  auto log = midsize::wire::LogReader::open(srv.final_log_path());
  ASSERT_TRUE(log) << log.error().message();
  const mr::LogSummary s = mr::summarize(*log);
  ASSERT_EQ(s.not_reproducible.size(), 2u) << s.not_reproducible.front();
  // the server noticed the closed session while it waited in cycle 40 for red's answer
  EXPECT_EQ(s.not_reproducible[0],
            "cycle 40: red 1: released mid-match: the cycle it stopped at depends on the wall "
            "clock");
  EXPECT_EQ(s.not_reproducible[1],
            "cycle 40: red 1: claimed mid-match: the cycle it joins at depends on the wall clock");
}

/// A shell that limits the files the server may write to `kib` KiB, as a
/// full disk would: a write past it fails (EFBIG).
std::vector<std::string> file_size_limit(int kib) {
  return {"/bin/sh", "-c", "ulimit -f " + std::to_string(kib * 2) + " && exec \"$@\"", "sh"};
}

std::optional<v1::MatchEvent> next_event_of(Connection& c, v1::EventKind kind,
                                            std::chrono::milliseconds within) {
  v1::Envelope in;
  const auto deadline = std::chrono::steady_clock::now() + within;
  while (std::chrono::steady_clock::now() < deadline) {
    if (c.receive(in, 100ms) != Received::kEnvelope) continue;
    if (in.has_event() && in.event().kind() == kind) return in.event();
  }
  return std::nullopt;
}

TEST(RecordingScenario, AWriteErrorIsReportedAtOnceAndTheLogIsNotCalledComplete) {
  // dash counts ulimit -f in 512-byte blocks: 96 KiB hold about three seconds of this match
  ServerProcess srv(match_yaml("sync"), {}, file_size_limit(96));
  ASSERT_TRUE(srv.ready()) << srv.log();
  Connection observer;
  ASSERT_TRUE(midsize::test::join_role(observer, srv.port(), v1::ROLE_OBSERVER));
  Players players;
  ASSERT_TRUE(players.join(srv));
  ASSERT_TRUE(players.play(200));  // 10 s: the match goes on unrecorded (the default)
  const std::optional<v1::MatchEvent> error =
      next_event_of(observer, v1::EVENT_KIND_RECORD_ERROR, 5s);
  ASSERT_TRUE(error) << srv.log();
  EXPECT_NE(error->text().find("File too large"), std::string::npos) << error->text();
  EXPECT_LT(error->sim_time_s(), 8.0);
  EXPECT_EQ(srv.terminate(), 1) << "the server exits 1 when its log is incomplete";
  EXPECT_NE(srv.log().find("recording failed at"), std::string::npos) << srv.log();
  const std::string path = srv.final_log_path();
  EXPECT_NE(path.find("_incomplete.mslog"), std::string::npos) << path;
  auto log = midsize::wire::LogReader::open(path);
  ASSERT_TRUE(log) << log.error().message();
  const mr::LogSummary s = mr::summarize(*log);
  EXPECT_FALSE(s.ended);
  EXPECT_NE(s.read.summary().find("all whole"), std::string::npos) << s.read.summary();
  EXPECT_GT(s.duration_s, 1.0);
  EXPECT_LE(s.duration_s, error->sim_time_s());
  EXPECT_LE(std::filesystem::file_size(path), 96u * 1024u);
  const mr::ValidationResult v = mr::validate(*log);
  EXPECT_TRUE(v.identical) << v.message;
}

TEST(RecordingScenario, OnRecordErrorStopEndsTheMatch) {
  ServerProcess srv(match_yaml("sync"), {"--on-record-error", "stop"}, file_size_limit(96));
  ASSERT_TRUE(srv.ready()) << srv.log();
  Players players;
  ASSERT_TRUE(players.join(srv));
  EXPECT_FALSE(players.play(200)) << "the match ended when the log could not be written";
  EXPECT_EQ(srv.wait_exit(10s), 1);
  EXPECT_NE(srv.log().find("the match ends (--on-record-error stop)"), std::string::npos)
      << srv.log();
  EXPECT_NE(srv.final_log_path().find("_incomplete.mslog"), std::string::npos);
}

TEST(ReplayTool, SaysWhatIsWrongWithAFileAndExitsAccordingly) {
  const std::string dir = std::filesystem::temp_directory_path() /
                          ("midsize_replay_tool_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  auto run = [&](const std::string& args) {
    const std::string out = dir + "/out.txt";
    const int status = std::system(
        (std::string(MIDSIZE_BIN_DIR) + "/midsize-replay " + args + " > " + out + " 2>&1").c_str());
    std::ifstream in(out);
    std::stringstream text;
    text << in.rdbuf();
    return std::make_pair(WEXITSTATUS(status), text.str());
  };
  std::ofstream(dir + "/empty.mslog").close();
  auto [code, text] = run("info " + dir + "/empty.mslog");
  EXPECT_EQ(code, 2);
  EXPECT_NE(text.find("empty file, not a midsize match log"), std::string::npos) << text;
  std::ofstream(dir + "/match.yaml") << "match: {name: x}\n";
  std::tie(code, text) = run("validate " + dir + "/match.yaml");
  EXPECT_EQ(code, 2);
  EXPECT_NE(text.find("not a midsize match log"), std::string::npos) << text;

  const std::string path = record_a_match("sync");
  ASSERT_FALSE(path.empty());
  std::tie(code, text) = run("info " + path);
  EXPECT_EQ(code, 0) << text;
  EXPECT_NE(text.find("teams      blue vs red"), std::string::npos) << text;
  EXPECT_NE(text.find("reproducible no, 3 reasons:\n  cycle 60: an operator's ball placement"),
            std::string::npos)
      << text;
  std::tie(code, text) = run("validate " + path);
  EXPECT_EQ(code, 0) << text;
  EXPECT_NE(text.find("no divergence"), std::string::npos) << text;
  std::tie(code, text) = run("eval " + path + " --json");
  EXPECT_EQ(code, 0) << text;
  const nlohmann::json report = nlohmann::json::parse(text, nullptr, false);
  ASSERT_FALSE(report.is_discarded()) << text;
  EXPECT_EQ(report["robots"].size(), 3u);
  EXPECT_GT(report["robots"][0]["telemetry_cycles"].get<int>(), 150) << text;
  EXPECT_GT(report["teams"][0]["radio_messages"].get<int>(), 50) << text;
  std::tie(code, text) = run("eval " + path);
  EXPECT_EQ(code, 0) << text;
  EXPECT_NE(text.find("recorded: blue "), std::string::npos) << text;
  std::tie(code, text) = run("export " + path + " --csv " + dir + "/csv");
  EXPECT_EQ(code, 0) << text;
  auto lines = [](const std::string& file) {
    std::ifstream in(file);
    std::vector<std::string> out;
    for (std::string line; std::getline(in, line);) out.push_back(line);
    return out;
  };
  const auto inputs = lines(dir + "/csv/inputs.csv");
  ASSERT_GT(inputs.size(), 100u);
  EXPECT_EQ(inputs[0].rfind("cycle,sim_time_s,effective_cycle,team,number,kind,v_mps", 0), 0u);
  EXPECT_NE(inputs[1].find(",command,"), std::string::npos) << inputs[1];
  const auto robots = lines(dir + "/csv/world_robots.csv");
  EXPECT_GT(robots.size(), 3u * 200u);  // three robots a cycle
  const auto events = lines(dir + "/csv/events.csv");
  bool drop = false;
  for (const auto& l : events)
    drop = drop || l.find("REFEREE_COMMAND_DROP_BALL") != std::string::npos;
  EXPECT_TRUE(drop);
  // the same log cut in the middle of its last record, as a write stopped by a kill leaves
  // it: every whole record is kept, the words say where it stops, and it is no damage (exit 0)
  const auto size = std::filesystem::file_size(path);
  std::filesystem::copy_file(path, dir + "/cut.mslog",
                             std::filesystem::copy_options::overwrite_existing);
  std::filesystem::resize_file(dir + "/cut.mslog", size - 7);
  std::tie(code, text) = run("info " + dir + "/cut.mslog");
  EXPECT_EQ(code, 0) << text;
  EXPECT_NE(text.find("the file is truncated: it stops at byte"), std::string::npos) << text;
  std::tie(code, text) = run("eval " + dir + "/cut.mslog");
  EXPECT_EQ(code, 0) << text;
  EXPECT_NE(text.find("the file is truncated: it stops at byte"), std::string::npos) << text;
}

TEST(ReplayTool, RendersTheFieldWithTheBallWhereTheLogHasIt) {
  const std::string path = record_a_match("sync");
  ASSERT_FALSE(path.empty());
  auto log = midsize::wire::LogReader::open(path);
  ASSERT_TRUE(log) << log.error().message();
  // the world at 5 s, as recorded
  v1::LogRecord r;
  v1::WorldFrame at5;
  while (log->next(r)) {
    if (r.has_world() && r.world().frame().sim_time_s() >= 5.0 - 1e-9) {
      at5 = r.world().frame();
      break;
    }
  }
  ASSERT_GT(at5.cycle(), 0u);
  const std::string png = path + ".png";
  ASSERT_EQ(mr::render_png(*log, 5.0, png, 900), std::nullopt);
  const cv::Mat img = cv::imread(png);
  ASSERT_FALSE(img.empty());
  const mr::FieldView view(log->header().match().field(), 900);
  EXPECT_EQ(img.cols, 900);
  EXPECT_EQ(img.rows, view.height_px);
  const cv::Point2d b = view.to_px(at5.ball().position().x(), at5.ball().position().y());
  const cv::Vec3b px =
      img.at<cv::Vec3b>(static_cast<int>(std::lround(b.y)), static_cast<int>(std::lround(b.x)));
  // orange (BGR about 0, 140, 255) at the ball, green carpet far from everything
  EXPECT_LT(px[0], 60) << "blue " << int(px[0]);
  EXPECT_GT(px[2], 200) << "red " << int(px[2]);
  const cv::Vec3b corner = img.at<cv::Vec3b>(img.rows - 5, 5);
  EXPECT_GT(corner[1], corner[2]);
  EXPECT_EQ(mr::render_png(*log, 1e6, png, 900).value_or(""),
            "no world record at or after 1000000.00 s in this log");
}

// --- midsize-replay play -------------------------------------------------------

namespace {

/// A running `midsize-replay play` and what its ready line says.
struct PlayProcess {
  explicit PlayProcess(const std::string& log, std::vector<std::string> args)
      : proc(with_binary(log, std::move(args)), log + ".play.err") {
    const std::string at = proc.field(" on ");
    port = at.empty() ? 0 : static_cast<std::uint16_t>(std::stoi(at.substr(at.rfind(':') + 1)));
    token = proc.field("control_token=");
  }
  static std::vector<std::string> with_binary(const std::string& log,
                                              std::vector<std::string> args) {
    args.insert(args.begin(), {std::string(MIDSIZE_BIN_DIR) + "/midsize-replay", "play", log});
    return args;
  }
  midsize::test::ChildProcess proc;
  std::uint16_t port = 0;
  std::string token;
};

/// Connects with a Hello of `role`; the answer (Welcome or Error) in `answer`.
bool hello(Connection& c, std::uint16_t port, v1::Role role, const std::string& token,
           v1::Envelope& answer) {
  if (c.connect("127.0.0.1", port)) return false;
  v1::Envelope h;
  h.mutable_hello()->set_protocol_version(1);
  h.mutable_hello()->set_role(role);
  h.mutable_hello()->set_token(token);
  c.send(h);
  return c.receive(answer, 5s) == Received::kEnvelope;
}

/// The next world frame on `c` (events are skipped); cycle 0 after `timeout`.
v1::WorldFrame next_frame(Connection& c, std::chrono::milliseconds timeout = 5000ms) {
  v1::Envelope e;
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    if (c.receive(e, 50ms) == Received::kEnvelope && e.has_world()) return e.world();
  }
  return {};
}

/// Sends a control request; its reply, and the world frames that came before it.
v1::ControlReply control(Connection& c, const v1::ControlRequest& req,
                         std::vector<v1::WorldFrame>* frames_before = nullptr) {
  v1::Envelope e;
  *e.mutable_control() = req;
  c.send(e);
  const auto deadline = std::chrono::steady_clock::now() + 5s;
  while (std::chrono::steady_clock::now() < deadline) {
    if (c.receive(e, 50ms) != Received::kEnvelope) continue;
    if (e.has_control_reply()) return e.control_reply();
    if (e.has_world() && frames_before) frames_before->push_back(e.world());
  }
  v1::ControlReply none;
  none.set_message("no reply");
  return none;
}

/// The recorded world frames by cycle.
std::map<std::uint64_t, v1::WorldFrame> recorded_frames(const std::string& path) {
  auto log = midsize::wire::LogReader::open(path);
  std::map<std::uint64_t, v1::WorldFrame> out;
  v1::LogRecord r;
  while (log && log->next(r)) {
    if (r.has_world()) out[r.world().frame().cycle()] = r.world().frame();
  }
  return out;
}

}  // namespace

TEST(ReplayPlay, ServesTheRecordedFramesWithPauseStepSeekAndSpeed) {
  const std::string path = record_a_match("sync");  // 10 s of 50 ms cycles
  ASSERT_FALSE(path.empty());
  const auto recorded = recorded_frames(path);
  ASSERT_GT(recorded.size(), 150u);
  PlayProcess play(path, {"--speed", "4", "--from", "2", "--hold", "--port", "0"});
  ASSERT_NE(play.port, 0) << play.proc.first_line() << play.proc.stderr_text();
  EXPECT_NE(play.proc.first_line().find("speed=4"), std::string::npos);

  Connection observer, ctl;
  v1::Envelope answer;
  ASSERT_TRUE(hello(observer, play.port, v1::ROLE_OBSERVER, "", answer));
  ASSERT_TRUE(answer.has_welcome()) << answer.DebugString();
  EXPECT_EQ(answer.welcome().match().teams(0).name(), "blue");
  EXPECT_GE(answer.welcome().match().sim_time_s(), 2.0 - 1e-9);
  ASSERT_TRUE(hello(ctl, play.port, v1::ROLE_CONTROL, play.token, answer));
  ASSERT_TRUE(answer.has_welcome()) << answer.DebugString();

  // frames arrive in order, each the recorded one
  v1::WorldFrame f = next_frame(observer);
  ASSERT_GT(f.cycle(), 0u);
  EXPECT_GE(f.sim_time_s(), 2.0 - 1e-9);
  for (int k = 0; k < 5; ++k) {
    const v1::WorldFrame g = next_frame(observer);
    EXPECT_EQ(g.cycle(), f.cycle() + 1);
    ASSERT_TRUE(recorded.count(g.cycle()));
    EXPECT_EQ(g.SerializeAsString(), recorded.at(g.cycle()).SerializeAsString());
    f = g;
  }

  v1::ControlRequest req;
  req.set_pause(true);
  ASSERT_TRUE(control(ctl, req).ok());
  // after the pause's reply nothing more comes (what was in flight is drained first)
  while (next_frame(observer, 300ms).cycle() != 0) {
  }
  EXPECT_EQ(next_frame(ctl, 300ms).cycle(), 0u) << "paused: no frames";

  std::vector<v1::WorldFrame> stepped;
  req.set_step_cycles(5);
  const v1::ControlReply step = control(ctl, req, &stepped);
  EXPECT_TRUE(step.ok()) << step.message();
  std::vector<v1::WorldFrame> seen;
  for (v1::WorldFrame g; (g = next_frame(observer, 300ms)).cycle() != 0;) seen.push_back(g);
  ASSERT_EQ(seen.size(), 5u) << step.message();
  for (std::size_t k = 1; k < seen.size(); ++k) {
    EXPECT_EQ(seen[k].cycle(), seen[k - 1].cycle() + 1);
  }

  req.set_seek_s(7.5);
  const v1::ControlReply seek = control(ctl, req);
  EXPECT_TRUE(seek.ok()) << seek.message();
  const v1::WorldFrame sought = next_frame(observer);
  EXPECT_NEAR(sought.sim_time_s(), 7.5, 1e-6) << "the first frame at or after 7.5 s";
  EXPECT_EQ(next_frame(observer, 300ms).cycle(), 0u) << "still paused after the seek";

  req.set_speed(150);
  EXPECT_FALSE(control(ctl, req).ok()) << "speed out of 0.1 .. 100";
  req.mutable_place_ball()->mutable_position()->set_x(1);
  const v1::ControlReply place = control(ctl, req);
  EXPECT_FALSE(place.ok());
  EXPECT_NE(place.message().find("cannot change the world"), std::string::npos);

  // an observer may not control; it is told so and keeps watching
  v1::Envelope bad;
  bad.mutable_control()->set_resume(true);
  observer.send(bad);
  ASSERT_EQ(observer.receive(answer, 5s), Received::kEnvelope);
  ASSERT_TRUE(answer.has_error());
  EXPECT_EQ(answer.error().code(), v1::ERROR_CODE_UNEXPECTED_MESSAGE);

  req.set_speed(100);
  ASSERT_TRUE(control(ctl, req).ok());
  req.set_resume(true);
  ASSERT_TRUE(control(ctl, req).ok());
  v1::WorldFrame last;
  for (v1::WorldFrame g; (g = next_frame(observer, 1000ms)).cycle() != 0;) last = g;
  EXPECT_EQ(last.cycle(), recorded.rbegin()->first) << "played to the last recorded cycle";
  req.set_resume(true);
  EXPECT_FALSE(control(ctl, req).ok()) << "nothing left to play";
  EXPECT_EQ(play.proc.terminate(), 0);
}

TEST(ReplayPlay, PausedWaitsForTheFirstObserverUnlessAControllerTakesCharge) {
  const std::string path = record_a_match("sync");
  ASSERT_FALSE(path.empty());
  {
    PlayProcess play(path, {"--paused", "--from", "2", "--hold", "--port", "0", "--no-http"});
    ASSERT_NE(play.port, 0) << play.proc.stderr_text();
    std::this_thread::sleep_for(500ms);  // nobody watches: the clock stands
    Connection observer;
    v1::Envelope answer;
    ASSERT_TRUE(hello(observer, play.port, v1::ROLE_OBSERVER, "", answer));
    const v1::WorldFrame first = next_frame(observer);
    EXPECT_NEAR(first.sim_time_s(), 2.0, 0.06) << "the play starts where it waited";
    const v1::WorldFrame later = next_frame(observer);
    EXPECT_GT(later.cycle(), first.cycle()) << "and goes on";
    EXPECT_EQ(play.proc.terminate(), 0);
    // the summary counts what the file holds
    const std::string out = play.proc.rest_of_stdout();
    EXPECT_EQ(out.find("file: 0 records"), std::string::npos) << out;
    EXPECT_NE(out.find(" records, all whole"), std::string::npos) << out;
  }
  {
    PlayProcess play(path, {"--paused", "--from", "2", "--hold", "--port", "0", "--no-http"});
    ASSERT_NE(play.port, 0) << play.proc.stderr_text();
    Connection ctl, observer;
    v1::Envelope answer;
    ASSERT_TRUE(hello(ctl, play.port, v1::ROLE_CONTROL, play.token, answer));
    v1::ControlRequest req;
    req.set_speed(2);
    ASSERT_TRUE(control(ctl, req).ok());  // the controller has taken charge
    ASSERT_TRUE(hello(observer, play.port, v1::ROLE_OBSERVER, "", answer));
    EXPECT_EQ(next_frame(observer, 400ms).cycle(), 0u) << "still paused: the controller resumes";
    req.set_resume(true);
    ASSERT_TRUE(control(ctl, req).ok());
    EXPECT_NE(next_frame(observer).cycle(), 0u);
    EXPECT_EQ(play.proc.terminate(), 0);
  }
}

TEST(ReplayPlay, RefusesWhatAReplayCannotDoAndPlaysAKilledServersLog) {
  ServerProcess srv(match_yaml("sync"), {});
  ASSERT_TRUE(srv.ready()) << srv.log();
  const std::string path = srv.log_path();
  Players players;
  ASSERT_TRUE(players.join(srv));
  ASSERT_TRUE(players.play(90));  // 4.5 s
  ::kill(srv.pid(), SIGKILL);
  EXPECT_EQ(srv.wait_exit(5s), 128 + SIGKILL);
  const auto recorded = recorded_frames(path);
  ASSERT_GT(recorded.size(), 60u);

  PlayProcess play(path, {"--speed", "10"});
  ASSERT_NE(play.port, 0) << play.proc.first_line() << play.proc.stderr_text();
  Connection agent, wrong, garbage, observer;
  v1::Envelope answer;
  ASSERT_TRUE(hello(agent, play.port, v1::ROLE_AGENT, "", answer));
  ASSERT_TRUE(answer.has_error());
  EXPECT_EQ(answer.error().code(), v1::ERROR_CODE_UNEXPECTED_MESSAGE);
  EXPECT_NE(answer.error().message().find("this is a replay"), std::string::npos);
  ASSERT_TRUE(hello(wrong, play.port, v1::ROLE_CONTROL, "not-the-token", answer));
  ASSERT_TRUE(answer.has_error());
  EXPECT_EQ(answer.error().code(), v1::ERROR_CODE_BAD_TOKEN);
  ASSERT_FALSE(garbage.connect("127.0.0.1", play.port));
  garbage.send_raw(std::string("\x05garbage", 8));
  ASSERT_EQ(garbage.receive(answer, 5s), Received::kEnvelope);
  ASSERT_TRUE(answer.has_error());
  EXPECT_EQ(answer.error().code(), v1::ERROR_CODE_MALFORMED_FRAME);

  ASSERT_TRUE(hello(observer, play.port, v1::ROLE_OBSERVER, "", answer));
  ASSERT_TRUE(answer.has_welcome());
  v1::WorldFrame first = next_frame(observer), last = first;
  for (v1::WorldFrame g; (g = next_frame(observer, 2000ms)).cycle() != 0;) last = g;
  EXPECT_EQ(last.cycle(), recorded.rbegin()->first) << "up to the last recorded second";
  EXPECT_EQ(play.proc.wait_exit(5s), 0) << "without --hold it ends after the last frame";
  const std::string summary = play.proc.rest_of_stdout();
  EXPECT_NE(summary.find("played "), std::string::npos) << summary;
  EXPECT_NE(summary.find("refused"), std::string::npos) << summary;
}
