#pragma once
/// `midsize-replay eval`: what a recorded match says about its robots'
/// beliefs and their team's coordination, measured against the recorded
/// true state (docs/recording.md, "Evaluation").

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "midsize/groundtruth/evaluation.hpp"
#include "midsize/replay/analysis.hpp"
#include "midsize/wire/log.hpp"

namespace midsize::replay {

struct RobotEvaluation {
  std::uint32_t team = 0, number = 0;
  std::string type;
  std::uint64_t telemetry_cycles = 0;  // commands that carried readable telemetry
  std::uint64_t telemetry_unreadable = 0;
  // own pose belief against the true pose of the percept's cycle
  double loc_err_mean_m = 0.0, loc_err_p95_m = 0.0;
  double heading_err_mean_deg = 0.0, heading_err_p95_deg = 0.0;
  // ball belief (when the bot says it knows where the ball is) against the true ball
  std::uint64_t ball_belief_cycles = 0;
  double ball_err_mean_m = 0.0, ball_err_p95_m = 0.0;
  double possession_s = 0.0;  // the robot held the ball (see docs/recording.md)
};

struct TeamEvaluation {
  std::string name;
  /// Running-play cycles with the ball free in which at least one robot of
  /// the team reported telemetry: the base of the four rates below.
  std::uint64_t free_ball_cycles = 0;
  double interceptors_0_rate = 0.0;      // no robot intends to go for the ball
  double single_interceptor_rate = 0.0;  // exactly one does
  double interceptors_2plus_rate = 0.0;  // two or more do
  double agreement_rate = 0.0;           // every reporting robot names the same interceptor
  /// How often the one robot going for a free ball changes to another, per
  /// minute of free-ball play: a team that keeps changing its mind wastes
  /// its approaches (cycles with none or several going are skipped over).
  double interceptor_switches_per_min = 0.0;
  double possession_s = 0.0;
  // the team radio over the whole recording
  std::uint64_t radio_messages = 0;
  double radio_delivery_rate = 0.0;  // (message, teammate) pairs that arrived, of those sent
  double radio_bytes_per_s = 0.0;    // payload bytes sent per simulated second
};

struct EventLine {
  double sim_time_s = 0.0;
  std::uint64_t cycle = 0;
  std::string kind;
  std::string referee_command;  // referee decisions: STOP, KICKOFF, ...
  int team = -1;                // -1: no team
  std::uint32_t number = 0;
  std::string text;
};

struct MatchEvaluation {
  LogSummary summary;
  std::vector<EventLine> events;
  std::vector<RobotEvaluation> robots;  // in the match file's order
  TeamEvaluation teams[2];
  std::uint64_t detection_frames = 0;  // ground-truth camera frames in the log
  groundtruth::Accuracy groundtruth;   // their accuracy against the state they were taken at
};

/// One pass over the log.
MatchEvaluation evaluate(wire::LogReader& log);

/// The report as JSON (`eval --json`): the keys docs/recording.md lists.
nlohmann::json to_json(const MatchEvaluation& e);
/// The report for people.
std::string to_text(const MatchEvaluation& e);

}  // namespace midsize::replay
