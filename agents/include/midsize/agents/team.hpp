#pragma once
/// Team play shared by every midsize bot, whatever its type: who is on the
/// team (from the Welcome), implicit coordination of ball interception
/// (the seed's Ch. 7), roles, and what the referee allows.
///
/// Coordination decides on common ground: for every field player it uses
/// that player's latest radio message sent before this cycle — its own
/// included — and a team ball fused from those messages in player-number
/// order. With a working radio every robot of a team computes from the
/// same numbers and reaches the same verdict; without it each robot falls
/// back on its own belief.
///
/// Tie-break (the team's locker-room agreement): within `margin_s` of the
/// smallest predicted time, the current interceptor keeps the ball; when
/// it is not among them, the higher player number goes.

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <array>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "midsize/agents/action_models.hpp"
#include "midsize/agents/belief.hpp"
#include "midsize/agents/failure_prediction.hpp"
#include "midsize/agents/time_model.hpp"
#include "midsize/v1/midsize.pb.h"
#include "midsize/v1/team.pb.h"

namespace midsize::agents {

struct Teammate {
  std::uint32_t number = 0;
  v1::RobotTypeParams type;
  MotionLimits limits;
};

/// The team as the Welcome describes it, and the field it plays on.
struct Roster {
  std::uint32_t team = 0, number = 0;
  std::map<std::uint32_t, Teammate> members;  // by number, the robot itself included
  std::uint32_t goalie = 0;  // the lowest number, as in the default formation; 0: none (goalie: none)
  v1::FieldGeometry field;
  double ball_radius_m = 0.11;
  double cycle_s = 0.05;

  /// Throws std::invalid_argument when the Welcome names a type it does not describe.
  static Roster of(const v1::Welcome& welcome);
  const Teammate& me() const { return members.at(number); }
  std::set<std::uint32_t> others() const;
  std::vector<std::uint32_t> field_players() const;
  /// +1 when the team attacks +x (team 0), -1 otherwise.
  double attack_sign() const { return team == 0 ? 1.0 : -1.0; }
  Eigen::Vector2d own_goal() const { return {-attack_sign() * field.length_m() / 2, 0.0}; }
  Eigen::Vector2d opponent_goal() const { return {attack_sign() * field.length_m() / 2, 0.0}; }
  bool in_own_penalty_area(const Eigen::Vector2d& p) const;
  /// `p` moved inside the field lines by `margin_m`.
  Eigen::Vector2d inside(const Eigen::Vector2d& p, double margin_m = 0.3) const;
};

struct Coordination {
  bool ball_known = false;
  Eigen::Vector2d ball = Eigen::Vector2d::Zero();  // the team ball, m
  Eigen::Vector2d ball_velocity = Eigen::Vector2d::Zero();
  std::vector<Candidate> times;   // every field player that could be judged, in number order
  std::uint32_t interceptor = 0;  // 0: nobody (no ball known)
  bool common_ground = false;     // every field player's time came from the radio
  bool ball_lost = false;  // nobody knows the ball now: `ball` is where the team last knew it
  // the robot's failure predictor said this choice may fail, and the
  // locker-room agreement chose instead (Coordinator::set_failure_prediction)
  bool failure_predicted = false;
};

/// How a robot decides who goes for the ball (docs/bots.md; the seed's
/// Ch. 7.4.2, Fig. 7.12, plus midsize's common ground).
enum class Strategy : std::uint8_t {
  kCommonGround,         // everyone's latest message and a team ball fused from them: on a
                         // perfect radio every robot computes from the same numbers
  kExplicit,             // each robot sends its own time; it goes when its own is the best it heard
  kImplicitNoComm,       // every time from what the robot itself perceives, no radio
  kImplicitSharedBelief  // its own time from its belief; each teammate's from its (fused) belief
                         // of that teammate: its own sight, else the teammate's latest message
};
inline constexpr int kStrategyCount = 4;
/// The names `--coordination` takes, in Strategy order.
const std::vector<std::string>& strategy_names();
std::optional<Strategy> strategy_named(std::string_view name);

/// What a robot knows, as every strategy needs it: its belief (own percepts
/// and the radio) and the same percepts without the radio.
struct Knowledge {
  const BeliefState& belief;
  const BeliefState& perception_only;
};

/// What every strategy with every time model would have this robot do
/// (Telemetry.would_go): bit 4·strategy + model, models in
/// time_model_names() order.
struct WouldGo {
  std::uint32_t go = 0;      // the pairs that name this robot the interceptor
  std::uint32_t judged = 0;  // the pairs that could be judged (a missing learned model cannot)
  // whom each pair names (0: nobody), by bit: what an in-process experiment
  // reads to judge agreement and "the quickest"; not sent in the telemetry
  std::array<std::uint32_t, 4 * kStrategyCount> named{};
  static int bit(Strategy s, int model) { return 4 * static_cast<int>(s) + model; }
};

class Coordinator {
 public:
  explicit Coordinator(const Roster& roster, double margin_s = 0.15, double timeout_s = 1.0, int dwell_cycles = 10)
      : roster_(roster), margin_s_(margin_s), timeout_s_(timeout_s), dwell_cycles_(dwell_cycles) {}
  /// The robot's own message, as it went out at `sent_s`.
  void sent(const v1::SharedBelief& message, double sent_s) { remember(message, sent_s); }
  /// A teammate's accepted message.
  void heard(const v1::SharedBelief& message, double sent_s) { remember(message, sent_s); }
  /// The team ball and every field player's predicted time to it, on common
  /// ground; nobody chosen yet. `ball_at`: where the ball is known to be (the
  /// referee's spot at a set piece).
  Coordination assess(const BeliefState& belief,
                      const std::optional<Eigen::Vector2d>& ball_at = std::nullopt);
  /// The same by the robot's strategy (`set_strategy`) and time model.
  Coordination assess(const Knowledge& knowledge, const std::optional<Eigen::Vector2d>& ball_at);
  /// Every field player's time as `strategy` sees it with `models`; nobody chosen.
  Coordination assess(Strategy strategy, const TeamTimeModels& models, const Knowledge& knowledge,
                      const std::optional<Eigen::Vector2d>& ball_at);
  /// Chooses the interceptor among the assessed players not `excluded` (a set
  /// piece's kicker after its kick): the fastest, the current one while it is
  /// within the margin of the fastest, ties to the higher number. On common
  /// ground a current interceptor still eligible gives way only once it has
  /// been beaten for `dwell_cycles` decisions in a row: a learned model's
  /// prediction jumps where the robot crosses a leaf's border, and without
  /// that the team changes its mind several times a second (docs/bots.md).
  /// Every robot keeps the same memory there, from the same numbers; the
  /// other strategies judge from beliefs that differ, where memories of
  /// their own would part, and choose afresh — unless the
  /// failure predictor (if set) predicts that this may fail: then the higher
  /// number of the two best.
  void choose(Coordination& c, const std::set<std::uint32_t>& excluded = {});
  /// Every strategy with every time model of `set_all_time_models`, each
  /// with its own tie-break memory: whom each would name, as bits.
  WouldGo would_go(const Knowledge& knowledge, const std::set<std::uint32_t>& excluded,
                   const std::optional<Eigen::Vector2d>& ball_at);
  /// This robot's own time to the ball under each model of
  /// `set_all_time_models` (ms, at least 1; 0: no such model) — its radio
  /// message's approach_times_ms; empty when it knows no ball.
  std::vector<std::uint32_t> own_times_ms(const BeliefState& belief) const;
  /// assess, then choose.
  Coordination decide(const BeliefState& belief, const std::set<std::uint32_t>& excluded = {},
                      const std::optional<Eigen::Vector2d>& ball_at = std::nullopt) {
    Coordination c = assess(belief, ball_at);
    choose(c, excluded);
    return c;
  }
  void forget_interceptor() { previous_ = {}; }
  /// With the radio (the default), a teammate silent beyond the radio timeout
  /// is no candidate even when it is seen: a dead or cut-off robot standing
  /// near play would be named interceptor and never go. Without the radio,
  /// what the robot sees is all it has.
  void set_radio(bool on) { radio_ = on; }
  /// The utility every field player's time comes from (`--time-model`;
  /// the analytic model unless set).
  void set_time_models(std::shared_ptr<const TeamTimeModels> models) { time_models_ = std::move(models); }
  const TeamTimeModels& time_models() const { return *time_models_; }
  /// One per name of time_model_names(), in that order; null where a model
  /// could not be had (a type without a learned model).
  void set_all_time_models(std::vector<std::shared_ptr<const TeamTimeModels>> models) {
    all_models_ = std::move(models);
  }
  void set_strategy(Strategy strategy) { strategy_ = strategy; }
  /// The seed's Q5 fallback for the robot's own choice (not the record of
  /// what the other strategies would do); null: none (the default).
  void set_failure_prediction(std::shared_ptr<const FailurePredictor> predictor) {
    failure_prediction_ = std::move(predictor);
  }
  Strategy strategy() const { return strategy_; }
  /// An experiment's knob (the seed's Fig. 7.9): Gaussian noise of `sigma`
  /// added to this robot's estimate of every teammate it judges (x and y in
  /// metres, the heading in radians, the same number), drawn afresh each
  /// time from `seed`'s stream in teammate-number order. The implicit
  /// strategies judge teammates; explicit and common ground take their word.
  void set_estimate_noise(double sigma, std::uint64_t seed) {
    noise_sigma_m_ = sigma;
    noise_ = NoiseStream(seed);
  }

 private:
  struct Heard {
    v1::SharedBelief message;
    double sent_s = 0;
  };
  void remember(const v1::SharedBelief& message, double sent_s);
  /// Each field player's latest message sent before now and within the timeout.
  std::map<std::uint32_t, const v1::SharedBelief*> latest_heard(double now) const;
  Coordination common_ground(const TeamTimeModels& models, const BeliefState& belief,
                             const std::optional<Eigen::Vector2d>& ball_at);
  /// A tie-break memory: the current interceptor, and the challenger that
  /// would replace it with how many decisions in a row it has.
  struct Memory {
    std::uint32_t interceptor = 0, challenger = 0;
    int challenger_cycles = 0;
  };
  void choose(Coordination& c, const std::set<std::uint32_t>& excluded, Memory& memory, bool dwell) const;
  /// Whom a strategy other than common ground judges, and from what: the
  /// ball, the motions it puts into a time model (in number order), and the
  /// teammates whose own word it takes (explicit).
  struct Subjects {
    Coordination base;
    std::vector<std::pair<std::uint32_t, RobotMotion>> judged;
    std::vector<std::pair<std::uint32_t, const v1::SharedBelief*>> told;
  };
  Subjects subjects(Strategy strategy, const Knowledge& knowledge,
                    const std::optional<Eigen::Vector2d>& ball_at) const;
  Coordination judge(const Subjects& subjects, const TeamTimeModels& models) const;
  // splitmix64 and Box–Muller, so the draws do not depend on the standard library
  class NoiseStream {
   public:
    explicit NoiseStream(std::uint64_t seed = 0) : state_(seed) {}
    double normal() {
      const double u1 = (static_cast<double>(next() >> 11) + 0.5) * 0x1.0p-53;
      const double u2 = static_cast<double>(next() >> 11) * 0x1.0p-53;
      return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * 3.14159265358979323846 * u2);
    }

   private:
    std::uint64_t next() {
      std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ULL);
      z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
      z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
      return z ^ (z >> 31);
    }
    std::uint64_t state_;
  };
  const Roster& roster_;
  double margin_s_, timeout_s_;
  int dwell_cycles_;
  bool radio_ = true;
  double noise_sigma_m_ = 0;
  mutable NoiseStream noise_;
  std::shared_ptr<const TeamTimeModels> time_models_ = std::make_shared<TeamTimeModels>();
  std::vector<std::shared_ptr<const TeamTimeModels>> all_models_;
  std::shared_ptr<const FailurePredictor> failure_prediction_;
  Strategy strategy_ = Strategy::kCommonGround;
  std::array<Memory, 4 * kStrategyCount> previous_by_pair_{};  // would_go's tie-break memories
  std::map<std::uint32_t, std::vector<Heard>> heard_;  // the last few per sender
  Memory previous_;
  std::optional<Eigen::Vector2d> last_ball_;  // the team ball when it was last known
  double last_ball_s_ = -1e9;
};

/// A way point round the robots on the straight way from `from` to `to`:
/// `to` itself when nothing within `clearance_m` is in the way, else a point
/// beside the nearest blocking robot, on the side nearer the straight line.
Eigen::Vector2d way_point(const Eigen::Vector2d& from, const Eigen::Vector2d& to,
                          const std::vector<Eigen::Vector2d>& robots, double clearance_m = 0.6);
/// Every other robot this one believes in (teammates and opponents), field frame.
std::vector<Eigen::Vector2d> obstacles(const BeliefState& belief);

/// How far off its target a kick may point: a pass 0.2 rad, a shot as much
/// as keeps it within 0.3 m of the target point at `range_m`.
double aim_tolerance_rad(double range_m, bool pass);

enum class Role { kGoalie, kInterceptor, kDefender, kSupporter };
const char* role_name(Role role);

/// What the referee allows a robot of this team now.
struct RefereeRules {
  bool stand_still = false;                        // STOP, before the match, half time, after it
  bool set_piece = false;                          // preparing or ready
  bool ours = false;                               // the set piece is for this team (or for both)
  bool may_kick = true;                            // this team may touch the ball now
  Eigen::Vector2d spot = Eigen::Vector2d::Zero();  // where the ball is played from
  double keep_away_m = 0;      // distance every robot but our kicker keeps from the spot
  bool own_half_only = false;  // kick-off
  v1::RefereeCommand command = v1::REFEREE_COMMAND_NONE;
  static RefereeRules of(const v1::RefereeState& referee, const Roster& roster);
};

/// A robot's part in the team's play this cycle, from which each bot selects its own actions.
struct Plan {
  Role role = Role::kSupporter;
  v1::Intention intention = v1::INTENTION_IDLE;
  bool kicker = false;                               // this robot takes our set piece
  Eigen::Vector2d target = Eigen::Vector2d::Zero();  // where the team wants it (field frame, m)
  double target_heading_rad = 0;
  Eigen::Vector2d kick_target = Eigen::Vector2d::Zero();  // where a kick should go
  double kick_speed_mps = 0;                              // how hard (0: a shot at full strength)
  RefereeRules rules;
};

/// Turns coordination and the referee's state into this robot's plan; keeps
/// the few things a team must remember across cycles (who took a set piece).
class TeamPlay {
 public:
  explicit TeamPlay(const Roster& roster) : roster_(roster), coordinator_(roster) {}
  Coordinator& coordinator() { return coordinator_; }
  /// One cycle: the coordination (for telemetry) and this robot's plan.
  Plan plan(const BeliefState& belief, const v1::RefereeState& referee, Coordination& coordination) {
    return plan(Knowledge{belief, belief}, referee, coordination);
  }
  /// The same by the coordinator's strategy; with `would_go`, also what every
  /// strategy and time model would have had this robot do.
  Plan plan(const Knowledge& knowledge, const v1::RefereeState& referee, Coordination& coordination,
            WouldGo* would_go = nullptr);
  /// `p` moved to where the rules allow this robot (outside the keep-away disc, own half).
  Eigen::Vector2d legal(const Eigen::Vector2d& p, const RefereeRules& rules, bool goalie) const;

 private:
  const Roster& roster_;
  Coordinator coordinator_;
  std::uint32_t set_piece_kicker_ = 0;
  Eigen::Vector2d set_piece_spot_ = Eigen::Vector2d::Zero();
  double set_piece_started_s_ = -1e9;
  bool was_ready_ = false;
  v1::RefereeCommand set_piece_command_ = v1::REFEREE_COMMAND_NONE;
  v1::RefereeCommand announced_ = v1::REFEREE_COMMAND_NONE;  // the set piece being prepared
  std::optional<Eigen::Vector2d> kick_to_;  // where our set piece's pass goes, chosen once
  bool kicker_in_place_ = false;
};

}  // namespace midsize::agents
