// Scenario tests: a real midsize-server process and real clients on loopback.

#include <arpa/inet.h>
#include <ifaddrs.h>
#include <netinet/in.h>

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "midsize/client/connection.hpp"
#include "midsize/proto/frame.hpp"
#include "midsize/wire/log.hpp"
#include "role_fixtures.hpp"
#include "server_process.hpp"

namespace v1 = midsize::v1;
using midsize::client::AgentIdentity;
using midsize::client::AgentSession;
using midsize::client::Connection;
using midsize::client::Received;
using midsize::test::ServerProcess;
using namespace std::chrono_literals;

namespace {

const std::string kMatch = R"(match: {name: scenario, seed: 3, duration_s: 600}
referee: {mode: off}  # these tests are about the transport; tests/referee hold the rules
field: {preset: msl}
teams:
  - name: blue
    token: blue-secret
    robots:
      - {number: 1, type: agilo, start: [-3, 0, 0]}
      - {number: 2, type: sparrow, start: [-3, 2, 0], perception: {fov_deg: 360}}
  - name: red
    color: magenta
    token: red-secret
    goalie: none
    robots:
      - {number: 1, type: sparrow, start: [3, 0, 180]}
server: {control_token: ctl-secret}
)";

/// One agent: joins, then answers each percept with a command.
struct Agent {
  AgentSession session;
  std::optional<std::uint64_t> last_cycle;
  bool cycles_consecutive = true;

  std::optional<std::string> join(const ServerProcess& srv, const std::string& team,
                                  std::uint32_t number, const std::string& token,
                                  const std::string& type = "") {
    return session.join("127.0.0.1", srv.port(), AgentIdentity{team, number, token, "test", type});
  }

  /// Reads the next percept and answers it; the cycle, or nothing on timeout.
  std::optional<std::uint64_t> play(v1::Command command = {}) {
    v1::Percept p;
    if (session.next_percept(p, 5s) != Received::kEnvelope) return std::nullopt;
    if (last_cycle && p.cycle() != *last_cycle + 1) cycles_consecutive = false;
    last_cycle = p.cycle();
    command.set_cycle(p.cycle());
    session.send(command);
    return p.cycle();
  }
};

struct Trio {
  Agent blue1, blue2, red1;
  bool join(const ServerProcess& srv) {
    return !blue1.join(srv, "blue", 1, "blue-secret") &&
           !blue2.join(srv, "blue", 2, "blue-secret") && !red1.join(srv, "red", 1, "red-secret");
  }
  /// Plays n cycles with every agent; false if any agent missed a percept.
  bool play(int n, v1::Command blue1_command = {}) {
    for (int k = 0; k < n; ++k) {
      if (!blue1.play(blue1_command) || !blue2.play() || !red1.play()) return false;
    }
    return blue1.cycles_consecutive && blue2.cycles_consecutive && red1.cycles_consecutive;
  }
};

std::optional<v1::Welcome> join_observer(Connection& c, const ServerProcess& srv, v1::Role role,
                                         const std::string& token = "") {
  return midsize::test::join_role(c, srv.port(), role, token);
}

/// Reads until an Error arrives; its code, or UNSPECIFIED when none came.
v1::ErrorCode next_error(Connection& c, std::chrono::milliseconds timeout = 5s) {
  v1::Envelope e;
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    if (c.receive(e, 200ms) == Received::kEnvelope && e.has_error()) return e.error().code();
  }
  return v1::ERROR_CODE_UNSPECIFIED;
}

/// True when the server closes the connection within the timeout.
bool closed_by_server(Connection& c, std::chrono::milliseconds timeout = 5s) {
  v1::Envelope e;
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    if (c.receive(e, 200ms) == Received::kClosed) return true;
  }
  return false;
}

/// Reads until an event of `kind` arrives.
std::optional<v1::MatchEvent> next_event(Connection& c, v1::EventKind kind,
                                         std::chrono::milliseconds timeout = 5s) {
  v1::Envelope e;
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    if (c.receive(e, 200ms) == Received::kEnvelope && e.has_event() && e.event().kind() == kind) {
      return e.event();
    }
  }
  return std::nullopt;
}

std::string raw_frame(const v1::Envelope& e) {
  std::string s;
  midsize::proto::append_frame(e, s);
  return s;
}

v1::Envelope agent_hello(const std::string& team, std::uint32_t number, const std::string& token,
                         std::uint32_t version = 1, const std::string& type = "") {
  v1::Envelope e;
  v1::Hello* h = e.mutable_hello();
  h->set_protocol_version(version);
  h->set_role(v1::ROLE_AGENT);
  h->set_team(team);
  h->set_player_number(number);
  h->set_token(token);
  h->set_robot_type(type);
  return e;
}

/// A bad client must get `code` and be closed; the trio must play on without losing a cycle.
void expect_refused_and_match_goes_on(ServerProcess& srv, Trio& trio, const std::string& bytes,
                                      v1::ErrorCode code, bool expect_close = true) {
  Connection bad;
  ASSERT_FALSE(bad.connect("127.0.0.1", srv.port()));
  ASSERT_TRUE(bad.send_raw(bytes));
  EXPECT_EQ(next_error(bad), code) << v1::ErrorCode_Name(code);
  if (expect_close) {
    EXPECT_TRUE(closed_by_server(bad));
  }
  EXPECT_TRUE(trio.play(5)) << "the other clients lost a cycle";
}

}  // namespace

TEST(ServerScenario, ReadyLineNamesAddressPortAndGeneratedTokens) {
  const std::string no_tokens = "teams: [{robots: [{number: 1, type: agilo}]}, {robots: []}]\n";
  ServerProcess srv(no_tokens, {});
  ASSERT_TRUE(srv.ready()) << srv.log();
  EXPECT_NE(srv.ready_line().find("listen=127.0.0.1:"), std::string::npos) << srv.ready_line();
  EXPECT_GE(srv.token(0).size(), 16u);
  EXPECT_NE(srv.token(0), srv.token(1));
  EXPECT_FALSE(srv.control_token().empty());
}

TEST(ServerScenario, MatchStartsWhenEveryRobotIsClaimedAndAgentsDrive) {
  ServerProcess srv(kMatch, {"--mode", "sync"});
  ASSERT_TRUE(srv.ready()) << srv.log();
  Connection obs;
  ASSERT_TRUE(join_observer(obs, srv, v1::ROLE_OBSERVER));
  Trio trio;
  ASSERT_TRUE(trio.join(srv));
  const v1::Welcome& w = trio.blue2.session.welcome();
  EXPECT_EQ(w.team(), 0u);
  EXPECT_EQ(w.number(), 2u);
  ASSERT_EQ(w.match().robots_size(), 3);
  EXPECT_EQ(w.match().robots(1).type(), "sparrow");
  // each robot's own camera (the match file's override for blue 2), each team's goalie rule
  EXPECT_DOUBLE_EQ(w.match().robots(0).fov_deg(), 90.0);
  EXPECT_DOUBLE_EQ(w.match().robots(1).fov_deg(), 360.0);
  ASSERT_EQ(w.match().teams_size(), 2);
  EXPECT_EQ(w.match().teams(0).goalie(), v1::GOALIE_RULE_LOWEST_NUMBER);
  EXPECT_EQ(w.match().teams(1).goalie(), v1::GOALIE_RULE_NONE);
  EXPECT_EQ(w.match().robot_types_size(), 2);
  EXPECT_DOUBLE_EQ(w.match().cycle_s(), 0.05);
  ASSERT_TRUE(next_event(obs, v1::EVENT_KIND_MATCH_STARTED));
  v1::Command forward;
  forward.set_v_mps(1.0);
  ASSERT_TRUE(trio.play(40, forward));
  EXPECT_EQ(*trio.blue1.last_cycle, 39u);
  // the observer's true world shows blue 1 has driven forward
  v1::Envelope e;
  double x = -3.0;
  for (int k = 0; k < 200 && obs.receive(e, 1s) == Received::kEnvelope;) {
    if (e.has_world()) {
      x = e.world().robots(0).pose().x();
      if (e.world().cycle() >= 39) break;
    }
  }
  EXPECT_GT(x, -2.2);
}

TEST(ServerScenario, JoinTimeoutStartsWithUnclaimedRobotsStandingStill) {
  ServerProcess srv(kMatch, {"--join-timeout", "0.3"});
  ASSERT_TRUE(srv.ready());
  Agent blue1;
  ASSERT_FALSE(blue1.join(srv, "blue", 1, "blue-secret"));
  for (int k = 0; k < 10; ++k) ASSERT_TRUE(blue1.play()) << "cycle " << k;
  EXPECT_TRUE(blue1.cycles_consecutive);
  EXPECT_NE(srv.log().find("EVENT_KIND_MATCH_STARTED"), std::string::npos);
  // before the start it said whom it still waited for, robot by robot
  EXPECT_NE(srv.log().find("blue 1 claimed; robots to be claimed: blue 2, red 1"), std::string::npos) << srv.log();
}

TEST(ServerScenario, DisconnectStopsTheRobotAndTheTokenReclaimsIt) {
  ServerProcess srv(kMatch, {});
  ASSERT_TRUE(srv.ready());
  Trio trio;
  ASSERT_TRUE(trio.join(srv));
  ASSERT_TRUE(trio.play(3));
  trio.blue2.session.connection().close();
  // the others go on: the server does not wait for a robot whose session is gone
  for (int k = 0; k < 5; ++k) {
    ASSERT_TRUE(trio.blue1.play());
    ASSERT_TRUE(trio.red1.play());
  }
  trio.blue2.last_cycle.reset();
  ASSERT_FALSE(trio.blue2.join(srv, "blue", 2, "blue-secret")) << "re-claim with the team token";
  ASSERT_TRUE(trio.play(3));
  EXPECT_NE(srv.log().find("EVENT_KIND_ROBOT_RELEASED"), std::string::npos);
}

TEST(ServerScenario, HelloRefusalsNameTheProblem) {
  ServerProcess srv(kMatch, {});
  ASSERT_TRUE(srv.ready());
  Agent owner;
  ASSERT_FALSE(owner.join(srv, "blue", 1, "blue-secret"));
  struct Case {
    v1::Envelope hello;
    v1::ErrorCode code;
    const char* text;
  } cases[] = {
      {agent_hello("blue", 1, "blue-secret"), v1::ERROR_CODE_ROBOT_CLAIMED, "live session"},
      {agent_hello("blue", 2, "red-secret"), v1::ERROR_CODE_BAD_TOKEN, "wrong token"},
      {agent_hello("blue", 2, "blue-secret", 2), v1::ERROR_CODE_PROTOCOL_VERSION, "version 2"},
      {agent_hello("blue", 2, "blue-secret", 1, "agilo"), v1::ERROR_CODE_TYPE_MISMATCH,
       "'sparrow'"},
      {agent_hello("blue", 7, "blue-secret"), v1::ERROR_CODE_UNKNOWN_ROBOT, "no player 7"},
      {agent_hello("green", 1, "blue-secret"), v1::ERROR_CODE_UNKNOWN_ROBOT, "no team named"},
  };
  for (const Case& c : cases) {
    Connection conn;
    ASSERT_FALSE(conn.connect("127.0.0.1", srv.port()));
    conn.send(c.hello);
    v1::Envelope reply;
    ASSERT_EQ(conn.receive(reply, 5s), Received::kEnvelope);
    ASSERT_TRUE(reply.has_error()) << c.text;
    EXPECT_EQ(reply.error().code(), c.code) << c.text;
    EXPECT_NE(reply.error().message().find(c.text), std::string::npos) << reply.error().message();
    EXPECT_TRUE(closed_by_server(conn)) << c.text;
  }
  Connection control;
  EXPECT_FALSE(join_observer(control, srv, v1::ROLE_CONTROL, "guess")) << "control needs its token";
}

class ServerBadInput : public ::testing::Test {
 protected:
  void SetUp() override {
    srv_ = std::make_unique<ServerProcess>(kMatch, std::vector<std::string>{});
    ASSERT_TRUE(srv_->ready());
    ASSERT_TRUE(trio_.join(*srv_));
    ASSERT_TRUE(trio_.play(3));
  }
  /// Ends the match; the CLIENT_ERROR events its log holds.
  std::vector<v1::MatchEvent> recorded_client_errors() {
    std::vector<v1::MatchEvent> out;
    EXPECT_EQ(srv_->terminate(), 0);
    auto log = midsize::wire::LogReader::open(srv_->final_log_path());
    EXPECT_TRUE(log) << log.error().message();
    if (!log) return out;
    v1::LogRecord r;
    while (log->next(r)) {
      if (r.has_event() && r.event().kind() == v1::EVENT_KIND_CLIENT_ERROR) out.push_back(r.event());
    }
    return out;
  }
  std::unique_ptr<ServerProcess> srv_;
  Trio trio_;
};

TEST_F(ServerBadInput, GarbageBytes) {
  expect_refused_and_match_goes_on(*srv_, trio_, std::string("\xff\xff\xff\xff\xff\xff\x01", 7),
                                   v1::ERROR_CODE_MALFORMED_FRAME);
  EXPECT_NE(srv_->log().find("127.0.0.1:"), std::string::npos) << "logged with the peer";
}

TEST_F(ServerBadInput, LengthPrefixOverTheLimit) {
  // 1 MiB announced: refused before any body is read
  expect_refused_and_match_goes_on(*srv_, trio_, std::string("\x80\x80\x40", 3),
                                   v1::ERROR_CODE_FRAME_TOO_LARGE);
}

TEST_F(ServerBadInput, FrameThatIsNotAnEnvelope) {
  // a 3-byte frame whose body is an invalid protobuf (field 0, wire type 7)
  expect_refused_and_match_goes_on(*srv_, trio_, std::string("\x03\x07\x07\x07", 4),
                                   v1::ERROR_CODE_MALFORMED_FRAME);
}

TEST_F(ServerBadInput, FirstMessageThatIsNotAHello) {
  v1::Envelope cmd;
  cmd.mutable_command()->set_v_mps(1.0);
  expect_refused_and_match_goes_on(*srv_, trio_, raw_frame(cmd), v1::ERROR_CODE_UNEXPECTED_MESSAGE);
}

TEST_F(ServerBadInput, FrameCutOffMidBody) {
  Connection bad;
  ASSERT_FALSE(bad.connect("127.0.0.1", srv_->port()));
  const std::string frame = raw_frame(agent_hello("blue", 1, "x"));
  bad.send_raw(frame.substr(0, frame.size() / 2));
  bad.close();
  EXPECT_TRUE(trio_.play(5));
}

TEST_F(ServerBadInput, CommandForARobotTheSessionDoesNotOwn) {
  v1::Command c;
  c.set_team(1);
  c.set_number(1);
  c.set_v_mps(2.0);
  ASSERT_TRUE(trio_.blue1.play(c));
  ASSERT_TRUE(trio_.blue2.play());
  ASSERT_TRUE(trio_.red1.play());
  // the refused command was no answer: the match waits for a proper one
  v1::Command mine;
  mine.set_cycle(*trio_.blue1.last_cycle);
  trio_.blue1.session.send(mine);
  ASSERT_TRUE(trio_.blue1.play());  // the error arrives before this percept
  ASSERT_TRUE(trio_.blue1.session.last_error());
  EXPECT_EQ(trio_.blue1.session.last_error()->code(), v1::ERROR_CODE_NOT_YOUR_ROBOT);
  EXPECT_TRUE(trio_.blue2.play() && trio_.red1.play());
  EXPECT_TRUE(trio_.play(3)) << "the session stays open";
  // an observer cannot command at all
  Connection obs;
  ASSERT_TRUE(join_observer(obs, *srv_, v1::ROLE_OBSERVER));
  v1::Envelope e;
  e.mutable_command()->set_v_mps(1.0);
  obs.send(e);
  EXPECT_EQ(next_error(obs), v1::ERROR_CODE_NOT_YOUR_ROBOT);
}

TEST_F(ServerBadInput, NonFiniteCommandIsRefusedAndTheLastOneStays) {
  v1::Command c;
  c.set_v_mps(std::nan(""));
  ASSERT_TRUE(trio_.blue1.play(c));
  ASSERT_TRUE(trio_.blue2.play() && trio_.red1.play());
  ASSERT_TRUE(trio_.blue1.play());
  ASSERT_TRUE(trio_.blue1.session.last_error());
  EXPECT_EQ(trio_.blue1.session.last_error()->code(), v1::ERROR_CODE_BAD_COMMAND);
  EXPECT_NE(trio_.blue1.session.last_error()->message().find("v_mps"), std::string::npos);
  EXPECT_TRUE(trio_.blue2.play() && trio_.red1.play());
  // recorded with the robot, as the docs promise
  const std::vector<v1::MatchEvent> errors = recorded_client_errors();
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0].team(), 0u);
  EXPECT_EQ(errors[0].number(), 1u);
  EXPECT_NE(errors[0].text().find("ERROR_CODE_BAD_COMMAND"), std::string::npos) << errors[0].text();
  EXPECT_NE(errors[0].text().find("v_mps"), std::string::npos) << errors[0].text();
}

TEST_F(ServerBadInput, FloodWithinOneCycleIsDroppedAndCounted) {
  v1::Percept p;
  ASSERT_EQ(trio_.blue1.session.next_percept(p, 5s), Received::kEnvelope);
  v1::Envelope e;
  e.mutable_command()->set_cycle(p.cycle());
  std::string flood;
  for (int k = 0; k < 50; ++k) flood += raw_frame(e);
  trio_.blue1.session.connection().send_raw(flood);
  trio_.blue1.last_cycle = p.cycle();
  ASSERT_TRUE(trio_.blue2.play() && trio_.red1.play());
  ASSERT_TRUE(trio_.blue1.play());
  ASSERT_TRUE(trio_.blue1.session.last_error());
  EXPECT_EQ(trio_.blue1.session.last_error()->code(), v1::ERROR_CODE_RATE_LIMITED);
  EXPECT_TRUE(trio_.blue2.play() && trio_.red1.play());
  EXPECT_TRUE(trio_.play(3)) << "the flooding session stays, the match goes on";
  const std::vector<v1::MatchEvent> errors = recorded_client_errors();
  ASSERT_EQ(errors.size(), 1u) << "one event for the flood, not one per frame";
  EXPECT_NE(errors[0].text().find("ERROR_CODE_RATE_LIMITED"), std::string::npos)
      << errors[0].text();
}

TEST(ServerScenario, CycleTimeoutKeepsTheMatchGoingAndMarksASilentRobotInactive) {
  ServerProcess srv(kMatch, {"--cycle-timeout", "0.05", "--max-missed", "3"});
  ASSERT_TRUE(srv.ready());
  Connection obs;
  ASSERT_TRUE(join_observer(obs, srv, v1::ROLE_OBSERVER));
  Trio trio;
  ASSERT_TRUE(trio.join(srv));
  // blue 2 stops answering (connected but silent)
  for (int k = 0; k < 10; ++k) {
    ASSERT_TRUE(trio.blue1.play());
    ASSERT_TRUE(trio.red1.play());
  }
  EXPECT_TRUE(trio.blue1.cycles_consecutive && trio.red1.cycles_consecutive);
  EXPECT_TRUE(next_event(obs, v1::EVENT_KIND_CYCLE_TIMEOUT));
  EXPECT_NE(srv.log().find("EVENT_KIND_NOT_REPRODUCIBLE"), std::string::npos);
  EXPECT_NE(srv.log().find("EVENT_KIND_ROBOT_INACTIVE"), std::string::npos);
}

TEST(ServerScenario, RealtimeModeAdvancesOnTheClock) {
  ServerProcess srv(kMatch, {"--mode", "realtime", "--speed", "4", "--join-timeout", "0.1"});
  ASSERT_TRUE(srv.ready());
  AgentSession a;
  ASSERT_FALSE(a.join("127.0.0.1", srv.port(), AgentIdentity{"red", 1, "red-secret", "t", ""}));
  v1::Percept p;
  ASSERT_EQ(a.next_percept(p, 5s), Received::kEnvelope);
  const std::uint64_t first = p.cycle();
  const auto t0 = std::chrono::steady_clock::now();
  std::uint64_t last = first;
  while (std::chrono::steady_clock::now() - t0 < 1s) {  // no commands at all: the clock drives
    if (a.next_percept(p, 1s) == Received::kEnvelope) last = p.cycle();
  }
  // 4x real time, 50 ms cycles: about 80 cycles a second
  EXPECT_GT(last - first, 50u);
  EXPECT_LT(last - first, 110u);
}

TEST(ServerScenario, ControlRolePausesStepsPlacesAndResumes) {
  ServerProcess srv(kMatch, {"--mode", "realtime", "--join-timeout", "0.1"});
  ASSERT_TRUE(srv.ready());
  Connection ctl;
  ASSERT_TRUE(join_observer(ctl, srv, v1::ROLE_CONTROL, "ctl-secret"));
  ASSERT_TRUE(next_event(ctl, v1::EVENT_KIND_MATCH_STARTED));
  std::uint64_t latest = 0;  // cycle of the latest world frame read
  v1::Envelope last_frame;
  auto take = [&](const v1::Envelope& e) {
    if (e.has_world()) {
      latest = e.world().cycle();
      last_frame = e;
    }
  };
  auto request = [&](const v1::ControlRequest& r) {
    v1::Envelope e;
    *e.mutable_control() = r;
    ctl.send(e);
    v1::Envelope reply;
    const auto deadline = std::chrono::steady_clock::now() + 5s;
    while (std::chrono::steady_clock::now() < deadline) {
      if (ctl.receive(reply, 200ms) != Received::kEnvelope) continue;
      take(reply);
      if (reply.has_control_reply()) return reply.control_reply().ok();
      if (reply.has_error()) return false;
    }
    return false;
  };
  // reads for a while; how many world frames came
  auto drain = [&](std::chrono::milliseconds span) {
    v1::Envelope e;
    int frames = 0;
    const auto deadline = std::chrono::steady_clock::now() + span;
    while (std::chrono::steady_clock::now() < deadline) {
      if (ctl.receive(e, 50ms) == Received::kEnvelope) {
        frames += e.has_world() ? 1 : 0;
        take(e);
      }
    }
    return frames;
  };
  v1::ControlRequest pause;
  pause.set_pause(true);
  ASSERT_TRUE(request(pause));
  drain(100ms);
  const std::uint64_t paused_at = latest;
  EXPECT_EQ(drain(300ms), 0) << "no frames while paused";
  v1::ControlRequest step;
  step.set_step_cycles(5);
  ASSERT_TRUE(request(step));
  EXPECT_EQ(latest, paused_at + 5);
  v1::ControlRequest place;
  place.mutable_place_ball()->mutable_position()->set_x(2.5);
  place.mutable_place_ball()->mutable_position()->set_y(-1.0);
  ASSERT_TRUE(request(place));
  v1::ControlRequest bad_speed;
  bad_speed.set_speed(1000.0);
  EXPECT_FALSE(request(bad_speed));
  v1::ControlRequest outside;
  outside.mutable_place_ball()->mutable_position()->set_x(99.0);
  EXPECT_FALSE(request(outside));
  step.set_step_cycles(1);
  ASSERT_TRUE(request(step));
  EXPECT_EQ(latest, paused_at + 6);
  EXPECT_NEAR(last_frame.world().ball().position().x(), 2.5, 0.01);
  v1::ControlRequest resume;
  resume.set_resume(true);
  ASSERT_TRUE(request(resume));
  EXPECT_GT(drain(300ms), 3) << "frames flow again";
}

TEST(ServerScenario, MatchEndsAfterItsDurationAndTheServerExitsWithASummary) {
  ServerProcess srv(kMatch, {"--duration", "1", "--join-timeout", "0.1"});
  ASSERT_TRUE(srv.ready());
  EXPECT_EQ(srv.wait_exit(20s), 0);
  const std::string out = srv.rest_of_stdout();
  EXPECT_NE(out.find("ended at 1 s"), std::string::npos) << out;
  EXPECT_NE(out.find("20 cycles"), std::string::npos) << out;
}

TEST(ServerScenario, SigtermEndsTheMatchCleanly) {
  ServerProcess srv(kMatch, {});
  ASSERT_TRUE(srv.ready());
  Connection obs;
  ASSERT_TRUE(join_observer(obs, srv, v1::ROLE_OBSERVER));
  EXPECT_EQ(srv.terminate(), 0);
  EXPECT_TRUE(next_event(obs, v1::EVENT_KIND_MATCH_ENDED, 2s)) << "final events flushed";
}

TEST(ServerScenario, ASlowReaderIsDroppedAndTheMatchGoesOn) {
  ServerProcess srv(kMatch, {"--max-queue-bytes", "65536"});
  ASSERT_TRUE(srv.ready());
  Connection lazy;  // an observer that never reads
  ASSERT_TRUE(join_observer(lazy, srv, v1::ROLE_OBSERVER));
  Trio trio;
  ASSERT_TRUE(trio.join(srv));
  bool dropped = false;
  for (int k = 0; k < 400 && !dropped; ++k) {
    ASSERT_TRUE(trio.play(100)) << "the agents lost a cycle while the observer lagged";
    dropped = srv.log().find("slow reader dropped") != std::string::npos;
  }
  EXPECT_TRUE(dropped) << "the observer's queue never overflowed";
  EXPECT_TRUE(trio.play(20));
  // what the observer finally reads ends with the reason it was dropped
  v1::Envelope e, last;
  while (lazy.receive(e, 3s) == Received::kEnvelope) last = e;
  ASSERT_TRUE(last.has_error()) << last.ShortDebugString();
  EXPECT_EQ(last.error().code(), v1::ERROR_CODE_SLOW_READER);
}

TEST_F(ServerBadInput, RepeatsAfterAnAnswerNeverCostTheNextCyclesAnswer) {
  // blue 1 answers last, and repeats its answer eight times in the same write: its
  // first frame starts the next cycle at once, the repeats land in that one
  ASSERT_TRUE(trio_.blue2.play() && trio_.red1.play());
  v1::Percept p;
  ASSERT_EQ(trio_.blue1.session.next_percept(p, 5s), Received::kEnvelope);
  v1::Envelope e;
  e.mutable_command()->set_cycle(p.cycle());
  std::string burst;
  for (int k = 0; k < 9; ++k) burst += raw_frame(e);
  trio_.blue1.session.connection().send_raw(burst);
  trio_.blue1.last_cycle = p.cycle();
  // the next cycle's real answer is its first for that cycle: never rate-limited
  EXPECT_TRUE(trio_.play(5)) << "the match stalled on a dropped answer";
}

TEST(ServerScenario, IdleConnectionsAndObserversCannotLockTheRobotsOut) {
  ServerProcess srv(kMatch, {"--hello-timeout", "1"});
  ASSERT_TRUE(srv.ready());
  std::vector<std::unique_ptr<Connection>> observers, idle;
  for (int k = 0; k < 60; ++k) {
    observers.push_back(std::make_unique<Connection>());
    ASSERT_TRUE(join_observer(*observers.back(), srv, v1::ROLE_OBSERVER)) << "observer " << k;
  }
  for (int k = 0; k < 60; ++k) {  // connect and say nothing
    idle.push_back(std::make_unique<Connection>());
    ASSERT_FALSE(idle.back()->connect("127.0.0.1", srv.port()));
  }
  // --max-pending (16) took the first idle ones; the rest were told the server is full
  EXPECT_EQ(next_error(*idle.back()), v1::ERROR_CODE_SERVER_FULL);
  // agents are refused while the idle ones wait for their Hello deadline, then claim
  Trio trio;
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  auto claim = [&](Agent& a, const std::string& team, std::uint32_t number,
                   const std::string& token) {
    while (std::chrono::steady_clock::now() < deadline) {
      if (!a.join(srv, team, number, token)) return true;
      EXPECT_EQ(a.session.last_error()->code(), v1::ERROR_CODE_SERVER_FULL);
      std::this_thread::sleep_for(100ms);
    }
    return false;
  };
  ASSERT_TRUE(claim(trio.blue1, "blue", 1, "blue-secret"));
  ASSERT_TRUE(claim(trio.blue2, "blue", 2, "blue-secret"));
  ASSERT_TRUE(claim(trio.red1, "red", 1, "red-secret"));
  EXPECT_TRUE(trio.play(20));
  EXPECT_EQ(next_error(*idle.front()), v1::ERROR_CODE_HELLO_TIMEOUT);
  EXPECT_TRUE(closed_by_server(*idle.front()));
  // observers have 64 places in all: the 65th is refused, and the robots keep theirs
  for (int k = 0; k < 4; ++k) {
    observers.push_back(std::make_unique<Connection>());
    ASSERT_TRUE(join_observer(*observers.back(), srv, v1::ROLE_OBSERVER));
  }
  Connection one_too_many;
  ASSERT_FALSE(one_too_many.connect("127.0.0.1", srv.port()));
  v1::Envelope hello;
  hello.mutable_hello()->set_protocol_version(1);
  hello.mutable_hello()->set_role(v1::ROLE_OBSERVER);
  one_too_many.send(hello);
  EXPECT_EQ(next_error(one_too_many), v1::ERROR_CODE_SERVER_FULL);
  EXPECT_TRUE(trio.play(5));
}

/// This machine's first IPv4 address that is not loopback; "" when it has none.
std::string non_loopback_ipv4() {
  ifaddrs* all = nullptr;
  if (::getifaddrs(&all) != 0) return "";
  std::string found;
  for (ifaddrs* a = all; a != nullptr && found.empty(); a = a->ifa_next) {
    if (a->ifa_addr == nullptr || a->ifa_addr->sa_family != AF_INET) continue;
    const auto* in = reinterpret_cast<const sockaddr_in*>(a->ifa_addr);
    if ((ntohl(in->sin_addr.s_addr) >> 24) == 127) continue;
    char text[INET_ADDRSTRLEN];
    if (::inet_ntop(AF_INET, &in->sin_addr, text, sizeof text)) found = text;
  }
  ::freeifaddrs(all);
  return found;
}

TEST(ServerScenario, BeyondLoopbackOneAddressHasAtMostItsShareOfSessions) {
  const std::string address = non_loopback_ipv4();
  if (address.empty()) GTEST_SKIP() << "this machine has no IPv4 address beyond loopback";
  ServerProcess srv(kMatch, {"--bind", address, "--max-per-address", "3"});
  ASSERT_TRUE(srv.ready()) << srv.log();
  std::vector<std::unique_ptr<Connection>> observers;
  for (int k = 0; k < 3; ++k) {
    observers.push_back(std::make_unique<Connection>());
    ASSERT_TRUE(midsize::test::join_role(*observers.back(), srv.port(), v1::ROLE_OBSERVER, "",
                                         address));
  }
  Connection fourth;
  ASSERT_FALSE(fourth.connect(address, srv.port()));
  EXPECT_EQ(next_error(fourth), v1::ERROR_CODE_SERVER_FULL);
  EXPECT_NE(srv.log().find("(--max-per-address)"), std::string::npos) << srv.log();
}
