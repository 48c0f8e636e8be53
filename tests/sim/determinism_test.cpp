// The golden hash: a scripted match with a fixed seed must give bit-identical
// world states in every build type. If a change alters the simulation on
// purpose, update kGoldenHash in the same commit and say why.

#include <gtest/gtest.h>

#include <cstdio>

#include "match_fixtures.hpp"
#include "midsize/sim/match_loader.hpp"
#include "midsize/sim/testing/scripts.hpp"
#include "midsize/sim/simulation.hpp"

namespace ms = midsize::sim;

namespace {

// 2026-12-22: the AGILO's rail has gripping rollers (robots/agilo.yaml
// handler.grip_mps2); with the grip at 0 it is the hash before, 0x3de372ad64fe4c86
constexpr std::uint64_t kGoldenHash = 0xda290b906e64c994ULL;

ms::MatchModel default_match(std::uint64_t seed) {
  ms::LoadResult r = ms::load_match_file(ms::default_config_dir() + "/matches/default.yaml");
  EXPECT_TRUE(r) << r.error().message();
  ms::MatchModel m = *r;
  m.seed = seed;
  m.radio.quality = 0.8;  // exercise the loss model too
  return m;
}

std::uint64_t run_scripted(const ms::MatchModel& m, ms::ScriptKind kind, int cycles) {
  ms::Simulation sim(m);
  ms::ScriptedPlayers players(m, kind);
  for (int c = 0; c < cycles; ++c) {
    players.command_all(sim);
    sim.advance_cycle();
  }
  return sim.hash();
}

}  // namespace

TEST(Determinism, ScriptedMatchMatchesTheGoldenHash) {
  const ms::MatchModel m = default_match(2007);
  const std::uint64_t h = run_scripted(m, ms::ScriptKind::kChase, 600);  // 30 s
  char buf[32];
  std::snprintf(buf, sizeof buf, "0x%016llxULL", static_cast<unsigned long long>(h));
  EXPECT_EQ(h, kGoldenHash) << "world hash is " << buf;
}

TEST(Determinism, SameSeedGivesIdenticalRuns) {
  const ms::MatchModel m = default_match(99);
  EXPECT_EQ(run_scripted(m, ms::ScriptKind::kContested, 200),
            run_scripted(m, ms::ScriptKind::kContested, 200));
}

TEST(Determinism, AnotherSeedGivesAnotherRun) {
  EXPECT_NE(run_scripted(default_match(1), ms::ScriptKind::kChase, 100),
            run_scripted(default_match(2), ms::ScriptKind::kChase, 100));
}
