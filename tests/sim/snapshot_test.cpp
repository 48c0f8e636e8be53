// Snapshots of a whole Simulation: two restores (or clones) of one snapshot
// run bit-identically, contacts included.
#include <gtest/gtest.h>

#include <vector>

#include "match_fixtures.hpp"
#include "midsize/sim/match_loader.hpp"
#include "midsize/sim/simulation.hpp"
#include "midsize/sim/testing/scripts.hpp"

namespace ms = midsize::sim;

namespace {

ms::MatchModel contested_match() {
  ms::LoadResult r = ms::load_match_file(ms::default_config_dir() + "/matches/default.yaml");
  EXPECT_TRUE(r) << r.error().message();
  ms::MatchModel m = *r;
  m.seed = 41;
  m.radio.quality = 0.7;  // losses and outages: the radio's streams and queues matter
  m.radio.latency_jitter_s = 0.03;
  return m;
}

std::vector<std::uint64_t> run(ms::Simulation& sim, ms::ScriptKind kind, int cycles) {
  ms::ScriptedPlayers players(sim.model(), kind);
  std::vector<std::uint64_t> hashes;
  for (int c = 0; c < cycles; ++c) {
    players.command_all(sim);
    sim.advance_cycle();
    hashes.push_back(sim.hash());
  }
  return hashes;
}

TEST(Snapshot, TwoRestoresRunBitIdenticallyContactsIncluded) {
  const ms::MatchModel m = contested_match();
  ms::Simulation original(m);
  run(original, ms::ScriptKind::kContested, 200);  // robots crowd the ball: contacts in force
  const ms::SimulationSnapshot snap = original.snapshot();
  const std::uint64_t at_snapshot = original.hash();
  const auto contacts_before = original.state().counters.steps_with_contact;
  run(original, ms::ScriptKind::kContested, 37);  // the original's world moves on
  ASSERT_NE(original.hash(), at_snapshot);

  ms::Simulation fresh(m);
  fresh.restore(snap);
  EXPECT_EQ(fresh.hash(), at_snapshot);
  original.restore(snap);  // into a world with another past
  EXPECT_EQ(original.hash(), at_snapshot);
  std::unique_ptr<ms::Simulation> cloned = fresh.clone();

  const auto a = run(fresh, ms::ScriptKind::kContested, 300);
  const auto b = run(original, ms::ScriptKind::kContested, 300);
  const auto c = run(*cloned, ms::ScriptKind::kContested, 300);
  for (std::size_t k = 0; k < a.size(); ++k) {
    ASSERT_EQ(a[k], b[k]) << "cycle " << k << " after the restore";
    ASSERT_EQ(a[k], c[k]) << "cycle " << k << " after the clone";
  }
  EXPECT_GT(fresh.state().counters.steps_with_contact, contacts_before + 100)
      << "the runs must have been full of contacts";
}

TEST(Snapshot, RestoredPerceptsCarryTheirOwnRadioPayloads) {
  const ms::MatchModel m = contested_match();
  std::vector<std::vector<std::byte>> payloads;
  ms::SimulationSnapshot snap;
  std::uint64_t at_snapshot = 0;
  {
    ms::Simulation sim(m);
    ms::ScriptedPlayers players(m, ms::ScriptKind::kChase);
    // on to a cycle boundary at which messages have just been delivered
    for (int c = 0; c < 200 && payloads.empty(); ++c) {
      players.command_all(sim);
      sim.advance_cycle();
      for (std::size_t i = 0; i < m.robots.size(); ++i)
        if (!sim.percept(ms::RobotId{static_cast<std::uint8_t>(i)}).radio.empty()) payloads.push_back({});
    }
    payloads.clear();
    for (std::size_t i = 0; i < m.robots.size(); ++i)
      for (const ms::RadioMessage& msg : sim.percept(ms::RobotId{static_cast<std::uint8_t>(i)}).radio)
        payloads.emplace_back(msg.payload.begin(), msg.payload.end());
    snap = sim.snapshot();
    at_snapshot = sim.hash();
  }  // the simulation whose slots the percepts referred to is gone
  ASSERT_FALSE(payloads.empty());
  ms::Simulation restored(m);
  restored.restore(snap);
  EXPECT_EQ(restored.hash(), at_snapshot);
  std::size_t k = 0;
  for (std::size_t i = 0; i < m.robots.size(); ++i)
    for (const ms::RadioMessage& msg :
         restored.percept(ms::RobotId{static_cast<std::uint8_t>(i)}).radio) {
      ASSERT_LT(k, payloads.size());
      EXPECT_EQ(std::vector<std::byte>(msg.payload.begin(), msg.payload.end()), payloads[k++]);
    }
  EXPECT_EQ(k, payloads.size());
}

TEST(Snapshot, ARobotPlacedDrivingKeepsDriving) {
  const ms::MatchModel m = contested_match();
  ms::Simulation sim(m);
  const ms::RobotId robot{1};
  const ms::Pose2 start{-2.0, 1.0, 0.0};
  sim.place_robot(robot, start, {1.2, 0.0}, 0.5);
  EXPECT_DOUBLE_EQ(sim.state().robots[1].v_setpoint_mps, 1.2);
  ms::Command keep;
  keep.v_mps = 1.2;
  keep.omega_radps = 0.5;
  sim.submit(robot, keep);
  sim.advance_cycle();
  const ms::RobotState& r = sim.state().robots[1];
  // 50 ms at about 1.2 m/s: no start from rest
  EXPECT_GT(r.pose.x - start.x, 0.05);
  EXPECT_NEAR(r.velocity.norm(), 1.2, 0.1);
  EXPECT_NEAR(r.omega_radps, 0.5, 0.1);
}

}  // namespace

namespace {

TEST(Snapshot, ReseededNoiseRunsAnotherWayAndTheSameSeedTheSameWay) {
  const ms::MatchModel m = contested_match();
  ms::Simulation sim(m);
  run(sim, ms::ScriptKind::kContested, 100);
  const ms::SimulationSnapshot snap = sim.snapshot();
  sim.restore(snap);  // restored runs are compared with restored runs (contacts begin again)
  const auto as_before = run(sim, ms::ScriptKind::kContested, 50);
  sim.restore(snap);
  sim.reseed_noise(7);
  const auto reseeded = run(sim, ms::ScriptKind::kContested, 50);
  sim.restore(snap);
  sim.reseed_noise(7);
  const auto again = run(sim, ms::ScriptKind::kContested, 50);
  EXPECT_NE(as_before.back(), reseeded.back());  // other command and sensor noise
  EXPECT_EQ(reseeded, again);                    // the same seed: the same run
  sim.restore(snap);  // a restore brings the snapshot's own streams back
  EXPECT_EQ(run(sim, ms::ScriptKind::kContested, 50), as_before);
}

}  // namespace
