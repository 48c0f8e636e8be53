#pragma once
/// A midsize bot: the belief state, the radio, the team's plan and a Brain
/// that selects the robot's actions — run over any client::Transport (TCP
/// to midsize-server, or InProcessMatch). Write a new bot by implementing
/// Brain (see docs/bots.md and examples/minimal_bot.cpp).

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "midsize/agents/belief.hpp"
#include "midsize/agents/radio.hpp"
#include "midsize/agents/team.hpp"
#include "midsize/client/connection.hpp"
#include "midsize/v1/midsize.pb.h"
#include "midsize/v1/team.pb.h"

namespace midsize::agents {

/// What a robot does this cycle: motor set-points, kicker, camera pan.
struct Action {
  double v_mps = 0;
  double omega_radps = 0;
  double kick_speed_mps = 0;  // > 0 fires the kicker
  double pan_rad = 0;         // camera pan relative to the heading (pan-unit types)
};

/// Everything a Brain may decide on; sim time only (`belief.now_s()`).
struct Situation {
  const BeliefState& belief;
  const Roster& roster;
  const Coordination& coordination;
  const Plan& plan;
  const v1::Percept& percept;  // the raw percept (ranges, camera pan, referee)
};

class Brain {
 public:
  virtual ~Brain() = default;
  /// The robot's action for this cycle. The plan's referee rules are
  /// enforced after it (a robot told to stand still stands still; no kick
  /// when the team may not touch the ball).
  virtual Action act(const Situation& situation) = 0;
  /// What it adds to this cycle's telemetry about its own decision (the
  /// refined approach's subgoal); nothing unless overridden.
  virtual void fill(v1::Telemetry&) const {}
};

struct BotOptions {
  SensorModel sensors;
  bool radio = true;              // send and hear SharedBelief messages
  double radio_interval_s = 0.1;  // the match's radio.min_interval_s
  bool telemetry = true;          // attach Telemetry to every Command
  std::string time_model = "learned";  // the coordination's utility: one of time_model_names()
  std::string coordination = "common-ground";  // who goes for the ball: one of strategy_names()
  // judge every strategy with every time model each cycle and record it in
  // the telemetry (Telemetry.would_go); off by default: it costs about three
  // times the bot's own coordination (docs/bots.md)
  bool record_strategies = false;
  // an experiment's knob (Fig. 7.9): noise on this robot's estimates of its
  // teammates as the implicit strategies judge them (Coordinator::set_estimate_noise)
  double teammate_estimate_noise = 0;  // sigma: m for x and y, rad for the heading
  std::uint64_t teammate_estimate_noise_seed = 0;
  // the seed's Q5: predict that coordination may fail and fall back on the
  // locker-room agreement (Coordinator::set_failure_prediction); null: never
  std::shared_ptr<const FailurePredictor> failure_prediction;
};

/// One robot's mind across cycles; usable in-process without a transport.
class Bot {
 public:
  using BrainFactory = std::function<std::unique_ptr<Brain>(const Roster&)>;
  Bot(const v1::Welcome& welcome, const BrainFactory& brain, BotOptions options = {});
  // its parts refer to its roster: a Bot stays where it was made
  Bot(const Bot&) = delete;
  Bot& operator=(const Bot&) = delete;
  /// The answer to one percept.
  v1::Command step(const v1::Percept& percept);

  const Roster& roster() const { return roster_; }
  const BeliefState& belief() const { return belief_; }
  const RadioCounters& radio() const { return inbox_.counters(); }
  std::uint64_t radio_bytes_sent() const { return radio_bytes_; }
  const Plan& last_plan() const { return plan_; }
  const Coordination& last_coordination() const { return coordination_; }
  /// What every strategy and time model would have done this cycle (with
  /// BotOptions::record_strategies; else empty).
  const WouldGo& last_would_go() const { return would_go_; }

 private:
  Roster roster_;
  BotOptions options_;
  BeliefState belief_;
  BeliefState perception_only_;  // the same percepts without the radio (implicit-no-comm)
  RadioInbox inbox_;
  TeamPlay team_;
  std::unique_ptr<Brain> brain_;
  Plan plan_;
  Coordination coordination_;
  WouldGo would_go_;
  std::uint32_t sequence_ = 0;
  std::uint32_t session_ms_ = 0;  // sim time this bot joined at: a restarted one sends a later one
  double last_sent_s_ = -1e9;
  std::uint64_t radio_bytes_ = 0;
};

/// How a bot program reaches its match and what it does when the link fails.
struct RunOptions {
  client::AgentIdentity who;
  BotOptions bot;
  int max_connect_attempts = 8;  // per (re)connection, with doubling back-off
  std::chrono::milliseconds first_backoff{100};
  std::chrono::milliseconds percept_timeout{30000};  // no percept this long: the server is gone
  /// Lines for people ("joined …", "joined again …"); may be empty.
  std::function<void(const std::string&)> report;
};

struct RunResult {
  int exit_code = 0;  // 0 played to the end; 1 refused by the server; 2 its token, robot or type wrong; 3 lost the server
  std::string message;
  std::uint64_t cycles = 0, reconnects = 0;
  RadioCounters radio;
};

/// Joins with `who`, plays until the match ends, rejoins a dropped
/// connection with back-off. A refusal by the server ends it at once with
/// the server's reason.
RunResult run(client::Transport& transport, const Bot::BrainFactory& brain,
              const RunOptions& options);

}  // namespace midsize::agents
