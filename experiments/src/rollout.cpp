#include "detail/rollout.hpp"

#include <cmath>
#include <limits>

#include "detail/lab.hpp"
#include "midsize/agents/bot.hpp"
#include "midsize/agents/match.hpp"
#include "midsize/wire/convert.hpp"

namespace midsize::experiments::detail {

v1::Welcome solo_welcome(const v1::MatchInfo& match, std::uint32_t team, std::uint32_t number) {
  v1::Welcome w;
  w.set_team(team);
  w.set_number(number);
  *w.mutable_match() = match;
  auto* robots = w.mutable_match()->mutable_robots();
  for (int i = robots->size() - 1; i >= 0; --i)
    if (robots->Get(i).team() == team && robots->Get(i).number() != number) robots->DeleteSubrange(i, 1);
  return w;
}

const v1::RefereeState& running_play() {
  static const v1::RefereeState r = [] {
    v1::RefereeState s;
    s.set_state(v1::GAME_STATE_RUNNING);
    s.set_phase(v1::MATCH_PHASE_FIRST_HALF);
    s.set_play(v1::PLAY_STATE_RUNNING);
    return s;
  }();
  return r;
}

double roll_out_approach(sim::Simulation& sim, const sim::MatchModel& model, const v1::Welcome& welcome,
                         sim::RobotId robot, const std::vector<sim::RobotId>& standing,
                         const v1::RefereeState& referee, double timeout_s, bool out_of_play_ends) {
  agents::BotOptions o;
  o.telemetry = false;
  o.radio = false;
  const sim::RobotTypeDef& type = model.type_of(robot);
  const agents::BotKind kind = agents::bot_for_type(type.name, type.handler == sim::BallHandler::kGuideRail);
  agents::Bot solo(welcome, agents::brain_factory(kind), o);
  const double t0 = sim.state().time_s;
  const std::uint64_t kicks = sim.state().counters.kicks;
  v1::Command reply;
  for (;;) {
    const double t = sim.state().time_s - t0;
    if (ball_at_handler(sim, model, robot) || sim.state().counters.kicks != kicks) return t;
    const sim::Vec2 ball = sim.state().ball.position;
    const bool out = std::abs(ball.x) > model.field.half_length() + model.ball.radius_m ||
                     std::abs(ball.y) > model.field.half_width() + model.ball.radius_m;
    if (t >= timeout_s || (out_of_play_ends && out)) return std::numeric_limits<double>::infinity();
    sim::Percept p = sim.percept(robot);
    const sim::WorldState& world = sim.state();
    p.own_pose = world.robots[robot.value].pose;
    p.ball_seen = true;
    p.ball_position = world.ball.position;
    p.observed_time_s = world.time_s;
    v1::Percept wire_percept;  // afresh each cycle: to_wire adds to its lists
    wire::to_wire(p, referee, wire_percept);
    reply = solo.step(wire_percept);
    // in id order, as a match submits them
    for (const sim::RobotId other : standing)
      if (other.value < robot.value) sim.submit(other, sim::Command{});
    sim.submit(robot, wire::from_wire(reply));
    for (const sim::RobotId other : standing)
      if (other.value > robot.value) sim.submit(other, sim::Command{});
    sim.advance_cycle();
  }
}

}  // namespace midsize::experiments::detail
