// The match core: a whole refereed match against its golden hash, robot
// inputs that take effect in robot-id order whatever order they arrive in,
// and an input log that replays to the same world.
#include "midsize/match/match_core.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <vector>

#include "midsize/sim/match_loader.hpp"
#include "midsize/sim/testing/scripts.hpp"
#include "midsize/wire/convert.hpp"

namespace ms = midsize::sim;
namespace mm = midsize::match;
namespace v1 = midsize::v1;

namespace {

// The default match file played to its end by the chase script on the match
// core: physics, the referee judging every step (it places the ball for
// every restart), inputs in robot-id order. The value is the one the
// simulation and the referee gave before the match core existed
// (midsize-sim --script chase printed it), so the core changed nothing. If a
// change alters the simulation or the referee on purpose, update it in the
// same commit and say why. 2026-12-22: the AGILO's rail has gripping rollers
// (robots/agilo.yaml handler.grip_mps2); with the grip at 0 it is the hash
// before, 0x82f6073c295c8651.
constexpr std::uint64_t kGoldenRefereedHash = 0x9b9bd749556dc81fULL;

ms::MatchModel load(const std::string& name) {
  ms::LoadResult r = ms::load_match_file(ms::default_config_dir() + "/matches/" + name);
  EXPECT_TRUE(r) << r.error().message();
  return *r;
}

std::string hex(std::uint64_t h) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "0x%016llxULL", static_cast<unsigned long long>(h));
  return buf;
}

/// Every robot's scripted command of a cycle, with its radio payload copied.
struct Pending {
  ms::RobotId robot;
  ms::Command command;
  std::vector<std::byte> payload;
};

std::vector<Pending> scripted(ms::ScriptedPlayers& players, const ms::Simulation& sim) {
  std::vector<Pending> out;
  players.command_all(sim, {[&](ms::RobotId id, const ms::Command& c) {
                              Pending p{id, c, {c.radio_payload.begin(), c.radio_payload.end()}};
                              out.push_back(std::move(p));
                            },
                            [](ms::RobotId, ms::Pose2) {}});
  return out;
}

ms::Command with_payload(const Pending& p) {
  ms::Command c = p.command;
  c.radio_payload = p.payload;
  return c;
}

/// A lossy radio with jitter, so the order of the sends would show in the draws.
ms::MatchModel lossy(ms::MatchModel m) {
  m.radio.quality = 0.7;
  m.radio.latency_jitter_s = 0.03;
  return m;
}

}  // namespace

TEST(MatchCore, ARefereedMatchMatchesTheGoldenHash) {
  const ms::MatchModel m = load("default.yaml");
  mm::MatchCore core(m);
  core.start();
  ms::ScriptedPlayers players(m, ms::ScriptKind::kChase);
  const ms::PlayerOutputs to_core{
      [&](ms::RobotId id, const ms::Command& c) { core.apply_command(id, c); }, {}};
  const auto cycles = static_cast<std::uint64_t>(m.duration_s / m.rates.control_cycle_s + 0.5);
  int decisions = 0;
  for (std::uint64_t c = 0; c < cycles && !core.game_over(); ++c) {
    players.command_all(core.simulation(), to_core);
    core.advance_cycle();
    decisions += static_cast<int>(core.take_referee_events().size());
  }
  EXPECT_TRUE(core.game_over());
  EXPECT_GT(decisions, 10);  // a refereed match: restarts, halves, the end
  EXPECT_EQ(core.hash(), kGoldenRefereedHash) << "world hash is " << hex(core.hash());
}

TEST(MatchCore, RobotInputsTakeEffectInRobotIdOrderWhateverOrderTheyArriveIn) {
  const ms::MatchModel m = lossy(load("default.yaml"));
  mm::MatchCore forward(m), backward(m);
  forward.start();
  backward.start();
  ms::ScriptedPlayers pf(m, ms::ScriptKind::kChase), pb(m, ms::ScriptKind::kChase);
  // the bare simulation, fed in the two orders, shows that the order matters
  ms::Simulation sim_forward(m), sim_backward(m);
  ms::ScriptedPlayers sf(m, ms::ScriptKind::kChase), sb(m, ms::ScriptKind::kChase);
  bool bare_differed = false;
  for (int c = 0; c < 400; ++c) {
    std::vector<Pending> a = scripted(pf, forward.simulation());
    std::vector<Pending> b = scripted(pb, backward.simulation());
    std::reverse(b.begin(), b.end());
    for (const Pending& p : a) forward.apply_command(p.robot, with_payload(p));
    for (const Pending& p : b) backward.apply_command(p.robot, with_payload(p));
    forward.advance_cycle();
    backward.advance_cycle();
    ASSERT_EQ(forward.hash(), backward.hash()) << "cycle " << c;

    std::vector<Pending> x = scripted(sf, sim_forward);
    std::vector<Pending> y = scripted(sb, sim_backward);
    std::reverse(y.begin(), y.end());
    for (const Pending& p : x) sim_forward.submit(p.robot, with_payload(p));
    for (const Pending& p : y) sim_backward.submit(p.robot, with_payload(p));
    sim_forward.advance_cycle();
    sim_backward.advance_cycle();
    bare_differed = bare_differed || sim_forward.hash() != sim_backward.hash();
  }
  EXPECT_TRUE(bare_differed) << "the radio's draws did not depend on the order of the sends";
}

TEST(MatchCore, TheInputLogReplaysToTheSameWorld) {
  const ms::MatchModel m = lossy(load("default.yaml"));
  struct Logged {
    std::uint64_t cycle;
    v1::InputRecord input;
  };
  std::vector<Logged> log;
  std::vector<std::uint64_t> hashes;
  {
    mm::MatchCore core(m);
    core.set_input_log([&](const ms::WorldState& w, const v1::InputRecord& in) {
      EXPECT_EQ(in.effective_cycle(), w.cycle);
      log.push_back({w.cycle, in});
    });
    core.start();
    ms::ScriptedPlayers players(m, ms::ScriptKind::kContested);
    for (int c = 0; c < 300; ++c) {
      std::vector<Pending> cmds = scripted(players, core.simulation());
      std::reverse(cmds.begin(), cmds.end());  // arrival order is not robot order
      for (const Pending& p : cmds) core.apply_command(p.robot, with_payload(p));
      if (c == 100) {
        v1::InputRecord place;
        place.mutable_place_ball()->mutable_position()->set_x(1.0);
        place.mutable_place_ball()->mutable_position()->set_y(-0.5);
        EXPECT_FALSE(core.apply(place));
        v1::InputRecord outside = place;
        outside.mutable_place_ball()->mutable_position()->set_x(99.0);
        EXPECT_EQ(core.apply(outside),
                  "place_ball: position must be finite and inside the barrier");
      }
      if (c == 150) core.apply_stop(m.robots[2].id);
      core.advance_cycle();
      hashes.push_back(core.hash());
    }
  }
  // operator inputs are logged before the staged robot inputs of their cycle,
  // and robot inputs in robot-id order
  for (std::size_t k = 1; k < log.size(); ++k) {
    if (log[k].cycle != log[k - 1].cycle) continue;
    const bool robot_prev = log[k - 1].input.has_command() || log[k - 1].input.has_stopped();
    const bool robot_now = log[k].input.has_command() || log[k].input.has_stopped();
    EXPECT_FALSE(robot_prev && !robot_now) << "an operator input after a robot input, cycle "
                                           << log[k].cycle;
    if (robot_prev && robot_now) {
      const auto a = midsize::wire::find_robot(m, log[k - 1].input.team(), log[k - 1].input.number());
      const auto b = midsize::wire::find_robot(m, log[k].input.team(), log[k].input.number());
      ASSERT_TRUE(a && b);
      EXPECT_LE(a->value, b->value) << "cycle " << log[k].cycle;
    }
  }
  // what the log holds, applied in its order, is the same match
  mm::MatchCore again(m);
  again.start();
  std::size_t next = 0;
  for (std::size_t c = 0; c < hashes.size(); ++c) {
    while (next < log.size() && log[next].cycle == c) again.apply(log[next++].input);
    again.advance_cycle();
    ASSERT_EQ(again.hash(), hashes[c]) << "cycle " << c;
  }
  EXPECT_EQ(next, log.size());
}
