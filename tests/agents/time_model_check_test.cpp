// The check of the time model (the seed's Ch. 7): each robot type's bot
// drives to a resting ball from many start states in-process; the time it
// takes to touch the ball is set against the model's prediction and against
// the distance-over-top-speed baseline. The report goes to the test's output.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

#include "midsize/agents/bot.hpp"
#include "midsize/agents/match.hpp"
#include "midsize/server/in_process.hpp"
#include "midsize/sim/match_loader.hpp"

namespace ag = midsize::agents;
namespace ms = midsize::sim;
namespace v1 = midsize::v1;

namespace {

struct Start {
  double x, y, deg;
};

/// Seconds until the robot touches the ball (10 s at most), to the control cycle.
double measured_time(const std::string& type, const Start& s, ag::RobotMotion& start,
                     ag::MotionLimits& limits, double& ball_radius) {
  const std::string yaml =
      "match: {name: approach, seed: 3, mode: sync, duration_s: 12}\nreferee: {mode: off}\n"
      "perception: {ball_sigma_m: 0.03, ball_sigma_per_m: 0.04}\nteams:\n  - name: A\n    robots:\n"
      "      - {number: 2, type: " +
      type + ", start: [" + std::to_string(s.x) + ", " + std::to_string(s.y) + ", " +
      std::to_string(s.deg) +
      "]}\n"
      "  - name: B\n    robots:\n      - {number: 1, type: sparrow, start: [4.9, -2.9, 180]}\n";
  const ms::LoadResult loaded = ms::load_match_string(yaml);
  EXPECT_TRUE(loaded) << loaded.error().message();
  midsize::server::InProcessMatch match(*loaded);
  auto mine = match.transport(), parked = match.transport();
  EXPECT_FALSE(mine->join({"A", 2, "", "check", ""}));
  EXPECT_FALSE(parked->join({"B", 1, "", "check", ""}));
  const ms::RobotTypeDef& t = loaded->type_of(loaded->robots[0].id);
  ag::Bot bot(mine->welcome(), ag::brain_factory(ag::bot_for_type(t.name, true)));
  limits = bot.roster().me().limits;
  ball_radius = bot.roster().ball_radius_m;
  start = {s.x, s.y, s.deg * std::numbers::pi / 180, 0, 0};
  v1::Percept p;
  while (match.state().time_s < 10.0) {
    // the first contact: the ball starts to move (a touch flag lasts only one physics step)
    const ms::BallState& b = match.state().ball;
    if ((b.touching_robots & 1u) != 0 || std::hypot(b.position.x, b.position.y) > 0.02)
      return match.state().time_s;
    if (mine->next_percept(p, std::chrono::milliseconds(0)) == midsize::client::Received::kEnvelope)
      mine->send(bot.step(p));
    if (parked->next_percept(p, std::chrono::milliseconds(0)) ==
        midsize::client::Received::kEnvelope) {
      v1::Command c;
      c.set_cycle(p.cycle());
      parked->send(c);
    }
  }
  return 10.0;
}

}  // namespace

TEST(TimeModelCheck, TheModelPredictsApproachTimesBetterThanDistanceOverSpeed) {
  const Start starts[] = {{-1.5, 0, 0}, {-3, 0, 0},    {-2, 1.5, -90}, {1.5, 0, 180},
                          {0, -2, 0},   {-1, -1, 135}, {2.5, 1.5, 90}, {-3, -2, 180}};
  for (const std::string type : {"agilo", "sparrow"}) {
    double model_err = 0, naive_err = 0, measured_sum = 0;
    int n = 0;
    for (const Start& s : starts) {
      ag::RobotMotion start;
      ag::MotionLimits limits;
      double r = 0;
      const double measured = measured_time(type, s, start, limits, r);
      const ag::BallMotion ball{0, 0, 0, 0};
      // touching: the ball at the front, not at the handler's reach
      const double model = ag::time_to_ball(limits, start, ball);
      const double naive = ag::naive_time_to_ball(limits, start, ball);
      model_err += std::abs(model - measured);
      naive_err += std::abs(naive - measured);
      measured_sum += measured;
      ++n;
      EXPECT_LT(measured, 10.0) << type << " never reached the ball from " << s.x << ", " << s.y;
    }
    std::printf(
        "time model check, %s, %d starts: measured mean %.2f s, model MAE %.2f s, "
        "distance/top-speed MAE %.2f s\n",
        type.c_str(), n, measured_sum / n, model_err / n, naive_err / n);
    EXPECT_LT(model_err, naive_err) << type;
  }
}
