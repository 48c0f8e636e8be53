#include "midsize/server/in_process.hpp"

#include <gtest/gtest.h>

#include "match_fixtures.hpp"

namespace v1 = midsize::v1;
using midsize::client::AgentIdentity;
using midsize::client::Received;
using namespace std::chrono_literals;

namespace {
const std::string kMatch = R"(match: {duration_s: 2}
field: {preset: msl}
teams:
  - {name: blue, token: b, robots: [{number: 1, type: agilo, start: [-3, 0, 0]}]}
  - {name: red, token: r, robots: [{number: 1, type: sparrow, start: [3, 0, 180]}]}
)";
}  // namespace

TEST(InProcessMatch, TwoTransportsPlayInLockstepUntilTheEnd) {
  const midsize::sim::MatchModel m = midsize::test::load_or_fail(kMatch);
  midsize::server::InProcessMatch match(m);
  auto blue = match.transport();
  auto red = match.transport();
  ASSERT_FALSE(blue->join(AgentIdentity{"blue", 1, "b", "t", "agilo"}));
  v1::Percept p;
  EXPECT_EQ(blue->next_percept(p, 0ms), Received::kTimeout) << "pre-game until red joins";
  ASSERT_FALSE(red->join(AgentIdentity{"red", 1, "r", "t", ""}));
  int cycles = 0;
  for (;;) {
    if (blue->next_percept(p, 0ms) != Received::kEnvelope) break;
    v1::Command c;
    c.set_cycle(p.cycle());
    c.set_v_mps(1.0);
    blue->send(c);
    EXPECT_EQ(blue->next_percept(p, 0ms), Received::kTimeout) << "waits for red";
    ASSERT_EQ(red->next_percept(p, 0ms), Received::kEnvelope);
    v1::Command r;
    r.set_cycle(p.cycle());
    red->send(r);
    ++cycles;
  }
  EXPECT_EQ(cycles, 40);  // 2 s of 50 ms cycles
  EXPECT_GT(match.state().robots[0].pose.x, -2.0);
}

TEST(InProcessMatch, RefusalsMatchTheServersAndTheTokenReclaims) {
  const midsize::sim::MatchModel m = midsize::test::load_or_fail(kMatch);
  midsize::server::InProcessMatch match(m);
  auto a = match.transport();
  auto b = match.transport();
  ASSERT_FALSE(a->join(AgentIdentity{"blue", 1, "b", "", ""}));
  EXPECT_TRUE(b->join(AgentIdentity{"blue", 1, "b", "", ""}));
  EXPECT_EQ(b->last_error()->code(), v1::ERROR_CODE_ROBOT_CLAIMED);
  EXPECT_TRUE(b->join(AgentIdentity{"blue", 1, "x", "", ""}));
  EXPECT_EQ(b->last_error()->code(), v1::ERROR_CODE_BAD_TOKEN);
  EXPECT_TRUE(b->join(AgentIdentity{"blue", 1, "b", "", "sparrow"}));
  EXPECT_EQ(b->last_error()->code(), v1::ERROR_CODE_TYPE_MISMATCH);
  a.reset();  // gone: the robot can be claimed again
  EXPECT_FALSE(b->join(AgentIdentity{"blue", 1, "b", "", ""}));
}

TEST(InProcessMatch, LiveGroundTruthGivesTheRobotsTheGlobalState) {
  const midsize::sim::MatchModel m = midsize::test::load_or_fail(R"(match: {duration_s: 1}
groundtruth: {live: true, global_state: true}
teams:
  - {name: blue, token: b, robots: [{number: 1, type: agilo, start: [-2, 1, 0]}]}
  - {name: red, color: magenta, token: r, robots: [{number: 2, type: sparrow, start: [2, -1, 3.14]}]}
)");
  midsize::server::InProcessMatch match(m);
  auto blue = match.transport();
  auto red = match.transport();
  ASSERT_FALSE(blue->join(AgentIdentity{"blue", 1, "b", "t", ""}));
  ASSERT_FALSE(red->join(AgentIdentity{"red", 2, "r", "t", ""}));
  v1::Percept p;
  int frames = 0;
  while (blue->next_percept(p, 0ms) == Received::kEnvelope) {
    if (p.has_global_state()) {
      ++frames;
      ASSERT_EQ(p.global_state().robots_size(), 2);
      for (const v1::DetectedRobot& d : p.global_state().robots()) {
        const double x = d.team() == 0 ? -2.0 : 2.0;
        EXPECT_NEAR(d.pose().x(), x, 0.02) << "standing where it started";
      }
    }
    v1::Command c;
    c.set_cycle(p.cycle());
    blue->send(c);
    ASSERT_EQ(red->next_percept(p, 0ms), Received::kEnvelope);
    c.set_cycle(p.cycle());
    red->send(c);
  }
  EXPECT_GE(frames, 15) << "every percept after the first camera frame";
}
