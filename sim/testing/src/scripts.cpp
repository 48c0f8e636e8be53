#include "midsize/sim/testing/scripts.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>

#include "detail/random.hpp"

namespace midsize::sim {
namespace {

constexpr double kPi = std::numbers::pi;

/// Turn towards a point and drive when roughly facing it: [v, omega].
Command steer_to(const RobotTypeDef& t, Pose2 pose, Vec2 target, double speed_share) {
  const Vec2 d = target - pose.position();
  const double err = normalize_angle(std::atan2(d.y, d.x) - pose.theta);
  Command c;
  c.omega_radps = std::clamp(3.0 * err, -t.max_omega_radps, t.max_omega_radps);
  const double facing = std::cos(err);
  const double dist = d.norm();
  c.v_mps = facing > 0.0 ? std::min(t.max_speed_mps * speed_share, 1.5 * dist) * facing : 0.0;
  return c;
}

/// Packs a robot's own estimate into a radio payload (a stand-in until the
/// shared belief schema exists): the size is what matters to the channel.
void pack_payload(std::vector<std::byte>& buf, const Pose2& pose, std::uint64_t cycle) {
  std::fill(buf.begin(), buf.end(), std::byte{0});
  const double fields[4] = {pose.x, pose.y, pose.theta, static_cast<double>(cycle)};
  std::memcpy(buf.data(), fields, std::min(buf.size(), sizeof fields));
}

}  // namespace

bool parse_script_kind(std::string_view name, ScriptKind& out) {
  if (name == "spread") {
    out = ScriptKind::kSpread;
  } else if (name == "contested") {
    out = ScriptKind::kContested;
  } else if (name == "chase") {
    out = ScriptKind::kChase;
  } else {
    return false;
  }
  return true;
}

struct ScriptedPlayers::Impl {
  const MatchModel& model;
  ScriptKind kind;
  detail::Rng rng;
  std::vector<Vec2> zone_lo, zone_hi;  // spread: each robot's zone
  std::vector<Vec2> waypoint;
  std::vector<Vec2> ball_memory;  // chase: last ball position each robot saw
  std::vector<double> ball_memory_s;
  std::vector<std::byte> payload;
  int radio_every_cycles = 1;
  bool placed = false;  // spread: robots moved into their zones

  Impl(const MatchModel& m, ScriptKind k, std::size_t payload_bytes)
      : model(m), kind(k), rng(m.seed, Stream::kScriptedPlayers), payload(payload_bytes) {
    const std::size_t n = m.robots.size();
    // spread zones: a grid of columns x 2 rows over the field, one cell per robot
    const std::size_t cols = std::max<std::size_t>(1, (n + 1) / 2);
    const double cw = m.field.length_m / static_cast<double>(cols);
    const double ch = m.field.width_m / 2.0;
    for (std::size_t i = 0; i < n; ++i) {
      const double x0 = -m.field.half_length() + cw * static_cast<double>(i % cols);
      const double y0 = -m.field.half_width() + ch * static_cast<double>(i / cols);
      zone_lo.push_back({x0 + 0.5, y0 + 0.5});
      zone_hi.push_back({x0 + cw - 0.5, y0 + ch - 0.5});
    }
    waypoint.assign(n, Vec2{});
    for (std::size_t i = 0; i < n; ++i) waypoint[i] = random_in_zone(i);
    ball_memory.assign(n, Vec2{});
    ball_memory_s.assign(n, -1e9);
    radio_every_cycles = std::max(1, static_cast<int>(std::lround(0.1 / m.rates.control_cycle_s)));
  }

  /// Chase: the one field player of a team that goes for the ball anywhere.
  int striker(TeamId team) const {
    const auto& robots = model.teams[team.value].robots;
    return robots.size() > 1 ? model.robots[robots[1].value].number : -1;
  }

  Vec2 random_in_zone(std::size_t i) {
    return {zone_lo[i].x + rng.uniform() * (zone_hi[i].x - zone_lo[i].x),
            zone_lo[i].y + rng.uniform() * (zone_hi[i].y - zone_lo[i].y)};
  }

  Command spread(std::size_t i, const WorldState& s) {
    const RobotTypeDef& t = model.type_of(RobotId{static_cast<std::uint8_t>(i)});
    const Pose2 pose = s.robots[i].pose;
    if ((waypoint[i] - pose.position()).norm() < 0.3) waypoint[i] = random_in_zone(i);
    return steer_to(t, pose, waypoint[i], 0.9);
  }

  Command contested(std::size_t i, const WorldState& s) {
    const RobotTypeDef& t = model.type_of(RobotId{static_cast<std::uint8_t>(i)});
    const Pose2 pose = s.robots[i].pose;
    Command c = steer_to(t, pose, s.ball.position, 0.8);
    c.kick_speed_mps = ((s.cycle + i) % 40 == 0) ? 0.5 * t.kick_max_speed_mps : 0.0;
    // a gentle pull to the centre keeps the crowd on the pitch
    if (s.ball.position.norm() > 0.5 * model.field.half_width()) {
      c.kick_speed_mps = 0.0;
    }
    return c;
  }

  Command chase(std::size_t i, const Percept& p) {
    const RobotDef& rd = model.robots[i];
    const RobotTypeDef& t = model.type_of(rd.id);
    const Pose2 pose = p.own_pose;
    const double attack = rd.team.value == 0 ? 1.0 : -1.0;  // +x for team 0
    const Vec2 goal{attack * model.field.half_length(), 0.0};
    if (p.ball_seen) {
      ball_memory[i] = p.ball_position;
      ball_memory_s[i] = p.time_s;
    }
    const bool knows_ball = p.time_s - ball_memory_s[i] < 3.0;
    const Vec2 ball = ball_memory[i];
    Command c;
    const bool goalie = model.teams[rd.team.value].robots.front() == rd.id;
    if (goalie) {
      const double y = knows_ball ? std::clamp(ball.y, -0.5 * model.field.goal_width_m,
                                               0.5 * model.field.goal_width_m)
                                  : 0.0;
      const Vec2 home{-attack * (model.field.half_length() - 0.4), y};
      c = steer_to(t, pose, home, 0.6);
      if ((home - pose.position()).norm() < 0.2) {
        c.v_mps = 0.0;
        c.omega_radps = 2.0 * normalize_angle((attack > 0 ? 0.0 : kPi) - pose.theta);
      }
    } else if (!knows_ball) {
      // back to the own area, then look around on the spot
      if ((rd.start.position() - pose.position()).norm() > 0.5) {
        c = steer_to(t, pose, rd.start.position(), 0.5);
      } else {
        c.omega_radps = 0.6 * t.max_omega_radps;
      }
    } else if ((ball - rd.start.position()).norm() > 3.0 && rd.number != striker(rd.team)) {
      // the ball is outside this player's area: go home and face it
      c = steer_to(t, pose, rd.start.position(), 0.7);
      if ((rd.start.position() - pose.position()).norm() < 0.3) {
        const Vec2 d = ball - pose.position();
        c.v_mps = 0.0;
        c.omega_radps = 2.0 * normalize_angle(std::atan2(d.y, d.x) - pose.theta);
      }
    } else {
      // come from behind the ball, as seen from the goal, then push it
      const Vec2 to_goal = goal - ball;
      const Vec2 dir = (1.0 / std::max(1e-6, to_goal.norm())) * to_goal;
      const Vec2 behind = ball - 0.45 * dir;
      const double d_ball = (ball - pose.position()).norm();
      const double align = std::cos(std::atan2(dir.y, dir.x) - pose.theta);
      const Vec2 target = (d_ball < 0.6 && align > 0.8) ? ball : behind;
      c = steer_to(t, pose, target, 1.0);
      if (d_ball < 0.5 && align > 0.85) c.kick_speed_mps = t.kick_max_speed_mps;
    }
    if (t.pan_limit_rad > 0.0 && knows_ball) {
      const Vec2 d = ball - pose.position();
      c.pan_rad = std::clamp(normalize_angle(std::atan2(d.y, d.x) - pose.theta), -t.pan_limit_rad,
                             t.pan_limit_rad);
    }
    return c;
  }
};

ScriptedPlayers::ScriptedPlayers(const MatchModel& model, ScriptKind kind,
                                 std::size_t radio_payload_bytes)
    : impl_(std::make_unique<Impl>(model, kind, radio_payload_bytes)) {}

ScriptedPlayers::~ScriptedPlayers() = default;

void ScriptedPlayers::command_all(Simulation& sim) {
  command_all(sim, {[&](RobotId id, const Command& c) { sim.submit(id, c); },
                    [&](RobotId id, Pose2 pose) { sim.place_robot(id, pose); }});
}

void ScriptedPlayers::command_all(const Simulation& sim, const PlayerOutputs& out) {
  Impl& m = *impl_;
  if (m.kind == ScriptKind::kSpread && !m.placed) {
    // start every robot inside its own zone, so the roaming never crosses paths
    for (std::size_t i = 0; i < m.model.robots.size(); ++i) {
      const Vec2 p = m.random_in_zone(i);
      out.place(RobotId{static_cast<std::uint8_t>(i)},
                {p.x, p.y, normalize_angle(2.0 * kPi * m.rng.uniform())});
    }
    m.placed = true;
  }
  const WorldState& s = sim.state();
  const bool radio_cycle = s.cycle % static_cast<std::uint64_t>(m.radio_every_cycles) == 0;
  for (std::size_t i = 0; i < s.robots.size(); ++i) {
    const RobotId id{static_cast<std::uint8_t>(i)};
    const Percept& p = sim.percept(id);
    Command c;
    switch (m.kind) {
      case ScriptKind::kSpread:
        c = m.spread(i, s);
        break;
      case ScriptKind::kContested:
        c = m.contested(i, s);
        break;
      case ScriptKind::kChase:
        c = m.chase(i, p);
        break;
    }
    if (radio_cycle && !m.payload.empty()) {
      pack_payload(m.payload, p.own_pose, s.cycle);
      c.radio_payload = m.payload;
    }
    out.command(id, c);
  }
}

}  // namespace midsize::sim
