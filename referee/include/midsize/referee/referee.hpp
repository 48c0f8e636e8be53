#pragma once
/// The automatic referee: MSL rules and game flow over the simulation core.
///
/// The referee watches the world after every physics step (match::MatchCore
/// calls after_step), decides stoppages and restarts, places the ball for a
/// restart, and explains every decision in an Event. Manual commands from an
/// operator go through manual(). Everything runs on simulation time.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "midsize/sim/match_model.hpp"
#include "midsize/sim/simulation.hpp"

namespace midsize::referee {

/// Referee commands, named as in the MSL RefBox 2020 protocol.
enum class Command : std::uint8_t {
  kNone,
  kStart,
  kStop,
  kDropBall,
  kHalfTime,
  kEndGame,
  kGameOver,
  kPark,
  kFirstHalf,
  kSecondHalf,
  kReset,
  kWelcome,
  kKickoff,
  kFreekick,
  kGoalkick,
  kThrowin,
  kCorner,
  kPenalty,
  kGoal,
  kSubgoal,
  kRepair,
  kRepairEnd,
  kYellowCard,
  kDoubleYellow,
  kRedCard,
};

/// The RefBox name ("KICKOFF", "DROP_BALL", ...); kNone is "".
std::string_view command_name(Command c);
/// The command a RefBox name stands for; GAME_OVER is read as GAMEOVER.
std::optional<Command> command_from_name(std::string_view name);
/// Commands that name one team (KICKOFF, GOAL, ...).
bool command_needs_team(Command c);

enum class Phase : std::uint8_t { kPreGame, kFirstHalf, kHalfTime, kSecondHalf, kEnded };
std::string_view phase_name(Phase p);

/// Where play stands within a half.
enum class Play : std::uint8_t {
  kStopped,    // STOP given; a restart follows after restart_delay_s
  kPreparing,  // a set piece is announced; waiting for the distances
  kReady,      // START given; waiting for the attacking team's kick
  kRunning,    // the ball is in play
};
std::string_view play_name(Play p);

constexpr int kBothTeams = -1;

/// One decision, with what led to it in words.
struct Event {
  double time_s = 0.0;               // sim time
  Command command = Command::kNone;  // kNone: a decision without a command (e.g. play on)
  int team = kBothTeams;             // TeamId value the command is for, or kBothTeams
  bool has_position = false;
  sim::Vec2 position;  // the designated ball position, field frame, m
  std::string reason;
  bool proposal = false;  // passive mode: what the referee would have done
};

/// What every robot is told each cycle.
struct State {
  Phase phase = Phase::kPreGame;
  Play play = Play::kStopped;
  Command command = Command::kNone;  // the last command given
  // the team and spot of the last command that named them; START keeps the
  // set piece's, so robots know who kicks from where until it is taken
  int target_team = kBothTeams;
  bool has_position = false;
  sim::Vec2 designated_position;       // where the ball is to be played from, m
  double set_piece_time_left_s = 0.0;  // preparing: until START; ready: until play on
  int score[2] = {0, 0};
  double half_time_left_s = 0.0;
};

class Referee {
 public:
  /// The model must outlive the referee. The coin toss is seeded from the match seed.
  explicit Referee(const sim::MatchModel& model);

  /// Pre-game ends: first half, kick-off by the team the coin toss picked.
  void start(sim::Simulation& sim);

  /// Judges the world after one physics step; may place the ball for a restart.
  void after_step(sim::Simulation& sim);

  /// An operator's command; the refusal in words when it contradicts the
  /// state of play (it is then not applied).
  std::optional<std::string> manual(sim::Simulation& sim, Command command, int team);

  const State& state() const { return state_; }
  bool game_over() const { return state_.phase == Phase::kEnded; }

  /// The events since the last call, in order.
  std::vector<Event> take_events();

  /// The first robot breaking the distance rule of the set piece in force,
  /// in words; nullopt when every robot keeps its distance.
  std::optional<std::string> distance_violation(const sim::WorldState& world) const;

 private:
  struct Restart {
    Command command = Command::kNone;
    int team = kBothTeams;
    sim::Vec2 position;
  };

  void decide_stop(sim::Simulation& sim, const Restart& restart, const std::string& reason);
  void announce(sim::Simulation& sim, Restart restart, const std::string& reason);
  void give_start(const std::string& reason);
  void begin_half(sim::Simulation& sim, Phase half, int kickoff_team, const std::string& reason);
  void end_half();
  void watch_running(sim::Simulation& sim);
  void watch_possession(const sim::WorldState& w);
  void emit(Command c, int team, const sim::Vec2* position, const std::string& reason);
  /// Passive mode: logs what the referee would have done, once per `key`.
  void propose(Command c, int team, const sim::Vec2* position, const std::string& reason,
               const std::string& key);
  bool decides() const { return model_.referee.mode == sim::RefereeMode::kActive; }

  sim::Vec2 restart_spot(sim::Vec2 near) const;
  /// Where the foul was, or the restart spot when that lies in a penalty area.
  sim::Vec2 free_kick_spot(sim::Vec2 foul) const;
  sim::Vec2 corner_spot(sim::Vec2 near) const;
  sim::Vec2 inside_field(sim::Vec2 p, double inset_m) const;
  bool in_penalty_area(sim::Vec2 p, int team) const;
  int team_of(int robot) const;
  std::string robot_name(int robot) const;

  const sim::MatchModel& model_;
  State state_;
  std::vector<Event> events_;
  std::string last_proposal_;  // passive: the same proposal is logged once

  double now_s_ = 0.0;
  double half_started_s_ = 0.0;
  double phase_deadline_s_ = 0.0;  // half time: when the second half starts
  double play_deadline_s_ = 0.0;   // stopped: restart; preparing: forced START; ready: play on
  int first_kickoff_team_ = 0;
  Restart pending_;    // the restart a STOP leads to
  Restart set_piece_;  // the set piece announced or in progress

  // after a set piece: who took it and whether the ball may score yet
  bool restricted_ = false;  // a goal needs a touch by a second attacker
  int kicker_ = -1;
  bool kick_travelled_ = false;
  bool kicker_released_ = false;  // the kicker has let go of the ball since it kicked

  // stuck game and ball holding
  sim::Vec2 stuck_anchor_;
  double stuck_since_s_ = 0.0;
  int possessor_ = -1;
  double possession_last_touch_s_ = 0.0;
  sim::Vec2 possession_taken_at_;
};

}  // namespace midsize::referee
