#include "midsize/sim/command.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "match_fixtures.hpp"
#include "midsize/sim/simulation.hpp"

namespace ms = midsize::sim;
using midsize::test::load_or_fail;
using midsize::test::match_yaml;

namespace {
constexpr ms::RobotId kAgilo{0};
ms::MatchModel agilo_match() {
  return load_or_fail(match_yaml("[{number: 1, type: agilo, start: [-5, 0, 0]}]", "[]",
                                 midsize::test::kExactPerception));
}
}  // namespace

TEST(Command, NonFiniteValuesAreRejectedAndThePreviousCommandStays) {
  const ms::MatchModel m = agilo_match();
  ms::Simulation s(m);
  ms::Command go;
  go.v_mps = 1.0;
  ASSERT_TRUE(s.submit(kAgilo, go).accepted);
  const double inf = std::numeric_limits<double>::infinity();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  struct Case {
    ms::Command c;
    const char* field;
  };
  Case cases[] = {{{nan, 0, 0, 0, {}}, "v_mps"},
                  {{0, inf, 0, 0, {}}, "omega_radps"},
                  {{0, 0, -inf, 0, {}}, "kick_speed_mps"},
                  {{0, 0, 0, nan, {}}, "pan_rad"}};
  for (const Case& k : cases) {
    const ms::CommandResult r = s.submit(kAgilo, k.c);
    EXPECT_FALSE(r.accepted) << k.field;
    EXPECT_NE(r.reason.find(k.field), std::string_view::npos) << r.reason;
  }
  EXPECT_EQ(s.state().counters.commands_rejected, 4u);
  midsize::test::drive_for(s, kAgilo, ms::Command{nan, 0, 0, 0, {}}, 2.0);
  EXPECT_EQ(s.state().robots[0].command.v_mps, 1.0);
  EXPECT_GT(s.state().robots[0].pose.x, -4.0) << "still driving on the last good command";
  EXPECT_TRUE(std::isfinite(s.state().robots[0].pose.x));
}

TEST(Command, OutOfRangeValuesAreClampedToTheTypeAndCounted) {
  const ms::MatchModel m = agilo_match();
  const ms::RobotTypeDef& t = m.type_of(kAgilo);
  ms::Simulation s(m);
  ms::Command c{10.0, -20.0, 50.0, 1.0, {}};
  const ms::CommandResult r = s.submit(kAgilo, c);
  EXPECT_TRUE(r.accepted);
  EXPECT_TRUE(r.clamped);
  const ms::Command& applied = s.state().robots[0].command;
  EXPECT_EQ(applied.v_mps, t.max_speed_mps);
  EXPECT_EQ(applied.omega_radps, -t.max_omega_radps);
  EXPECT_EQ(applied.kick_speed_mps, t.kick_max_speed_mps);
  EXPECT_EQ(applied.pan_rad, 0.0) << "the AGILO camera cannot pan";
  EXPECT_EQ(s.state().counters.commands_clamped, 1u);
  ms::Command back{-10.0, 0, 0, 0, {}};
  s.submit(kAgilo, back);
  EXPECT_EQ(s.state().robots[0].command.v_mps, -t.max_reverse_speed_mps);
  EXPECT_EQ(s.state().counters.commands_clamped, 2u);
  const ms::CommandResult ok = s.submit(kAgilo, ms::Command{0.5, 0.1, 0, 0, {}});
  EXPECT_FALSE(ok.clamped);
  EXPECT_TRUE(ok.reason.empty());
}
