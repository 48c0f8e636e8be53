#pragma once
/// `midsize-replay eval`: what a recorded match says about its robots'
/// beliefs and their team's coordination, measured against the recorded
/// true state (docs/recording.md, "Evaluation").

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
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
  /// From the oracle's report (`midsize-replay oracle`), when one is joined
  /// in (add_oracle): of the field players' decisions at its sampled
  /// cycles, the share that named the robot whose rolled-out approach was
  /// quickest (within the report's tie); -1 without a report.
  double quickest_rate = -1.0;
  std::uint64_t quickest_decisions = 0, quickest_ties = 0;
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

/// Possession as the referee judges it, world frame by world frame: the one
/// robot touching the ball in the last physics step of a cycle holds it,
/// and keeps it through contact gaps up to `gap_s`; two touching contest
/// it. The ball is free in running play when nobody touches or holds it.
/// What eval, the oracle and match series count by.
class Possession {
 public:
  explicit Possession(double gap_s) : gap_s_(gap_s) {}
  void add(const v1::WorldFrame& frame);
  /// The index (into the frame's robots) of the robot holding the ball, or -1.
  int holder() const { return holder_; }
  int touching() const { return touching_; }  // robots touching the ball this cycle
  std::uint64_t touching_mask() const { return mask_; }  // bit k: robot k of the frame (k < 64)
  bool running() const { return running_; }    // the referee's play is running
  bool free_ball() const { return running_ && touching_ == 0 && holder_ < 0; }

 private:
  double gap_s_;
  int holder_ = -1, touching_ = 0;
  std::uint64_t mask_ = 0;
  double last_touch_s_ = -1e9;
  bool running_ = false;
};

/// One pass over the log.
MatchEvaluation evaluate(wire::LogReader& log);
/// Where the oracle's report of a recording goes and where eval looks for it:
/// beside it, "X.mslog" -> "X.oracle.json".
std::string oracle_report_path(const std::string& log_path);
/// Joins the oracle's report of this recording in (each team's
/// quickest_rate). The problem in words when `report` is not an oracle
/// report or is one of another recording (its identity differs from
/// recording_identity(log)).
std::optional<std::string> add_oracle(MatchEvaluation& e, const nlohmann::json& report,
                                      const nlohmann::json& identity);

/// The report as JSON (`eval --json`): the keys docs/recording.md lists.
nlohmann::json to_json(const MatchEvaluation& e);
/// The report for people.
std::string to_text(const MatchEvaluation& e);

}  // namespace midsize::replay
