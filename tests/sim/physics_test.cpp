#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "match_fixtures.hpp"
#include "midsize/sim/simulation.hpp"

namespace ms = midsize::sim;
using midsize::test::drive_for;
using midsize::test::load_or_fail;
using midsize::test::match_yaml;

namespace {

constexpr ms::RobotId kFirst{0};

/// One robot of `type` at (x, y, heading 0); an opponent parked in a far corner.
ms::MatchModel one_robot(const std::string& type, double x = 0.0, double y = 0.0) {
  return load_or_fail(match_yaml("[{number: 1, type: " + type + ", start: [" + std::to_string(x) +
                                     ", " + std::to_string(y) + ", 0]}]",
                                 "[{number: 1, type: agilo, start: [8.5, 5.5, 180]}]",
                                 midsize::test::kExactPerception));
}

/// Ball resting against the kicker plate of robot 0.
void ball_on_plate(ms::Simulation& s) {
  const ms::RobotState& r = s.state().robots[0];
  const ms::RobotTypeDef& t = s.model().type_of(kFirst);
  const ms::Vec2 h = ms::heading_vector(r.pose.theta);
  s.place_ball(r.pose.position() + (0.5 * t.length_m + s.model().ball.radius_m + 0.002) * h);
}

double ball_ahead_of_plate(const ms::Simulation& s) {
  const ms::RobotState& r = s.state().robots[0];
  const ms::RobotTypeDef& t = s.model().type_of(kFirst);
  return (s.state().ball.position - r.pose.position()).dot(ms::heading_vector(r.pose.theta)) -
         0.5 * t.length_m;
}

double ball_distance_from_robot(const ms::Simulation& s) {
  return (s.state().ball.position - s.state().robots[0].pose.position()).norm();
}

}  // namespace

TEST(Physics, RollingBallStopsWithinTheDistanceItsRollingResistanceImplies) {
  const ms::MatchModel m = one_robot("agilo", -8.0, -5.0);
  ms::Simulation s(m);
  const double v0 = 2.0;
  s.place_ball({-4.0, 2.0}, {v0, 0.0});
  const double decel = m.ball.rolling_resistance * 9.81;
  const double expected = v0 * v0 / (2.0 * decel);
  const double stop_time = v0 / decel;
  drive_for(s, kFirst, {}, stop_time + 1.0);
  EXPECT_EQ(s.state().ball.velocity.x, 0.0);  // a real stop, not an asymptote
  EXPECT_EQ(s.state().ball.velocity.y, 0.0);
  const double travelled = s.state().ball.position.x + 4.0;
  EXPECT_NEAR(travelled, expected, 0.02 * expected);
  // and it stays stopped
  const ms::Vec2 rest = s.state().ball.position;
  drive_for(s, kFirst, {}, 2.0);
  EXPECT_EQ(s.state().ball.position, rest);
}

class DriveLimits : public ::testing::TestWithParam<const char*> {};

TEST_P(DriveLimits, RobotRespectsItsSpeedAndAccelerationLimits) {
  const ms::MatchModel m = one_robot(GetParam(), -6.0, 3.0);  // clear of the ball
  const ms::RobotTypeDef& t = m.type_of(kFirst);
  ms::Simulation s(m);
  ms::Command c;
  c.v_mps = 100.0;  // far beyond the type: clamped
  const double dt = m.rates.physics_step_s;
  double prev_v = 0.0, max_v = 0.0, max_dv = 0.0;
  for (int k = 0; k < 400; ++k) {  // 4 s
    if (k % m.rates.steps_per_cycle() == 0) s.submit(kFirst, c);
    s.step();
    const double v = s.state().robots[0].velocity.norm();
    max_v = std::max(max_v, v);
    max_dv = std::max(max_dv, v - prev_v);
    prev_v = v;
  }
  EXPECT_LE(max_v, t.max_speed_mps + 1e-4);
  EXPECT_GT(max_v, 0.95 * t.max_speed_mps);
  EXPECT_LE(max_dv, t.max_accel_mps2 * dt * 1.001 + 1e-6);
  // turning: rate and angular acceleration
  ms::Command turn;
  turn.omega_radps = 50.0;
  double prev_w = s.state().robots[0].omega_radps, max_w = 0.0, max_dw = 0.0;
  for (int k = 0; k < 300; ++k) {
    if (k % m.rates.steps_per_cycle() == 0) s.submit(kFirst, turn);
    s.step();
    const double w = s.state().robots[0].omega_radps;
    max_w = std::max(max_w, std::abs(w));
    max_dw = std::max(max_dw, std::abs(w - prev_w));
    prev_w = w;
  }
  EXPECT_LE(max_w, t.max_omega_radps + 1e-4);
  EXPECT_GT(max_w, 0.95 * t.max_omega_radps);
  EXPECT_LE(max_dw, t.max_alpha_radps2 * dt * 1.001 + 1e-5);
}

TEST(Physics, TheTwoTypesReallyMoveDifferently) {
  auto distance_in_one_second = [](const char* type) {
    const ms::MatchModel m = one_robot(type, -6.0, 3.0);
    ms::Simulation s(m);
    ms::Command c;
    c.v_mps = 3.0;
    drive_for(s, kFirst, c, 1.0);
    return s.state().robots[0].pose.x + 6.0;
  };
  const double agilo = distance_in_one_second("agilo");
  const double sparrow = distance_in_one_second("sparrow");
  EXPECT_GT(sparrow, agilo * 1.3) << "agilo " << agilo << " m, sparrow " << sparrow << " m";
}

INSTANTIATE_TEST_SUITE_P(BothTypes, DriveLimits, ::testing::Values("agilo", "sparrow"));

class Kicker : public ::testing::TestWithParam<const char*> {};

TEST_P(Kicker, FullKickGivesTheTypesBallSpeed) {
  const ms::MatchModel m = one_robot(GetParam(), -4.0, 0.0);
  const ms::RobotTypeDef& t = m.type_of(kFirst);
  ms::Simulation s(m);
  ball_on_plate(s);
  ms::Command c;
  c.kick_speed_mps = 99.0;  // clamped to the type's maximum
  s.submit(kFirst, c);
  s.step();
  s.step();
  EXPECT_EQ(s.state().counters.kicks, 1u);
  EXPECT_NEAR(s.state().ball.velocity.norm(), t.kick_max_speed_mps, 0.02 * t.kick_max_speed_mps);
  EXPECT_GT(s.state().ball.velocity.x, 0.0);
}

TEST_P(Kicker, KickerOnlyFiresWithTheBallInReach) {
  const ms::MatchModel m = one_robot(GetParam(), -4.0, 0.0);
  ms::Simulation s(m);
  s.place_ball({-2.0, 0.0});
  ms::Command c;
  c.kick_speed_mps = 3.0;
  drive_for(s, kFirst, c, 0.5);
  EXPECT_EQ(s.state().counters.kicks, 0u);
  EXPECT_EQ(s.state().ball.velocity.norm(), 0.0);
}

// The referee judges touches: a kick is one even when the ball lay within
// the kicker's reach, a few centimetres off the plate, with no contact.
TEST_P(Kicker, AKickFromReachWithoutContactIsATouch) {
  const ms::MatchModel m = one_robot(GetParam(), -4.0, 0.0);
  const ms::RobotTypeDef& t = m.type_of(kFirst);
  ms::Simulation s(m);
  const ms::RobotState& r = s.state().robots[0];
  s.place_ball(r.pose.position() + (0.5 * t.length_m + m.ball.radius_m + 0.5 * t.kick_reach_m) *
                                       ms::heading_vector(r.pose.theta));
  s.step();
  ASSERT_EQ(s.state().ball.touching_robots, 0u);
  ASSERT_NE(s.state().ball.last_touch_robot, ms::RobotId{0});
  ms::Command c;
  c.kick_speed_mps = 2.0;
  s.submit(kFirst, c);
  s.step();
  EXPECT_EQ(s.state().counters.kicks, 1u);
  EXPECT_EQ(s.state().ball.touching_robots & 1u, 1u);
  EXPECT_EQ(s.state().ball.last_touch_robot, ms::RobotId{0});
}

INSTANTIATE_TEST_SUITE_P(BothTypes, Kicker, ::testing::Values("agilo", "sparrow"));

// The AGILO's rollers (handler.grip_mps2) keep a seated ball in a turn the
// passive rail cannot hold it in, and never push a ball that lies ahead.
TEST(Physics, TheRollersKeepTheBallInATurnWhereAPassiveRailLosesIt) {
  for (const double grip : {2.5, 0.0}) {
    SCOPED_TRACE(grip);
    ms::MatchModel m = one_robot("agilo", -3.0, 0.0);
    m.robot_types[static_cast<std::size_t>(m.robots[0].type_index)].handler_grip_mps2 = grip;
    ms::Simulation s(m);
    ball_on_plate(s);
    ms::Command c;
    c.v_mps = 0.4;
    c.omega_radps = 0.9;  // sideways 0.36 + 0.27 m/s²: a quarter of the grip, twice what the rail holds
    double farthest = 0;
    for (int k = 0; k < 60; ++k) {  // 3 s, most of a half turn
      drive_for(s, kFirst, c, 0.05);
      farthest = std::max(farthest, ball_distance_from_robot(s));
    }
    if (grip > 0) {
      EXPECT_LT(farthest, 0.5 * m.type_of(kFirst).length_m + m.ball.radius_m + 0.06) << "the rollers keep it seated";
    } else {
      EXPECT_GT(farthest, 0.6) << "the passive rail loses it";
    }
  }
}

TEST(Physics, TheRollersNeverPushABallLyingAhead) {
  const ms::MatchModel m = one_robot("agilo", -3.0, 0.0);
  ASSERT_GT(m.type_of(kFirst).handler_grip_mps2, 0.0);
  ms::Simulation s(m);
  const ms::RobotState& r = s.state().robots[0];
  const ms::RobotTypeDef& t = m.type_of(kFirst);
  s.place_ball(r.pose.position() + (0.5 * t.length_m + m.ball.radius_m + 0.04) * ms::heading_vector(r.pose.theta));
  const double before = ball_ahead_of_plate(s);
  drive_for(s, kFirst, ms::Command{}, 1.0);
  EXPECT_LE(ball_ahead_of_plate(s), before + 1e-9) << "pulled in, if anything";
  EXPECT_GE(ball_ahead_of_plate(s), m.ball.radius_m - 0.005) << "onto the plate, not through it";
}

TEST(Physics, HardestKickDoesNotTunnelThroughAPost) {
  const ms::MatchModel m = one_robot("sparrow", -8.0, -5.0);
  ms::Simulation s(m);
  const double post_y = 0.5 * m.field.goal_width_m + 0.5 * m.field.post_size_m;
  const double post_x = m.field.half_length() - 0.5 * m.field.line_width_m;
  const double speed = 2.0 * m.type_of(kFirst).kick_max_speed_mps;  // twice the hardest kick
  s.place_ball({post_x - 1.0, post_y}, {speed, 0.0});
  for (int k = 0; k < 100; ++k) {
    s.step();
    ASSERT_LT(s.state().ball.position.x, post_x) << "ball passed through the post at step " << k;
  }
  EXPECT_LT(s.state().ball.velocity.x, 0.0);  // it bounced back
}

TEST(Physics, HardestKickDoesNotTunnelThroughARobot) {
  const ms::MatchModel m = one_robot("agilo", 2.0, 0.0);
  ms::Simulation s(m);
  const double speed = 2.0 * 5.5;
  s.place_ball({0.0, 0.0}, {speed, 0.0});
  for (int k = 0; k < 100; ++k) {
    s.step();
    ASSERT_LT(s.state().ball.position.x, s.state().robots[0].pose.x)
        << "ball passed through the robot at step " << k;
  }
}

TEST(Physics, BarrierKeepsTheBallInTheArena) {
  const ms::MatchModel m = one_robot("agilo", -8.0, -5.0);
  ms::Simulation s(m);
  s.place_ball({0.0, 0.0}, {3.0, 9.0});
  for (int k = 0; k < 1000; ++k) {
    s.step();
    ASSERT_LT(std::abs(s.state().ball.position.y), m.field.half_width() + m.field.boundary_m);
    ASSERT_LT(std::abs(s.state().ball.position.x), m.field.half_length() + m.field.boundary_m);
  }
}

class BallHandling : public ::testing::TestWithParam<const char*> {};

TEST_P(BallHandling, HandlerKeepsTheBallWhileDrivingForward) {
  const ms::MatchModel m = one_robot(GetParam(), -6.0, 0.0);
  ms::Simulation s(m);
  ball_on_plate(s);
  ms::Command c;
  c.v_mps = 1.0;
  for (int k = 0; k < 80; ++k) {  // 4 s, 4 m
    s.submit(kFirst, c);
    s.advance_cycle();
    ASSERT_LT(ball_ahead_of_plate(s), m.ball.radius_m + 0.08) << "lost the ball at cycle " << k;
  }
  EXPECT_GT(s.state().robots[0].pose.x, -3.0);
}

TEST_P(BallHandling, HandlerLosesTheBallWhenTurningHard) {
  const ms::MatchModel m = one_robot(GetParam(), -6.0, 0.0);
  const ms::RobotTypeDef& t = m.type_of(kFirst);
  ms::Simulation s(m);
  ball_on_plate(s);
  ms::Command c;
  c.v_mps = 1.0;
  drive_for(s, kFirst, c, 1.5);
  ASSERT_LT(ball_ahead_of_plate(s), m.ball.radius_m + 0.08);
  c.omega_radps = t.max_omega_radps;
  drive_for(s, kFirst, c, 1.5);
  EXPECT_GT(ball_distance_from_robot(s), 0.5 * t.length_m + m.ball.radius_m + 0.3);
}

INSTANTIATE_TEST_SUITE_P(BothTypes, BallHandling, ::testing::Values("agilo", "sparrow"));

TEST(Physics, RobotsCollideWithEachOther) {
  const ms::MatchModel m = load_or_fail(match_yaml(
      "[{number: 1, type: agilo, start: [-1, 0, 0]}]",
      "[{number: 1, type: sparrow, start: [1, 0, 180]}]", midsize::test::kExactPerception));
  ms::Simulation s(m);
  ms::Command c;
  c.v_mps = 1.0;
  for (int k = 0; k < 60; ++k) {
    s.submit(ms::RobotId{0}, c);
    s.submit(ms::RobotId{1}, c);
    s.advance_cycle();
  }
  const double gap = s.state().robots[1].pose.x - s.state().robots[0].pose.x;
  EXPECT_GT(gap, 0.3);  // they stand nose to nose, not inside each other
  EXPECT_GT(s.state().counters.steps_with_contact, 0u);
}
