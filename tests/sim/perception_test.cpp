#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <vector>

#include "match_fixtures.hpp"
#include "midsize/sim/percept.hpp"
#include "midsize/sim/simulation.hpp"

namespace ms = midsize::sim;
using midsize::test::load_or_fail;
using midsize::test::match_yaml;

namespace {

constexpr ms::RobotId kObserver{0};

/// An AGILO at the origin facing +x, exact perception plus `extra` perception keys.
ms::MatchModel observer_match(const std::string& team0_more = "", const std::string& team1 = "[]",
                              const std::string& perception = "") {
  std::string p = midsize::test::kExactPerception;
  if (!perception.empty()) p = "perception: {" + perception + "}\n";
  return load_or_fail(
      match_yaml("[{number: 1, type: agilo, start: [0, 0, 0]}" + team0_more + "]", team1, p));
}

bool sees_ball_at(ms::Simulation& s, ms::Vec2 ball) {
  s.place_ball(ball);
  s.advance_cycle();
  return s.percept(kObserver).ball_seen;
}

/// The x error of every reported ball lying `distance_m` ahead of the observer.
std::vector<double> ball_error_x(const std::string& perception, int cycles,
                                 double distance_m = 2.0) {
  const ms::MatchModel m = observer_match("", "[]", perception);
  ms::Simulation s(m);
  s.place_ball({distance_m, 0.0});
  std::vector<double> err;
  for (int k = 0; k < cycles; ++k) {
    s.advance_cycle();
    const ms::Percept& p = s.percept(kObserver);
    if (p.ball_seen) err.push_back(p.ball_position.x - distance_m);
  }
  return err;
}

double mean(const std::vector<double>& v) {
  return std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

double stddev(const std::vector<double>& v) {
  const double mu = mean(v);
  double s = 0.0;
  for (double x : v) s += (x - mu) * (x - mu);
  return std::sqrt(s / static_cast<double>(v.size() - 1));
}

double autocorrelation(const std::vector<double>& v, std::size_t lag) {
  const double mu = mean(v);
  double num = 0.0, den = 0.0;
  for (std::size_t k = 0; k < v.size(); ++k) {
    den += (v[k] - mu) * (v[k] - mu);
    if (k + lag < v.size()) num += (v[k] - mu) * (v[k + lag] - mu);
  }
  return num / den;
}

}  // namespace

TEST(Perception, NothingOutsideTheFieldOfViewIsSeen) {
  const ms::MatchModel m = observer_match();
  ms::Simulation s(m);
  EXPECT_TRUE(sees_ball_at(s, {2.0, 0.0}));
  EXPECT_TRUE(sees_ball_at(s, {2.0, 1.9}));    // 43.5 deg: inside the 90 deg lens
  EXPECT_FALSE(sees_ball_at(s, {2.0, 2.1}));   // 46.4 deg: outside
  EXPECT_FALSE(sees_ball_at(s, {-2.0, 0.0}));  // behind
  EXPECT_FALSE(sees_ball_at(s, {6.5, 0.0}));   // beyond the 6 m range
}

TEST(Perception, BlindAndOmnidirectionalCamerasAreTheLimits) {
  {
    const ms::MatchModel m = observer_match("", "[]", "fov_deg: 0, false_negative_rate: 0");
    ms::Simulation s(m);
    EXPECT_FALSE(sees_ball_at(s, {2.0, 0.0}));
  }
  {
    const ms::MatchModel m = observer_match("", "[]", "fov_deg: 360, false_negative_rate: 0");
    ms::Simulation s(m);
    EXPECT_TRUE(sees_ball_at(s, {-2.0, 0.0}));
    EXPECT_TRUE(sees_ball_at(s, {0.0, -3.0}));
  }
}

TEST(Perception, ARobotHidesTheBallAndOtherRobotsBehindIt) {
  const ms::MatchModel m = observer_match(", {number: 2, type: agilo, start: [4, 0, 0]}",
                                          "[{number: 1, type: sparrow, start: [2, 0, 180]}]");
  ms::Simulation s(m);
  EXPECT_FALSE(sees_ball_at(s, {3.0, 0.0}));  // behind the opponent at x = 2
  EXPECT_TRUE(sees_ball_at(s, {3.0, 1.0}));   // beside it
  const ms::Percept& p = s.percept(kObserver);
  EXPECT_TRUE(p.teammates.empty()) << "teammate at x = 4 is behind the opponent";
  ASSERT_EQ(p.opponents.size(), 1u);
  EXPECT_EQ(p.opponents[0].number, 0);  // opponents are not identified
}

TEST(Perception, TeammatesAreReportedWithTheirNumbers) {
  const ms::MatchModel m = observer_match(", {number: 7, type: sparrow, start: [3, 1, 0]}");
  ms::Simulation s(m);
  s.place_ball({-3.0, -3.0});  // off the observer's spot
  s.advance_cycle();
  const ms::Percept& p = s.percept(kObserver);
  ASSERT_EQ(p.teammates.size(), 1u);
  EXPECT_EQ(p.teammates[0].number, 7);
  EXPECT_DOUBLE_EQ(p.teammates[0].position.x, s.state().robots[1].pose.x);
}

TEST(Perception, BallErrorHasTheConfiguredSigmaAndCorrelationTime) {
  // 1500 s of percepts at 20 Hz: about 750 correlation times
  const std::vector<double> err = ball_error_x(
      "fov_deg: 360, false_negative_rate: 0, ball_sigma_m: 0.22, correlation_time_s: 1.0", 30000);
  ASSERT_EQ(err.size(), 30000u);
  EXPECT_NEAR(stddev(err), 0.22, 0.022);
  EXPECT_NEAR(mean(err), 0.0, 0.03);
  EXPECT_NEAR(autocorrelation(err, 20), std::exp(-1.0), 0.07);  // lag 1 s
  EXPECT_NEAR(autocorrelation(err, 1), std::exp(-0.05), 0.02);  // lag one cycle
  EXPECT_NEAR(autocorrelation(err, 60), std::exp(-3.0), 0.07);  // lag 3 s
}

TEST(Perception, BallErrorGrowsWithTheDistanceWhenConfigured) {
  const std::string growing =
      "fov_deg: 360, false_negative_rate: 0, ball_sigma_m: 0.03, ball_sigma_per_m: 0.04";
  for (const double d : {0.5, 1.5, 4.5}) {
    const std::vector<double> err = ball_error_x(growing, 20000, d);
    ASSERT_EQ(err.size(), 20000u);
    EXPECT_NEAR(stddev(err), 0.03 + 0.04 * d, 0.1 * (0.03 + 0.04 * d)) << d;
    EXPECT_NEAR(autocorrelation(err, 20), std::exp(-1.0), 0.08) << d;  // still τ = 1 s
  }
}

TEST(Perception, OwnPositionErrorHasTheConfiguredSigma) {
  const ms::MatchModel m =
      observer_match("", "[]", "own_position_sigma_m: 0.09, correlation_time_s: 0.5");
  ms::Simulation s(m);
  s.place_ball({-3.0, -3.0});
  std::vector<double> ex, ey;
  for (int k = 0; k < 20000; ++k) {
    s.advance_cycle();
    ex.push_back(s.percept(kObserver).own_pose.x - s.state().robots[0].pose.x);
    ey.push_back(s.percept(kObserver).own_pose.y - s.state().robots[0].pose.y);
  }
  EXPECT_NEAR(stddev(ex), 0.09, 0.009);
  EXPECT_NEAR(stddev(ey), 0.09, 0.009);
  EXPECT_NEAR(autocorrelation(ex, 10), std::exp(-1.0), 0.07);
}

TEST(Perception, FalseNegativesMissTheConfiguredShare) {
  const std::vector<double> err = ball_error_x("fov_deg: 360, false_negative_rate: 0.3", 10000);
  EXPECT_NEAR(static_cast<double>(err.size()) / 10000.0, 0.7, 0.02);
}

TEST(Perception, SensingDelayIsHonoured) {
  const ms::MatchModel m =
      observer_match("", "[]", "own_position_sigma_m: 0, own_heading_sigma_rad: 0, delay_s: 0.2");
  ms::Simulation s(m);
  s.place_ball({-3.0, -3.0});
  std::vector<ms::Pose2> truth;  // true pose at each cycle boundary
  ms::Command c;
  c.v_mps = 1.0;
  c.omega_radps = 0.5;
  for (int k = 0; k < 40; ++k) {
    truth.push_back(s.state().robots[0].pose);
    s.submit(kObserver, c);
    s.advance_cycle();
    const ms::Percept& p = s.percept(kObserver);
    if (k >= 3) {  // from 0.2 s on; before that the percept shows the start
      EXPECT_NEAR(p.time_s - p.observed_time_s, 0.2, 1e-9);
      const ms::Pose2 then = truth[static_cast<std::size_t>(k + 1 - 4)];  // 4 cycles = 0.2 s ago
      EXPECT_EQ(p.own_pose.x, then.x) << "cycle " << k;
      EXPECT_EQ(p.own_pose.y, then.y) << "cycle " << k;
    }
  }
}

TEST(Perception, SparrowRangeSensorsSeeANearbyRobot) {
  const ms::MatchModel m = load_or_fail(match_yaml(
      "[{number: 1, type: sparrow, start: [-3, 2, 0]}]",
      "[{number: 1, type: agilo, start: [-2.45, 2, 0]}]", midsize::test::kExactPerception));
  ms::Simulation s(m);
  s.advance_cycle();
  const ms::Percept& p = s.percept(kObserver);
  ASSERT_EQ(p.range_count, 6);
  // the rays at +-18 deg meet the agilo's disc (r 0.19 m, 0.55 m ahead) 0.24 m past the body edge
  EXPECT_NEAR(p.ranges_m[2], 0.238, 0.04);
  EXPECT_NEAR(p.ranges_m[3], 0.238, 0.04);
  EXPECT_DOUBLE_EQ(p.ranges_m[0], 0.8);  // sideways: nothing within range
}

TEST(Perception, SparrowPanUnitTurnsTheViewAtItsPanSpeed) {
  const ms::MatchModel m = load_or_fail(match_yaml(
      "[{number: 1, type: sparrow, start: [0, -2, 0]}]", "[]", midsize::test::kExactPerception));
  ms::Simulation s(m);
  s.place_ball({0.0, 0.0});  // 2 m to the left  // 90 deg to the left: outside the 60 deg lens
  s.advance_cycle();
  EXPECT_FALSE(s.percept(kObserver).ball_seen);
  ms::Command c;
  c.pan_rad = 1.5707963;
  s.submit(kObserver, c);
  s.advance_cycle();  // 50 ms at 180 deg/s: 9 deg so far
  EXPECT_NEAR(s.percept(kObserver).camera_pan_rad, 0.05 * 3.14159265, 1e-6);
  midsize::test::drive_for(s, kObserver, c, 0.6);
  EXPECT_NEAR(s.percept(kObserver).camera_pan_rad, 1.5707963, 1e-6);
  EXPECT_TRUE(s.percept(kObserver).ball_seen);
}
