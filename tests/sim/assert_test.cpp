// MIDSIZE_ASSERT stays on in every build type, the sanitizer build (which
// defines NDEBUG) included: a broken invariant stops the program and says where.
#include "midsize/sim/assert.hpp"

#include <gtest/gtest.h>

#include "midsize/sim/match_loader.hpp"
#include "midsize/sim/simulation.hpp"

namespace ms = midsize::sim;

TEST(ProjectAssert, ABrokenInvariantStopsTheProgramWithTheCondition) {
  const int robots = 3;
  EXPECT_DEATH(MIDSIZE_ASSERT(robots < 2), "midsize invariant broken: robots < 2");
}

TEST(ProjectAssert, ACommandForARobotOutsideTheMatchIsCaughtInEveryBuild) {
  ms::LoadResult r = ms::load_match_file(ms::default_config_dir() + "/matches/default.yaml");
  ASSERT_TRUE(r) << r.error().message();
  ms::Simulation sim(*r);
  EXPECT_DEATH(sim.submit(ms::RobotId{200}, ms::Command{}), "robot.value < model_.robots.size");
}
