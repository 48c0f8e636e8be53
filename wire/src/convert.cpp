#include "midsize/wire/convert.hpp"

namespace midsize::wire {
namespace {

void set(v1::Vec2* out, sim::Vec2 v) {
  out->set_x(v.x);
  out->set_y(v.y);
}

void set(v1::Pose2* out, sim::Pose2 p) {
  out->set_x(p.x);
  out->set_y(p.y);
  out->set_theta(p.theta);
}

}  // namespace

v1::MatchInfo match_info(const sim::MatchModel& m, sim::MatchMode mode) {
  v1::MatchInfo info;
  info.set_name(m.name);
  info.set_mode(mode == sim::MatchMode::kSync ? v1::MATCH_MODE_SYNC : v1::MATCH_MODE_REALTIME);
  info.set_cycle_s(m.rates.control_cycle_s);
  info.set_physics_step_s(m.rates.physics_step_s);
  info.set_ball_radius_m(m.ball.radius_m);
  const sim::FieldDef& f = m.field;
  v1::FieldGeometry* g = info.mutable_field();
  g->set_preset(f.preset);
  g->set_length_m(f.length_m);
  g->set_width_m(f.width_m);
  g->set_line_width_m(f.line_width_m);
  g->set_centre_circle_radius_m(f.centre_circle_radius_m);
  g->set_goal_width_m(f.goal_width_m);
  g->set_goal_depth_m(f.goal_depth_m);
  g->set_post_size_m(f.post_size_m);
  g->set_goal_area_depth_m(f.goal_area_depth_m);
  g->set_goal_area_width_m(f.goal_area_width_m);
  g->set_penalty_area_depth_m(f.penalty_area_depth_m);
  g->set_penalty_area_width_m(f.penalty_area_width_m);
  g->set_penalty_mark_distance_m(f.penalty_mark_distance_m);
  g->set_corner_arc_radius_m(f.corner_arc_radius_m);
  g->set_boundary_m(f.boundary_m);
  for (const sim::TeamDef& t : m.teams) {
    v1::TeamInfo* ti = info.add_teams();
    ti->set_name(t.name);
    ti->set_color(t.color == sim::TeamColor::kCyan ? v1::TEAM_COLOR_CYAN : v1::TEAM_COLOR_MAGENTA);
    ti->set_goalie(t.goalie == sim::GoalieRule::kNone ? v1::GOALIE_RULE_NONE : v1::GOALIE_RULE_LOWEST_NUMBER);
  }
  for (const sim::RobotDef& r : m.robots) {
    v1::RobotInfo* ri = info.add_robots();
    ri->set_team(r.team.value);
    ri->set_number(static_cast<std::uint32_t>(r.number));
    ri->set_type(m.type_of(r.id).name);
    set(ri->mutable_start(), r.start);
    ri->set_fov_deg(r.perception.fov_deg);
    ri->set_range_m(r.perception.range_m);
  }
  for (const sim::RobotTypeDef& t : m.robot_types) {
    v1::RobotTypeParams* p = info.add_robot_types();
    p->set_name(t.name);
    p->set_length_m(t.length_m);
    p->set_width_m(t.width_m);
    p->set_mass_kg(t.mass_kg);
    p->set_handler(t.handler == sim::BallHandler::kGuideRail ? v1::BALL_HANDLER_GUIDE_RAIL
                                                             : v1::BALL_HANDLER_FRONT_POCKET);
    p->set_max_speed_mps(t.max_speed_mps);
    p->set_max_reverse_speed_mps(t.max_reverse_speed_mps);
    p->set_max_accel_mps2(t.max_accel_mps2);
    p->set_max_decel_mps2(t.max_decel_mps2);
    p->set_max_omega_radps(t.max_omega_radps);
    p->set_max_alpha_radps2(t.max_alpha_radps2);
    p->set_response_lag_s(t.response_lag_s);
    p->set_kick_max_speed_mps(t.kick_max_speed_mps);
    p->set_fov_deg(t.perception.fov_deg);
    p->set_range_m(t.perception.range_m);
    p->set_pan_limit_rad(t.pan_limit_rad);
    p->set_pan_speed_radps(t.pan_speed_radps);
    p->set_range_ray_count(static_cast<std::uint32_t>(t.range_sensors.ray_count));
    p->set_handler_grip_mps2(t.handler_grip_mps2);
  }
  return info;
}

std::optional<sim::RobotId> find_robot(const sim::MatchModel& model, std::uint32_t team,
                                       std::uint32_t number) {
  if (team > 1) return std::nullopt;
  for (sim::RobotId id : model.teams[team].robots) {
    if (model.robots[id.value].number == static_cast<int>(number)) return id;
  }
  return std::nullopt;
}

AgentClaim resolve_agent(const sim::MatchModel& model, const std::string (&team_tokens)[2],
                         const std::string& team, std::uint32_t number, const std::string& token,
                         const std::string& robot_type) {
  AgentClaim c;
  for (std::uint8_t t = 0; t < 2; ++t) {
    if (model.teams[t].name == team) c.team = sim::TeamId{t};
  }
  if (!c.team) {
    c.refusal = v1::ERROR_CODE_UNKNOWN_ROBOT;
    c.message = "no team named '" + team + "' (teams: '" + model.teams[0].name + "', '" +
                model.teams[1].name + "')";
    return c;
  }
  if (!team_tokens[c.team->value].empty() && token != team_tokens[c.team->value]) {
    c.refusal = v1::ERROR_CODE_BAD_TOKEN;
    c.message = "wrong token for team '" + team + "'";
    return c;
  }
  const std::optional<sim::RobotId> robot = find_robot(model, c.team->value, number);
  if (!robot) {
    c.refusal = v1::ERROR_CODE_UNKNOWN_ROBOT;
    c.message = "team '" + team + "' has no player " + std::to_string(number);
    return c;
  }
  const std::string& type = model.type_of(*robot).name;
  if (!robot_type.empty() && robot_type != type) {
    c.refusal = v1::ERROR_CODE_TYPE_MISMATCH;
    c.message = "player " + std::to_string(number) + " of '" + team + "' is a '" + type +
                "' in the match file, not a '" + robot_type + "'";
    return c;
  }
  c.robot = robot;
  return c;
}

sim::Command from_wire(const v1::Command& c) {
  sim::Command cmd;
  cmd.v_mps = c.v_mps();
  cmd.omega_radps = c.omega_radps();
  cmd.kick_speed_mps = c.kick_speed_mps();
  cmd.pan_rad = c.pan_rad();
  cmd.radio_payload = std::span<const std::byte>(
      reinterpret_cast<const std::byte*>(c.radio_payload().data()), c.radio_payload().size());
  return cmd;
}

void to_wire(const sim::Command& c, v1::Command& out) {
  out.set_v_mps(c.v_mps);
  out.set_omega_radps(c.omega_radps);
  out.set_kick_speed_mps(c.kick_speed_mps);
  out.set_pan_rad(c.pan_rad);
  out.set_radio_payload(reinterpret_cast<const char*>(c.radio_payload.data()),
                        c.radio_payload.size());
}

void to_input(const sim::MatchModel& model, sim::RobotId robot, v1::InputRecord& out) {
  const sim::RobotDef& def = model.robots[robot.value];
  out.set_team(def.team.value);
  out.set_number(static_cast<std::uint32_t>(def.number));
}

std::optional<std::string> command_refusal(const sim::CommandResult& r) {
  if (!r.accepted || r.radio == sim::RadioSendStatus::kTooLarge ||
      r.radio == sim::RadioSendStatus::kTooSoon) {
    return std::string(r.reason);
  }
  return std::nullopt;
}

void to_wire(const sim::Percept& p, const v1::RefereeState& referee, v1::Percept& out) {
  out.set_sim_time_s(p.time_s);
  out.set_cycle(p.cycle);
  out.set_observed_time_s(p.observed_time_s);
  set(out.mutable_own_pose(), p.own_pose);
  out.set_odometry_v_mps(p.odometry_v_mps);
  out.set_odometry_omega_radps(p.odometry_omega_radps);
  out.set_camera_pan_rad(p.camera_pan_rad);
  out.set_ball_seen(p.ball_seen);
  if (p.ball_seen) set(out.mutable_ball_position(), p.ball_position);
  for (const sim::SeenRobot& r : p.teammates) {
    v1::SeenRobot* s = out.add_teammates();
    set(s->mutable_position(), r.position);
    s->set_number(static_cast<std::uint32_t>(r.number));
  }
  for (const sim::SeenRobot& r : p.opponents)
    set(out.add_opponents()->mutable_position(), r.position);
  for (int k = 0; k < p.range_count; ++k) out.add_ranges_m(p.ranges_m[static_cast<std::size_t>(k)]);
  for (const sim::RadioMessage& m : p.radio) {
    v1::RadioMessage* r = out.add_radio();
    r->set_sender_number(static_cast<std::uint32_t>(m.sender_number));
    r->set_sequence(m.sequence);
    r->set_send_time_s(m.send_time_s);
    r->set_delivery_time_s(m.delivery_time_s);
    r->set_payload(reinterpret_cast<const char*>(m.payload.data()), m.payload.size());
  }
  *out.mutable_referee() = referee;
}

/// Robot i's true state: team, number, pose, velocity, turn rate.
static void robot_state(const sim::MatchModel& m, const sim::WorldState& w, std::size_t i,
                        v1::RobotStateMsg& r) {
  r.set_team(m.robots[i].team.value);
  r.set_number(static_cast<std::uint32_t>(m.robots[i].number));
  set(r.mutable_pose(), w.robots[i].pose);
  set(r.mutable_velocity(), w.robots[i].velocity);
  r.set_omega_radps(w.robots[i].omega_radps);
}

void to_wire(const sim::MatchModel& m, const sim::WorldState& w, const v1::RefereeState& referee,
             v1::WorldFrame& out) {
  out.set_sim_time_s(w.time_s);
  out.set_cycle(w.cycle);
  out.set_state(referee.state());
  *out.mutable_referee() = referee;
  to_wire(w.ball, *out.mutable_ball());
  for (std::size_t i = 0; i < w.robots.size(); ++i) {
    v1::RobotStateMsg* r = out.add_robots();
    robot_state(m, w, i, *r);
    if (i < 32 && ((w.ball.touching_robots >> i) & 1u)) r->set_touching_ball(true);
  }
}

// the wire's enums number the referee's commands as the referee does, and
// its phases and play states one higher (0 is the wire's "unspecified")
static_assert(static_cast<int>(referee::Command::kRedCard) == v1::REFEREE_COMMAND_RED_CARD);
static_assert(static_cast<int>(referee::Command::kKickoff) == v1::REFEREE_COMMAND_KICKOFF);
static_assert(static_cast<int>(referee::Phase::kEnded) + 1 == v1::MATCH_PHASE_ENDED);
static_assert(static_cast<int>(referee::Play::kRunning) + 1 == v1::PLAY_STATE_RUNNING);

v1::RefereeCommand to_wire(referee::Command c) { return static_cast<v1::RefereeCommand>(c); }

std::optional<referee::Command> from_wire(v1::RefereeCommand c) {
  if (c <= v1::REFEREE_COMMAND_NONE || c > v1::REFEREE_COMMAND_RED_CARD) return std::nullopt;
  return static_cast<referee::Command>(c);
}

void to_wire(const referee::State& r, v1::GameState state, v1::RefereeState& out) {
  out.set_state(state);
  out.set_command(to_wire(r.command));
  out.set_for_both_teams(r.target_team == referee::kBothTeams);
  out.set_target_team(
      r.target_team == referee::kBothTeams ? 0u : static_cast<std::uint32_t>(r.target_team));
  if (r.has_position) {
    out.mutable_designated_position()->set_x(r.designated_position.x);
    out.mutable_designated_position()->set_y(r.designated_position.y);
  } else {
    out.clear_designated_position();
  }
  out.set_set_piece_time_left_s(r.set_piece_time_left_s);
  out.set_score_team0(static_cast<std::uint32_t>(r.score[0]));
  out.set_score_team1(static_cast<std::uint32_t>(r.score[1]));
  out.set_phase(static_cast<v1::MatchPhase>(static_cast<int>(r.phase) + 1));
  out.set_play(static_cast<v1::PlayState>(static_cast<int>(r.play) + 1));
  out.set_half_time_left_s(r.half_time_left_s);
}

void to_wire(const referee::Event& e, const sim::WorldState& w, v1::MatchEvent& out) {
  out.set_sim_time_s(e.time_s);
  out.set_cycle(w.cycle);
  out.set_kind(e.proposal ? v1::EVENT_KIND_REFEREE_PROPOSAL : v1::EVENT_KIND_REFEREE);
  out.set_referee_command(to_wire(e.command));
  out.set_for_both_teams(e.team == referee::kBothTeams);
  if (e.team != referee::kBothTeams) out.set_team(static_cast<std::uint32_t>(e.team));
  if (e.has_position) {
    out.mutable_position()->set_x(e.position.x);
    out.mutable_position()->set_y(e.position.y);
  }
  out.set_text(e.reason);
}

void to_wire(const groundtruth::Frame& f, const sim::WorldState& w, v1::GroundTruthFrame& out) {
  out.set_frame_number(f.number);
  out.set_capture_time_s(f.capture_time_s);
  out.set_cycle(w.cycle);
  out.set_cameras(static_cast<std::uint32_t>(f.cameras.size()));
  std::uint64_t rejected = 0, partial = 0;
  for (const groundtruth::CameraFrame& c : f.cameras) {
    rejected += c.counts.rejected_groups;
    partial += c.counts.partial_patterns;
  }
  out.set_rejected_groups(rejected);
  out.set_partial_patterns(partial);
  for (const groundtruth::RobotDetection& r : f.robots) {
    v1::DetectedRobot* d = out.add_robots();
    d->set_team(static_cast<std::uint32_t>(r.team));
    d->set_number(r.number);
    d->mutable_pose()->set_x(r.x_m);
    d->mutable_pose()->set_y(r.y_m);
    d->mutable_pose()->set_theta(r.theta_rad);
    d->set_confidence(r.confidence);
    d->set_camera(static_cast<std::uint32_t>(r.camera));
  }
  for (const groundtruth::BallDetection& b : f.balls) {
    v1::DetectedBall* d = out.add_balls();
    d->mutable_position()->set_x(b.x_m);
    d->mutable_position()->set_y(b.y_m);
    d->set_confidence(b.confidence);
    d->set_camera(static_cast<std::uint32_t>(b.camera));
  }
}

void to_record(const sim::MatchModel& m, const groundtruth::Frame& f, const sim::WorldState& w,
               v1::GroundTruthRecord& out) {
  to_wire(f, w, *out.mutable_frame());
  to_wire(w.ball, *out.mutable_true_ball());
  for (std::size_t i = 0; i < w.robots.size(); ++i) robot_state(m, w, i, *out.add_true_robots());
}

void to_event(const sim::MatchModel& m, const sim::WorldState& w, v1::EventKind kind,
              std::optional<sim::RobotId> robot, const std::string& text, v1::MatchEvent& out) {
  out.set_sim_time_s(w.time_s);
  out.set_cycle(w.cycle);
  out.set_kind(kind);
  if (robot) {
    out.set_team(m.robots[robot->value].team.value);
    out.set_number(static_cast<std::uint32_t>(m.robots[robot->value].number));
  }
  out.set_text(text);
}

void to_wire(const sim::BallState& b, v1::BallState& out) {
  set(out.mutable_position(), b.position);
  set(out.mutable_velocity(), b.velocity);
}

}  // namespace midsize::wire
