#include "midsize/referee/referee.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdio>

#include "midsize/sim/random_streams.hpp"

namespace midsize::referee {
namespace {

struct NamedCommand {
  Command command;
  std::string_view name;
  bool needs_team;
};

constexpr std::array<NamedCommand, 24> kCommands{{
    {Command::kStart, "START", false},
    {Command::kStop, "STOP", false},
    {Command::kDropBall, "DROP_BALL", false},
    {Command::kHalfTime, "HALF_TIME", false},
    {Command::kEndGame, "END_GAME", false},
    {Command::kGameOver, "GAMEOVER", false},
    {Command::kPark, "PARK", false},
    {Command::kFirstHalf, "FIRST_HALF", false},
    {Command::kSecondHalf, "SECOND_HALF", false},
    {Command::kReset, "RESET", false},
    {Command::kWelcome, "WELCOME", true},
    {Command::kKickoff, "KICKOFF", true},
    {Command::kFreekick, "FREEKICK", true},
    {Command::kGoalkick, "GOALKICK", true},
    {Command::kThrowin, "THROWIN", true},
    {Command::kCorner, "CORNER", true},
    {Command::kPenalty, "PENALTY", true},
    {Command::kGoal, "GOAL", true},
    {Command::kSubgoal, "SUBGOAL", true},
    {Command::kRepair, "REPAIR", true},
    {Command::kRepairEnd, "REPAIR_END", true},
    {Command::kYellowCard, "YELLOW_CARD", true},
    {Command::kDoubleYellow, "DOUBLE_YELLOW", true},
    {Command::kRedCard, "RED_CARD", true},
}};

double distance(sim::Vec2 a, sim::Vec2 b) { return std::hypot(a.x - b.x, a.y - b.y); }

double sign_of(double v) { return v < 0.0 ? -1.0 : 1.0; }

/// +1 for the team that attacks the +x goal (team 0), -1 for the other.
double attack_sign(int team) { return team == 0 ? 1.0 : -1.0; }

std::string metres(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f m", v);
  return buf;
}

std::string where(sim::Vec2 p) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "(%.2f, %.2f)", p.x, p.y);
  return buf;
}

}  // namespace

std::string_view command_name(Command c) {
  for (const NamedCommand& n : kCommands) {
    if (n.command == c) return n.name;
  }
  return "";
}

std::optional<Command> command_from_name(std::string_view name) {
  if (name == "GAME_OVER") return Command::kGameOver;
  for (const NamedCommand& n : kCommands) {
    if (n.name == name) return n.command;
  }
  return std::nullopt;
}

bool command_needs_team(Command c) {
  for (const NamedCommand& n : kCommands) {
    if (n.command == c) return n.needs_team;
  }
  return false;
}

std::string_view phase_name(Phase p) {
  switch (p) {
    case Phase::kPreGame:
      return "PRE_GAME";
    case Phase::kFirstHalf:
      return "FIRST_HALF";
    case Phase::kHalfTime:
      return "HALF_TIME";
    case Phase::kSecondHalf:
      return "SECOND_HALF";
    case Phase::kEnded:
      return "ENDED";
  }
  return "?";
}

std::string_view play_name(Play p) {
  switch (p) {
    case Play::kStopped:
      return "STOPPED";
    case Play::kPreparing:
      return "PREPARING";
    case Play::kReady:
      return "READY";
    case Play::kRunning:
      return "RUNNING";
  }
  return "?";
}

Referee::Referee(const sim::MatchModel& model) : model_(model) {
  // the coin toss: its own stream of the master seed
  std::uint64_t toss = sim::stream_state(model.seed, sim::Stream::kCoinToss);
  first_kickoff_team_ = static_cast<int>(sim::splitmix64(toss) & 1u);
}

std::vector<Event> Referee::take_events() {
  std::vector<Event> out;
  out.swap(events_);
  return out;
}

int Referee::team_of(int robot) const {
  return model_.robots[static_cast<std::size_t>(robot)].team.value;
}

std::string Referee::robot_name(int robot) const {
  const sim::RobotDef& r = model_.robots[static_cast<std::size_t>(robot)];
  return model_.teams[r.team.value].name + " " + std::to_string(r.number);
}

void Referee::emit(Command c, int team, const sim::Vec2* position, const std::string& reason) {
  Event e;
  e.time_s = now_s_;
  e.command = c;
  e.team = team;
  e.has_position = position != nullptr;
  if (position != nullptr) e.position = *position;
  e.reason = reason;
  if (c == Command::kStart) {
    // the set piece stays in force until it is taken: its team and spot remain
    state_.command = c;
  } else if (c != Command::kNone) {
    state_.command = c;
    state_.target_team = team;
    state_.has_position = position != nullptr;
    if (position != nullptr) state_.designated_position = *position;
  }
  events_.push_back(std::move(e));
}

void Referee::propose(Command c, int team, const sim::Vec2* position, const std::string& reason,
                      const std::string& key) {
  if (key == last_proposal_) return;  // once while the same situation lasts
  last_proposal_ = key;
  Event e;
  e.time_s = now_s_;
  e.command = c;
  e.team = team;
  e.has_position = position != nullptr;
  if (position != nullptr) e.position = *position;
  e.reason = reason;
  e.proposal = true;
  events_.push_back(std::move(e));
}

// --- geometry -----------------------------------------------------------------

sim::Vec2 Referee::inside_field(sim::Vec2 p, double inset_m) const {
  const double hx = model_.field.half_length() - inset_m;
  const double hy = model_.field.half_width() - inset_m;
  return {std::clamp(p.x, -hx, hx), std::clamp(p.y, -hy, hy)};
}

bool Referee::in_penalty_area(sim::Vec2 p, int team) const {
  const sim::FieldDef& f = model_.field;
  const double own_goal_x = -attack_sign(team) * f.half_length();
  return std::abs(p.y) <= 0.5 * f.penalty_area_width_m &&
         std::abs(p.x - own_goal_x) <= f.penalty_area_depth_m && std::abs(p.x) <= f.half_length();
}

sim::Vec2 Referee::restart_spot(sim::Vec2 near) const {
  // the restart spots: level with the penalty marks, at the side lines of the
  // penalty areas (kept 0.5 m inside a narrow field) [assumed]
  const sim::FieldDef& f = model_.field;
  const double y = std::min(0.5 * f.penalty_area_width_m, f.half_width() - 0.5);
  return {sign_of(near.x) * (f.half_length() - f.penalty_mark_distance_m), sign_of(near.y) * y};
}

sim::Vec2 Referee::free_kick_spot(sim::Vec2 foul) const {
  const sim::Vec2 spot = inside_field(foul, 0.0);
  return in_penalty_area(spot, 0) || in_penalty_area(spot, 1) ? restart_spot(spot) : spot;
}

sim::Vec2 Referee::corner_spot(sim::Vec2 near) const {
  const sim::FieldDef& f = model_.field;
  const double inset = std::min(0.3, 0.5 * f.corner_arc_radius_m);  // inside the corner arc
  return {sign_of(near.x) * (f.half_length() - inset), sign_of(near.y) * (f.half_width() - inset)};
}

// --- game flow ----------------------------------------------------------------

void Referee::start(sim::Simulation& sim) {
  now_s_ = sim.state().time_s;
  if (state_.phase != Phase::kPreGame) return;
  if (model_.referee.mode != sim::RefereeMode::kActive) {
    // passive or off: the operator decides; play runs until it says otherwise
    state_.phase = Phase::kFirstHalf;
    half_started_s_ = now_s_;
    emit(Command::kFirstHalf, kBothTeams, nullptr, "match started; no automatic referee decides");
    state_.play = Play::kRunning;
    emit(Command::kStart, kBothTeams, nullptr, "play runs until the operator stops it");
    return;
  }
  begin_half(sim, Phase::kFirstHalf, first_kickoff_team_,
             "coin toss: " + model_.teams[first_kickoff_team_].name + " kicks off");
}

void Referee::begin_half(sim::Simulation& sim, Phase half, int kickoff_team,
                         const std::string& reason) {
  state_.phase = half;
  half_started_s_ = now_s_;
  emit(half == Phase::kFirstHalf ? Command::kFirstHalf : Command::kSecondHalf, kBothTeams, nullptr,
       reason);
  pending_ = {Command::kKickoff, kickoff_team, {0.0, 0.0}};
  state_.play = Play::kStopped;
  play_deadline_s_ = now_s_ + model_.referee.restart_delay_s;
  sim.place_ball({0.0, 0.0});
  possessor_ = -1;
}

void Referee::end_half() {
  std::string dropped;
  if (state_.play == Play::kStopped && pending_.command != Command::kNone) {
    dropped = "; the " + std::string(command_name(pending_.command)) + " is dropped";
  } else if (state_.play == Play::kPreparing || state_.play == Play::kReady) {
    dropped = "; the " + std::string(command_name(set_piece_.command)) + " is dropped";
  }
  pending_ = {};
  set_piece_ = {};
  restricted_ = false;
  state_.play = Play::kStopped;
  char played[48];
  std::snprintf(played, sizeof played, "%.1f s", now_s_ - half_started_s_);
  if (state_.phase == Phase::kFirstHalf) {
    state_.phase = Phase::kHalfTime;
    phase_deadline_s_ = now_s_ + model_.referee.half_time_break_s;
    emit(Command::kHalfTime, kBothTeams, nullptr,
         std::string("first half over after ") + played + dropped);
  } else {
    emit(Command::kEndGame, kBothTeams, nullptr,
         std::string("second half over after ") + played + dropped + "; final score " +
             std::to_string(state_.score[0]) + ":" + std::to_string(state_.score[1]));
    state_.phase = Phase::kEnded;
    emit(Command::kGameOver, kBothTeams, nullptr, "game over");
  }
}

void Referee::decide_stop(sim::Simulation& sim, const Restart& restart, const std::string& reason) {
  if (!decides()) {
    propose(restart.command, restart.team, &restart.position, "would stop play: " + reason,
            std::string(command_name(restart.command)) + "/" + std::to_string(restart.team) + ": " +
                reason);
    return;
  }
  emit(Command::kStop, kBothTeams, nullptr, reason);
  state_.play = Play::kStopped;
  pending_ = restart;
  play_deadline_s_ = now_s_ + model_.referee.restart_delay_s;
  sim.place_ball(restart.position);
  possessor_ = -1;
  restricted_ = false;
}

void Referee::announce(sim::Simulation& sim, Restart restart, const std::string& reason) {
  set_piece_ = restart;
  pending_ = {};
  sim.place_ball(restart.position);
  state_.play = Play::kPreparing;
  play_deadline_s_ = now_s_ + model_.referee.prepare_timeout_s;
  emit(restart.command, restart.command == Command::kDropBall ? kBothTeams : restart.team,
       &restart.position, reason);
}

void Referee::give_start(const std::string& reason) {
  emit(Command::kStart, kBothTeams, nullptr, reason);
  state_.play = Play::kReady;
  play_deadline_s_ = now_s_ + model_.referee.kick_timeout_s;
  kicker_ = -1;
  kick_travelled_ = false;
  restricted_ = false;
}

std::optional<std::string> Referee::distance_violation(const sim::WorldState& w) const {
  const Restart& sp = set_piece_;
  const sim::RefereeDef& rules = model_.referee;
  bool exempt_used[2] = {false, false};
  auto exempt_in_area = [&](std::size_t r, int team) {
    if (exempt_used[team] || !in_penalty_area(w.robots[r].pose.position(), team)) return false;
    exempt_used[team] = true;  // one robot per team inside its own penalty area
    return true;
  };
  if (sp.command == Command::kDropBall) {
    for (std::size_t r = 0; r < w.robots.size(); ++r) {
      const double d = distance(w.robots[r].pose.position(), sp.position);
      if (d >= rules.dropped_ball_distance_m) continue;
      if (exempt_in_area(r, team_of(static_cast<int>(r)))) continue;
      return robot_name(static_cast<int>(r)) + " is " + metres(d) +
             " from the dropped ball (needs " + metres(rules.dropped_ball_distance_m) + ")";
    }
    return std::nullopt;
  }
  // the attacker nearest the ball takes the set piece
  int kicker = -1;
  double best = 1e300;
  for (std::size_t r = 0; r < w.robots.size(); ++r) {
    if (team_of(static_cast<int>(r)) != sp.team) continue;
    const double d = distance(w.robots[r].pose.position(), sp.position);
    if (d < best) {
      best = d;
      kicker = static_cast<int>(r);
    }
  }
  for (std::size_t r = 0; r < w.robots.size(); ++r) {
    const int team = team_of(static_cast<int>(r));
    const sim::Vec2 p = w.robots[r].pose.position();
    if (sp.command == Command::kKickoff && attack_sign(team) * p.x > 0.05) {
      return robot_name(static_cast<int>(r)) + " is not in its own half for the kick-off (x " +
             metres(p.x) + ")";
    }
    if (static_cast<int>(r) == kicker) continue;
    const double d = distance(p, sp.position);
    if (team == sp.team) {
      if (d < rules.teammate_distance_m) {
        return robot_name(static_cast<int>(r)) + " is " + metres(d) +
               " from the ball; the kicker's teammates need " + metres(rules.teammate_distance_m);
      }
    } else if (d < rules.opponent_distance_m && !exempt_in_area(r, team)) {
      return robot_name(static_cast<int>(r)) + " is " + metres(d) +
             " from the ball; opponents need " + metres(rules.opponent_distance_m);
    }
  }
  return std::nullopt;
}

void Referee::watch_possession(const sim::WorldState& w) {
  const std::uint32_t touch = w.ball.touching_robots;
  if (touch != 0 && std::has_single_bit(touch)) {
    const int r = std::countr_zero(touch);
    if (r != possessor_) {
      possessor_ = r;
      possession_taken_at_ = w.ball.position;
    }
    possession_last_touch_s_ = now_s_;
  } else if (touch != 0) {
    possessor_ = -1;  // contested: nobody holds it
  } else if (possessor_ >= 0 &&
             now_s_ - possession_last_touch_s_ > model_.referee.possession_gap_s) {
    possessor_ = -1;
  }
}

void Referee::after_step(sim::Simulation& sim) {
  const sim::WorldState& w = sim.state();
  now_s_ = w.time_s;
  const sim::RefereeDef& rules = model_.referee;
  if (state_.phase == Phase::kPreGame || state_.phase == Phase::kEnded) return;
  if (state_.phase == Phase::kHalfTime) {
    state_.half_time_left_s = 0.0;
    if (decides() && now_s_ >= phase_deadline_s_ - 1e-9) {
      begin_half(sim, Phase::kSecondHalf, 1 - first_kickoff_team_,
                 "half time over: " + model_.teams[1 - first_kickoff_team_].name +
                     " kicks off the second half");
    }
    return;
  }
  state_.half_time_left_s = std::max(0.0, rules.half_duration_s - (now_s_ - half_started_s_));
  if (state_.half_time_left_s <= 1e-9) {
    if (decides()) {
      end_half();
    } else {
      propose(state_.phase == Phase::kFirstHalf ? Command::kHalfTime : Command::kEndGame,
              kBothTeams, nullptr, "would end the half: its time is over", "half over");
    }
    return;
  }
  if (rules.mode == sim::RefereeMode::kOff) return;
  watch_possession(w);

  switch (state_.play) {
    case Play::kStopped:
      state_.set_piece_time_left_s = 0.0;
      if (decides() && pending_.command != Command::kNone && now_s_ >= play_deadline_s_ - 1e-9) {
        announce(sim, pending_, "restart after the stop");
      }
      break;
    case Play::kPreparing: {
      state_.set_piece_time_left_s = std::max(0.0, play_deadline_s_ - now_s_);
      // the ball stays on its spot until START
      if (decides() && distance(w.ball.position, set_piece_.position) > 0.05) {
        sim.place_ball(set_piece_.position);
      }
      const std::optional<std::string> violation = distance_violation(sim.state());
      if (!violation) {
        if (decides()) {
          give_start("every robot keeps its distance");
        } else {
          propose(Command::kStart, kBothTeams, nullptr,
                  "would start: every robot keeps its distance", "start");
        }
      } else if (decides() && now_s_ >= play_deadline_s_ - 1e-9) {
        give_start("prepare time over, distances not kept: " + *violation);
      }
      break;
    }
    case Play::kReady: {
      state_.set_piece_time_left_s = std::max(0.0, play_deadline_s_ - now_s_);
      const std::uint32_t touch = w.ball.touching_robots;
      if (touch != 0) {
        const int r = std::countr_zero(touch);
        state_.play = Play::kRunning;
        stuck_anchor_ = w.ball.position;
        stuck_since_s_ = now_s_;
        if (set_piece_.command == Command::kDropBall || team_of(r) == set_piece_.team) {
          // taken: no goal before a second robot of the kicker's team touches it
          restricted_ = true;
          kicker_ = r;
          kick_travelled_ = false;
          kicker_released_ = false;
        }
      } else if (now_s_ >= play_deadline_s_ - 1e-9) {
        state_.play = Play::kRunning;
        stuck_anchor_ = w.ball.position;
        stuck_since_s_ = now_s_;
        char waited[32];
        std::snprintf(waited, sizeof waited, "%.1f s", rules.kick_timeout_s);
        emit(Command::kNone, set_piece_.team, nullptr,
             "no kick within " + std::string(waited) + " of START: play on");
      }
      break;
    }
    case Play::kRunning:
      state_.set_piece_time_left_s = 0.0;
      watch_running(sim);
      break;
  }
}

void Referee::watch_running(sim::Simulation& sim) {
  const sim::WorldState& w = sim.state();
  const sim::FieldDef& f = model_.field;
  const sim::RefereeDef& rules = model_.referee;
  const sim::Vec2 b = w.ball.position;
  const double r = model_.ball.radius_m;
  const std::uint32_t touch = w.ball.touching_robots;

  bool teams_touching[2] = {false, false};
  for (std::uint32_t m = touch; m != 0; m &= m - 1) {
    teams_touching[team_of(std::countr_zero(m))] = true;
  }

  // after a set piece: the kicker's second touch, and who may score
  if (restricted_) {
    if (!kick_travelled_ && distance(b, set_piece_.position) >= rules.min_kick_travel_m) {
      kick_travelled_ = true;
    }
    const bool kicker_touching = (touch >> kicker_) & 1u;
    if (!kicker_touching) kicker_released_ = true;
    if (kicker_touching && kicker_released_ && !kick_travelled_ &&
        set_piece_.command != Command::kDropBall) {
      const int other = 1 - team_of(kicker_);
      decide_stop(sim, {Command::kFreekick, other, free_kick_spot(b)},
                  robot_name(kicker_) + " touched the ball again before it travelled " +
                      metres(rules.min_kick_travel_m));
      return;
    }
    for (std::uint32_t m = touch; m != 0; m &= m - 1) {
      const int t = std::countr_zero(m);
      if (t == kicker_) continue;
      if (set_piece_.command == Command::kDropBall || team_of(t) == team_of(kicker_)) {
        restricted_ = false;  // a second robot played it: goals count again
      }
    }
  }

  const bool over_goal_line = std::abs(b.x) > f.half_length() + r;
  const bool over_touch_line = std::abs(b.y) > f.half_width() + r;
  const bool both_touched = teams_touching[0] && teams_touching[1];
  const int last_toucher = w.ball.last_touch_robot ? w.ball.last_touch_robot->value : -1;
  const int last_team = last_toucher >= 0 ? team_of(last_toucher) : -1;

  if (over_goal_line && std::abs(b.y) < 0.5 * f.goal_width_m) {
    const int scorer = b.x > 0.0 ? 0 : 1;
    const int defender = 1 - scorer;
    if (restricted_) {
      decide_stop(sim, {Command::kGoalkick, defender, restart_spot(b)},
                  "the ball went into the goal straight from the " +
                      std::string(command_name(set_piece_.command)) +
                      " without a touch by a second attacker: no goal");
      return;
    }
    if (decides()) {
      ++state_.score[scorer];
      decide_stop(sim, {Command::kKickoff, defender, {0.0, 0.0}},
                  "goal for " + model_.teams[scorer].name +
                      (last_toucher >= 0 ? " (last touch " + robot_name(last_toucher) + ")"
                           : std::string()));
      const sim::Vec2 spot{0.0, 0.0};
      emit(Command::kGoal, scorer, &spot,
           "score " + std::to_string(state_.score[0]) + ":" + std::to_string(state_.score[1]));
      // the STOP's restart is the kick-off; GOAL is what the teams are told last
      state_.command = Command::kStop;
      state_.target_team = kBothTeams;
    } else {
      decide_stop(sim, {Command::kGoal, scorer, {0.0, 0.0}},
                  "goal for " + model_.teams[scorer].name);
    }
    return;
  }
  if (over_touch_line || over_goal_line) {
    const sim::Vec2 exit{std::clamp(b.x, -f.half_length(), f.half_length()),
                         std::clamp(b.y, -f.half_width(), f.half_width())};
    if (both_touched || last_team < 0) {
      decide_stop(sim,
                  {Command::kDropBall, kBothTeams, inside_field(exit, rules.dropped_ball_inset_m)},
                  both_touched ? "ball out at " + where(exit) +
                                     " while robots of both teams touched it: dropped ball"
                               : "ball out at " + where(exit) + " untouched: dropped ball");
      return;
    }
    if (over_touch_line) {
      const int team = 1 - last_team;
      decide_stop(sim, {Command::kThrowin, team, {exit.x, sign_of(b.y) * f.half_width()}},
                  "ball over the touch line at " + where(exit) + ", last touched by " +
                      robot_name(last_toucher));
      return;
    }
    const int defender = b.x > 0.0 ? 1 : 0;  // whose goal line it crossed
    if (last_team == defender) {
      decide_stop(sim, {Command::kCorner, 1 - defender, corner_spot(b)},
                  "ball over " + model_.teams[defender].name + "'s goal line at " + where(exit) +
                      ", last touched by the defender " + robot_name(last_toucher));
    } else {
      decide_stop(sim, {Command::kGoalkick, defender, restart_spot(b)},
                  "ball over " + model_.teams[defender].name + "'s goal line at " + where(exit) +
                      ", last touched by the attacker " + robot_name(last_toucher));
    }
    return;
  }

  // ball holding: dribbling beyond the circle around where the ball was taken
  if (possessor_ >= 0 && distance(b, possession_taken_at_) > rules.holding_radius_m) {
    const int holder = possessor_;
    const int other = 1 - team_of(holder);
    decide_stop(sim, {Command::kFreekick, other, free_kick_spot(b)},
                "ball holding: " + robot_name(holder) + " dribbled the ball " +
                    metres(distance(b, possession_taken_at_)) + " from " +
                    where(possession_taken_at_) + " where it took it (limit " +
                    metres(rules.holding_radius_m) + ")");
    return;
  }

  // a stuck game: the ball makes no progress
  if (distance(b, stuck_anchor_) > rules.stuck_radius_m) {
    stuck_anchor_ = b;
    stuck_since_s_ = now_s_;
  } else if (now_s_ - stuck_since_s_ >= rules.stuck_time_s - 1e-9) {
    char waited[32];
    std::snprintf(waited, sizeof waited, "%.1f s", now_s_ - stuck_since_s_);
    const sim::Vec2 spot = inside_field(b, rules.dropped_ball_distance_m);
    stuck_since_s_ = now_s_;  // passive: propose once per stretch
    decide_stop(sim, {Command::kDropBall, kBothTeams, spot},
                "game stuck: the ball stayed within " + metres(rules.stuck_radius_m) + " of " +
                    where(stuck_anchor_) + " for " + waited);
  }
}

// --- the operator -------------------------------------------------------------

std::optional<std::string> Referee::manual(sim::Simulation& sim, Command command, int team) {
  now_s_ = sim.state().time_s;
  const std::string name(command_name(command));
  if (command == Command::kNone) return "no command given";
  if (command_needs_team(command) && team != 0 && team != 1) {
    return name + " needs a target team (0 or 1)";
  }
  if (state_.phase == Phase::kEnded) return name + " refused: the game is over";
  const bool in_half = state_.phase == Phase::kFirstHalf || state_.phase == Phase::kSecondHalf;
  const sim::Vec2 b = sim.state().ball.position;
  const sim::FieldDef& f = model_.field;
  const std::string why = "operator";
  last_proposal_.clear();

  switch (command) {
    case Command::kStart:
      if (!in_half)
        return "START refused: no half is being played (" + std::string(phase_name(state_.phase)) +
               ")";
      if (state_.play == Play::kRunning) return "START refused: play is already running";
      if (state_.play == Play::kReady) return "START refused: START was already given";
      if (state_.play == Play::kPreparing) {
        if (auto v = distance_violation(sim.state())) {
          return "START refused: the " + std::string(command_name(set_piece_.command)) +
                 " waits for the distances: " + *v;
        }
        give_start(why);
        return std::nullopt;
      }
      pending_ = {};
      emit(Command::kStart, kBothTeams, nullptr, why + ": play resumes");
      state_.play = Play::kRunning;
      stuck_anchor_ = b;
      stuck_since_s_ = now_s_;
      return std::nullopt;
    case Command::kStop:
      if (!in_half) return "STOP refused: no half is being played";
      if (state_.play == Play::kStopped && pending_.command == Command::kNone) {
        return "STOP refused: play is already stopped";
      }
      emit(Command::kStop, kBothTeams, nullptr, why);
      state_.play = Play::kStopped;
      pending_ = {};  // the operator restarts
      restricted_ = false;
      return std::nullopt;
    case Command::kKickoff:
    case Command::kFreekick:
    case Command::kGoalkick:
    case Command::kThrowin:
    case Command::kCorner:
    case Command::kPenalty:
    case Command::kDropBall: {
      if (!in_half) return name + " refused: no half is being played";
      if (state_.play == Play::kRunning || state_.play == Play::kReady) {
        return name + " refused: play is running; send STOP first";
      }
      Restart rs{command, team, b};
      const double s = attack_sign(team);
      switch (command) {
        case Command::kKickoff:
          rs.position = {0.0, 0.0};
          break;
        case Command::kPenalty:
          rs.position = {s * (f.half_length() - f.penalty_mark_distance_m), 0.0};
          break;
        case Command::kThrowin:
          rs.position = {std::clamp(b.x, -f.half_length(), f.half_length()),
                         sign_of(b.y) * f.half_width()};
          break;
        case Command::kCorner:
          rs.position = corner_spot({s, b.y});
          break;
        case Command::kGoalkick:
          rs.position = restart_spot({-s, b.y});
          break;
        case Command::kFreekick:
          rs.position = free_kick_spot(b);
          break;
        default:  // dropped ball: where the ball is
          rs.team = kBothTeams;
          rs.position = inside_field(b, 0.0);
          break;
      }
      announce(sim, rs, why);
      return std::nullopt;
    }
    case Command::kGoal: {
      ++state_.score[team];
      const sim::Vec2 centre{0.0, 0.0};
      emit(Command::kGoal, team, &centre,
           why + ": score " + std::to_string(state_.score[0]) + ":" +
               std::to_string(state_.score[1]));
      return std::nullopt;
    }
    case Command::kSubgoal:
      if (state_.score[team] == 0) {
        return "SUBGOAL refused: " + model_.teams[team].name + " has no goal to take back";
      }
      --state_.score[team];
      emit(Command::kSubgoal, team, nullptr,
           why + ": goal taken back, score " + std::to_string(state_.score[0]) + ":" +
               std::to_string(state_.score[1]));
      return std::nullopt;
    case Command::kFirstHalf:
      if (state_.phase != Phase::kPreGame) return "FIRST_HALF refused: the first half has begun";
      begin_half(sim, Phase::kFirstHalf, first_kickoff_team_, why);
      return std::nullopt;
    case Command::kSecondHalf:
      if (state_.phase != Phase::kHalfTime) {
        return "SECOND_HALF refused: only at half time (now " +
               std::string(phase_name(state_.phase)) + ")";
      }
      begin_half(sim, Phase::kSecondHalf, 1 - first_kickoff_team_, why);
      return std::nullopt;
    case Command::kHalfTime:
      if (state_.phase != Phase::kFirstHalf) return "HALF_TIME refused: not in the first half";
      end_half();
      return std::nullopt;
    case Command::kEndGame:
    case Command::kGameOver:
      if (state_.phase != Phase::kSecondHalf) {
        return name + " refused: the game ends in the second half (now " +
               std::string(phase_name(state_.phase)) + ")";
      }
      end_half();
      return std::nullopt;
    case Command::kReset:
      return "RESET refused: a match that has begun is not restarted (start a new match)";
    case Command::kWelcome:
      return "WELCOME refused: the RefBox endpoint sends it to each team as it connects";
    default:
      // cards, repair and park: passed on to the teams, no rule of ours depends on them
      emit(command, command_needs_team(command) ? team : kBothTeams, nullptr, why);
      return std::nullopt;
  }
}

}  // namespace midsize::referee
