#include "midsize/wire/monitor_json.hpp"

#include <cmath>
#include <nlohmann/json.hpp>

namespace midsize::wire {
namespace {

using json = nlohmann::json;

/// To the millimetre: the page draws nothing finer, and frames stay small.
double mm(double v) { return std::isfinite(v) ? std::round(v * 1000.0) / 1000.0 : 0.0; }
/// Variances (m²) to 1e-6 m².
double mm2(double v) { return std::isfinite(v) ? std::round(v * 1e6) / 1e6 : 0.0; }

/// An enum's name without its prefix ("REFEREE_COMMAND_KICKOFF" -> "KICKOFF").
std::string short_name(const std::string& name, const std::string& prefix) {
  return name.rfind(prefix, 0) == 0 ? name.substr(prefix.size()) : name;
}

std::string dump(const json& j) { return j.dump(-1, ' ', false, json::error_handler_t::replace); }

json event_json(const v1::MatchEvent& e) {
  json j = {{"type", "event"},
            {"t", mm(e.sim_time_s())},
            {"cycle", e.cycle()},
            {"kind", short_name(v1::EventKind_Name(e.kind()), "EVENT_KIND_")},
            {"text", e.text()}};
  if (e.number() != 0) {
    j["team"] = e.team();
    j["number"] = e.number();
  }
  if (e.kind() == v1::EVENT_KIND_REFEREE || e.kind() == v1::EVENT_KIND_REFEREE_PROPOSAL) {
    j["command"] = short_name(v1::RefereeCommand_Name(e.referee_command()), "REFEREE_COMMAND_");
    j["team"] = e.for_both_teams() ? json(nullptr) : json(e.team());
    if (e.has_position()) j["spot"] = {mm(e.position().x()), mm(e.position().y())};
  }
  return j;
}

json belief_json(const v1::Telemetry& t) {
  json j = {{"pose", {mm(t.own_pose().x()), mm(t.own_pose().y()), mm(t.own_pose().theta())}},
            {"cov", {mm2(t.own_var_xx()), mm2(t.own_var_xy()), mm2(t.own_var_yy())}},
            {"intention", short_name(v1::Intention_Name(t.intention()), "INTENTION_")},
            {"interceptor", t.interceptor()}};
  if (t.ball_known()) {
    const v1::PointBelief& b = t.ball();
    j["ball"] = {mm(b.position().x()), mm(b.position().y()), mm2(b.var_xx()), mm2(b.var_xy()),
                 mm2(b.var_yy())};
  }
  return j;
}

}  // namespace

std::string monitor_hello(const v1::MatchInfo& match, const MonitorSource& source,
                          const std::vector<v1::MatchEvent>& events) {
  const v1::FieldGeometry& f = match.field();
  json field = {{"length_m", f.length_m()},
                {"width_m", f.width_m()},
                {"line_width_m", f.line_width_m()},
                {"centre_circle_radius_m", f.centre_circle_radius_m()},
                {"goal_width_m", f.goal_width_m()},
                {"goal_depth_m", f.goal_depth_m()},
                {"goal_area_depth_m", f.goal_area_depth_m()},
                {"goal_area_width_m", f.goal_area_width_m()},
                {"penalty_area_depth_m", f.penalty_area_depth_m()},
                {"penalty_area_width_m", f.penalty_area_width_m()},
                {"penalty_mark_distance_m", f.penalty_mark_distance_m()},
                {"corner_arc_radius_m", f.corner_arc_radius_m()},
                {"boundary_m", f.boundary_m()}};
  json teams = json::array();
  for (const v1::TeamInfo& t : match.teams()) {
    teams.push_back({{"name", t.name()}, {"color", short_name(v1::TeamColor_Name(t.color()), "TEAM_COLOR_")}});
  }
  json types = json::object();
  for (const v1::RobotTypeParams& t : match.robot_types()) {
    types[t.name()] = {{"length_m", t.length_m()}, {"width_m", t.width_m()},
                       {"max_speed_mps", t.max_speed_mps()}};
  }
  json robots = json::array();
  for (const v1::RobotInfo& r : match.robots()) {
    robots.push_back({{"team", r.team()}, {"number", r.number()}, {"type", r.type()}});
  }
  json timeline = json::array();
  for (const v1::MatchEvent& e : events) timeline.push_back(event_json(e));
  json hello = {
      {"type", "hello"},
      {"source", source.replay ? "replay" : "live"},
      {"match",
       {{"name", match.name()},
        {"mode", short_name(v1::MatchMode_Name(match.mode()), "MATCH_MODE_")},
        {"cycle_s", match.cycle_s()},
        {"ball_radius_m", match.ball_radius_m()},
        {"field", field},
        {"teams", teams},
        {"robots", robots},
        {"types", types}}},
      {"keep_away_m", {{"set_piece", source.set_piece_keep_away_m},
                       {"dropped_ball", source.dropped_ball_keep_away_m}}},
      // what the control token allows here
      {"controls",
       {{"pause", true}, {"step", true}, {"speed", true}, {"seek", source.replay},
        {"place", !source.replay}}},
      {"events", timeline}};
  if (source.replay) hello["span"] = {mm(source.first_s), mm(source.last_s)};
  return dump(hello);
}

std::string monitor_event(const v1::MatchEvent& event) { return dump(event_json(event)); }

std::string monitor_frame(const v1::WorldFrame& frame, const TelemetryOf& telemetry,
                          const v1::GroundTruthFrame* detections) {
  json robots = json::array();
  json beliefs = json::array();
  for (const v1::RobotStateMsg& r : frame.robots()) {
    robots.push_back({r.team(), r.number(), mm(r.pose().x()), mm(r.pose().y()),
                      mm(r.pose().theta()), r.active() ? 1 : 0, r.touching_ball() ? 1 : 0});
    if (!telemetry) continue;
    if (const v1::Telemetry* t = telemetry(r.team(), r.number())) {
      json b = belief_json(*t);
      b["team"] = r.team();
      b["number"] = r.number();
      beliefs.push_back(std::move(b));
    }
  }
  const v1::RefereeState& ref = frame.referee();
  json referee = {
      {"state", short_name(v1::GameState_Name(frame.state()), "GAME_STATE_")},
      {"command", short_name(v1::RefereeCommand_Name(ref.command()), "REFEREE_COMMAND_")},
      {"team", ref.for_both_teams() ? json(nullptr) : json(ref.target_team())},
      {"phase", short_name(v1::MatchPhase_Name(ref.phase()), "MATCH_PHASE_")},
      {"play", short_name(v1::PlayState_Name(ref.play()), "PLAY_STATE_")},
      {"score", {ref.score_team0(), ref.score_team1()}},
      {"half_left_s", mm(ref.half_time_left_s())},
      {"set_piece_left_s", mm(ref.set_piece_time_left_s())}};
  if (ref.has_designated_position()) {
    referee["spot"] = {mm(ref.designated_position().x()), mm(ref.designated_position().y())};
  }
  json j = {{"t", mm(frame.sim_time_s())},
            {"cycle", frame.cycle()},
            {"ball",
             {mm(frame.ball().position().x()), mm(frame.ball().position().y()),
              mm(frame.ball().velocity().x()), mm(frame.ball().velocity().y())}},
            {"robots", robots},
            {"referee", referee},
            {"beliefs", beliefs}};
  if (detections) {
    json seen_robots = json::array(), seen_balls = json::array();
    for (const v1::DetectedRobot& d : detections->robots()) {
      seen_robots.push_back({d.team(), d.number(), mm(d.pose().x()), mm(d.pose().y()),
                             mm(d.pose().theta()), mm(d.confidence())});
    }
    for (const v1::DetectedBall& b : detections->balls()) {
      seen_balls.push_back({mm(b.position().x()), mm(b.position().y()), mm(b.confidence())});
    }
    j["detections"] = {{"t", mm(detections->capture_time_s())},
                       {"robots", seen_robots},
                       {"balls", seen_balls}};
  }
  return dump(j);
}

}  // namespace midsize::wire
