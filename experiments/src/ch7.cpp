#include "midsize/experiments/ch7.hpp"

#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <memory>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>
#include <thread>

#include "detail/draws.hpp"
#include "detail/lab.hpp"
#include "detail/plot.hpp"
#include "detail/rollout.hpp"
#include "detail/shards.hpp"
#include "detail/wilson.hpp"
#include "midsize/agents/action_models.hpp"
#include "midsize/agents/agilo.hpp"
#include "midsize/agents/bot.hpp"
#include "midsize/agents/failure_prediction.hpp"
#include "midsize/agents/match.hpp"
#include "midsize/agents/sparrow.hpp"
#include "midsize/models/dataset.hpp"
#include "midsize/models/decision_tree.hpp"
#include "midsize/sim/match_loader.hpp"
#include "midsize/sim/simulation.hpp"
#include "midsize/wire/convert.hpp"

namespace midsize::experiments {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;
constexpr double kPi = std::numbers::pi;
constexpr int kPairs = 4 * agents::kStrategyCount;  // every strategy with every time model
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kClearance_m = 1.0;  // robots start this far from each other and from the ball
constexpr double kInset_m = 0.5;      // and this far inside the field lines

// The seed's Table 7.1 (p. 120): shared belief, three AGILO / AGILO + Sparrow.
struct SeedCell {
  double agree, quickest;
};
const std::map<std::string, SeedCell> kSeedModel = {{"homogeneous", {0.99, 0.96}}, {"mixed", {0.96, 0.92}}};
const std::map<std::string, SeedCell> kSeedDistance = {{"homogeneous", {0.99, 0.81}}, {"mixed", {0.95, 0.68}}};

// a seed figure of a team (agreement or "quickest"), when the seed has the team
std::optional<double> seed_share(const std::map<std::string, SeedCell>& table, const std::string& team, bool agree) {
  const auto it = table.find(team);
  if (it == table.end()) return std::nullopt;
  return agree ? it->second.agree : it->second.quickest;
}

std::string match_file_of(const std::string& team) {
  if (team == "homogeneous") return "ch7-homogeneous";
  if (team == "mixed") return "ch7-mixed";
  if (team == "mixed_2_1") return "ch7-mixed-2-1";
  return "";
}

// what every (strategy, time model) pair decided, summed over samples
struct PairCounts {
  std::uint64_t samples = 0;  // every robot could judge
  std::uint64_t agree = 0;    // every robot named the same interceptor
  std::uint64_t some_named_nobody = 0;  // a disagreement in which a robot named nobody (it knew no ball)
  std::array<std::uint64_t, 5> going{};  // robots naming themselves: 0, 1, 2, 3, 4+
  std::uint64_t decisions = 0;  // static: robot decisions judged against the roll-outs
  std::uint64_t correct = 0;    // named a robot whose measured time is within the tie of the quickest
  std::uint64_t ties = 0;       // of those, another robot was within the tie of the named one
  void add(const PairCounts& o) {
    samples += o.samples;
    agree += o.agree;
    some_named_nobody += o.some_named_nobody;
    for (std::size_t k = 0; k < going.size(); ++k) going[k] += o.going[k];
    decisions += o.decisions;
    correct += o.correct;
    ties += o.ties;
  }
};

struct UnitResult {
  std::array<PairCounts, kPairs> pairs{};
  double abs_error_sum_s = 0;  // the playing pair's predicted times against the roll-outs
  std::uint64_t predictions = 0;
  std::uint64_t unreachable = 0;  // roll-outs that timed out
  std::uint64_t unmeasurable = 0;  // static configurations nobody reached the ball in
  std::uint64_t ball_unknown = 0;  // samples (configurations) in which no robot knew the ball: not judged
  double ceiling_sum = 0;          // the likeliest quickest robot's share of the repeated roll-outs
  std::uint64_t ceiling_n = 0;
  double sim_s = 0;
  std::string csv;  // static: one row per robot
  // dynamic: what the robots really decided (their own strategy and time
  // model, and the failure fallback when it is on), sample by sample
  std::array<std::uint64_t, 5> acted_going{};  // robots going: 0, 1, 2, 3, 4+ (samples some robot knows the ball in)
  std::uint64_t acted_samples = 0, acted_fallbacks = 0;  // samples; robot decisions made by the fallback
  // Q5's examples: per sample and robot that knows the ball, that robot's
  // FailurePredictor::features, then 1 when exactly one robot went, else 0
  std::vector<double> failure_rows;
  void add(const UnitResult& o) {
    for (std::size_t k = 0; k < pairs.size(); ++k) pairs[k].add(o.pairs[k]);
    abs_error_sum_s += o.abs_error_sum_s;
    predictions += o.predictions;
    unreachable += o.unreachable;
    unmeasurable += o.unmeasurable;
    ball_unknown += o.ball_unknown;
    ceiling_sum += o.ceiling_sum;
    ceiling_n += o.ceiling_n;
    sim_s += o.sim_s;
    csv += o.csv;
    for (std::size_t k = 0; k < acted_going.size(); ++k) acted_going[k] += o.acted_going[k];
    acted_samples += o.acted_samples;
    acted_fallbacks += o.acted_fallbacks;
    failure_rows.insert(failure_rows.end(), o.failure_rows.begin(), o.failure_rows.end());
  }
};

// A unit's result as it is kept in units.jsonl: every run reads its units
// back through this, so a merged run is the whole run byte for byte.
json unit_json(const UnitResult& r) {
  json pairs = json::array();
  for (const PairCounts& c : r.pairs)
    pairs.push_back({c.samples, c.agree, c.some_named_nobody, c.going, c.decisions, c.correct, c.ties});
  return {{"pairs", pairs},
          {"abs_error_sum_s", r.abs_error_sum_s},
          {"predictions", r.predictions},
          {"unreachable", r.unreachable},
          {"unmeasurable", r.unmeasurable},
          {"ball_unknown", r.ball_unknown},
          {"ceiling_sum", r.ceiling_sum},
          {"ceiling_n", r.ceiling_n},
          {"sim_s", r.sim_s},
          {"csv", r.csv},
          {"acted_going", r.acted_going},
          {"acted_samples", r.acted_samples},
          {"acted_fallbacks", r.acted_fallbacks},
          {"failure_rows", r.failure_rows}};
}

UnitResult unit_of(const json& j) {
  UnitResult r;
  const json& pairs = j.at("pairs");
  for (std::size_t k = 0; k < r.pairs.size() && k < pairs.size(); ++k) {
    const json& c = pairs[k];
    PairCounts& p = r.pairs[k];
    p.samples = c[0];
    p.agree = c[1];
    p.some_named_nobody = c[2];
    p.going = c[3].get<std::array<std::uint64_t, 5>>();
    p.decisions = c[4];
    p.correct = c[5];
    p.ties = c[6];
  }
  r.abs_error_sum_s = j.at("abs_error_sum_s");
  r.predictions = j.at("predictions");
  r.unreachable = j.at("unreachable");
  r.unmeasurable = j.at("unmeasurable");
  r.ball_unknown = j.at("ball_unknown");
  r.ceiling_sum = j.at("ceiling_sum");
  r.ceiling_n = j.at("ceiling_n");
  r.sim_s = j.at("sim_s");
  r.csv = j.at("csv");
  r.acted_going = j.at("acted_going").get<std::array<std::uint64_t, 5>>();
  r.acted_samples = j.at("acted_samples");
  r.acted_fallbacks = j.at("acted_fallbacks");
  r.failure_rows = j.at("failure_rows").get<std::vector<double>>();
  return r;
}

using detail::fnv;
using detail::hex;

// Everything that decides a unit's result: the options (not --jobs, not
// the output), this program (any change of the code), the shipped config
json options_json(const Ch7Options& o) {
  return {{"seed", o.seed},
          {"config_dir", o.config_dir},
          {"teams", o.teams},
          {"dynamic_s", o.dynamic_s},
          {"segment_s", o.segment_s},
          {"ball_replace_s", o.ball_replace_s},
          {"static_configurations", o.static_configurations},
          {"warm_up_s", o.warm_up_s},
          {"approach_timeout_s", o.approach_timeout_s},
          {"tie_s", o.tie_s},
          {"ceiling_configurations", o.ceiling_configurations},
          {"ceiling_repeats", o.ceiling_repeats},
          {"others_stand", o.others_stand},
          {"fig_7_9", o.fig_7_9},
          {"noise_sigmas_m", o.noise_sigmas_m},
          {"failure_prediction", o.failure_prediction},
          {"fallback_sigmas_m", o.fallback_sigmas_m},
          {"fallback_costs", o.fallback_costs},
          {"fig_7_12", o.fig_7_12},
          {"qualities", o.qualities},
          {"fovs_deg", o.fovs_deg},
          {"fig_7_12_seeds", o.fig_7_12_seeds},
          {"fig_7_12_cell_s", o.fig_7_12_cell_s},
          {"plots", o.plots}};
}

Ch7Options options_of(const json& j) {
  Ch7Options o;
  o.seed = j.at("seed");
  o.config_dir = j.at("config_dir");
  o.teams = j.at("teams").get<std::vector<std::string>>();
  o.dynamic_s = j.at("dynamic_s");
  o.segment_s = j.at("segment_s");
  o.ball_replace_s = j.at("ball_replace_s");
  o.static_configurations = j.at("static_configurations");
  o.warm_up_s = j.at("warm_up_s");
  o.approach_timeout_s = j.at("approach_timeout_s");
  o.tie_s = j.at("tie_s");
  o.ceiling_configurations = j.at("ceiling_configurations");
  o.ceiling_repeats = j.at("ceiling_repeats");
  o.others_stand = j.at("others_stand");
  o.fig_7_9 = j.at("fig_7_9");
  o.noise_sigmas_m = j.at("noise_sigmas_m").get<std::vector<double>>();
  o.failure_prediction = j.at("failure_prediction");
  o.fallback_sigmas_m = j.at("fallback_sigmas_m").get<std::vector<double>>();
  o.fallback_costs = j.at("fallback_costs").get<std::vector<double>>();
  o.fig_7_12 = j.at("fig_7_12");
  o.qualities = j.at("qualities").get<std::vector<double>>();
  o.fovs_deg = j.at("fovs_deg").get<std::vector<double>>();
  o.fig_7_12_seeds = j.at("fig_7_12_seeds");
  o.fig_7_12_cell_s = j.at("fig_7_12_cell_s");
  o.plots = j.at("plots");
  return o;
}

std::string fingerprint(const Ch7Options& o) { return detail::run_fingerprint(options_json(o).dump(), o.config_dir); }

// a brain that stands: the robot still perceives, talks and decides
class StandBrain final : public agents::Brain {
 public:
  agents::Action act(const agents::Situation&) override { return {}; }
};

// the dynamic experiment's navigation: to the goal it is given, from its
// own belief, with its type's own action (goToPose / goToPosition)
struct NavigationGoal {
  Eigen::Vector2d position = Eigen::Vector2d::Zero();
  double theta_rad = 0;
};
class NavigateBrain final : public agents::Brain {
 public:
  NavigateBrain(const agents::MotionLimits& limits, bool agilo, std::shared_ptr<const NavigationGoal> goal)
      : limits_(limits), agilo_(agilo), goal_(std::move(goal)) {}
  agents::Action act(const agents::Situation& s) override {
    const Eigen::Vector3d pose = s.belief.own_pose();
    if (agilo_) return agents::agilo::go_to_pose(limits_, pose, {goal_->position, goal_->theta_rad, 0.0});
    return agents::sparrow::go_to_position(limits_, pose, goal_->position);
  }

 private:
  agents::MotionLimits limits_;
  bool agilo_;
  std::shared_ptr<const NavigationGoal> goal_;
};

double distance_to_segment(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

// The team on the field: one simulation, one real bot per field player,
// each cycle every robot's percept to its bot in id order, its command
// (radio message included) back to the simulation.
class TeamLab {
 public:
  TeamLab(const sim::MatchModel& model, std::uint64_t seed, detail::Draws& draws) : model_(model), draws_(draws) {
    model_.seed = seed;  // the simulation's own noise streams
    sim_ = std::make_unique<sim::Simulation>(model_);
    for (sim::RobotId id : model_.teams[0].robots) robots_.push_back(id);
    options_.radio_interval_s = model_.radio.min_interval_s;
    options_.time_model = "learned";
    options_.coordination = "implicit-shared-belief";
    options_.record_strategies = true;
  }

  sim::Simulation& sim() { return *sim_; }
  const sim::MatchModel& model() const { return model_; }
  /// Fig. 7.9's noise on the bots' estimates of each other (before start_bots).
  void set_estimate_noise(double sigma, std::uint64_t seed) {
    options_.teammate_estimate_noise = sigma;
    options_.teammate_estimate_noise_seed = seed;
  }
  /// Q5's on-line fallback for every bot (before start_bots); null: none.
  void set_failure_prediction(std::shared_ptr<const agents::FailurePredictor> predictor) {
    options_.failure_prediction = std::move(predictor);
  }
  std::size_t size() const { return robots_.size(); }
  sim::RobotId id(std::size_t k) const { return robots_[k]; }
  std::uint32_t number(std::size_t k) const { return static_cast<std::uint32_t>(model_.robots[robots_[k].value].number); }
  const sim::RobotTypeDef& type(std::size_t k) const { return model_.type_of(robots_[k]); }
  bool agilo(std::size_t k) const {
    return agents::bot_for_type(type(k).name, type(k).handler == sim::BallHandler::kGuideRail) ==
           agents::BotKind::kAgilo;
  }
  agents::Bot& bot(std::size_t k) { return *bots_[k]; }

  double random_angle() { return draws_.uniform(-kPi, kPi); }
  Eigen::Vector2d random_point(double inset_m) {
    const double hx = model_.field.half_length() - inset_m, hy = model_.field.half_width() - inset_m;
    const double x = draws_.uniform(-hx, hx);
    return {x, draws_.uniform(-hy, hy)};
  }

  /// Robots at rest at random poses, clear of each other and of `ball`.
  void place_robots(const Eigen::Vector2d& ball) {
    std::vector<Eigen::Vector2d> placed;
    for (std::size_t k = 0; k < size(); ++k) {
      Eigen::Vector2d p;
      for (int attempt = 0;; ++attempt) {
        p = random_point(kInset_m);
        bool clear = (p - ball).norm() >= kClearance_m;
        for (const Eigen::Vector2d& q : placed) clear = clear && (p - q).norm() >= kClearance_m;
        if (clear || attempt > 200) break;
      }
      placed.push_back(p);
      sim_->place_robot(robots_[k], {p.x(), p.y(), draws_.uniform(-kPi, kPi)});
    }
  }

  /// A ball at rest, clear of every robot.
  Eigen::Vector2d place_ball() {
    Eigen::Vector2d b;
    for (int attempt = 0;; ++attempt) {
      b = random_point(kClearance_m);
      bool clear = true;
      for (sim::RobotId id : robots_) {
        const sim::Pose2& p = sim_->state().robots[id.value].pose;
        clear = clear && (b - Eigen::Vector2d(p.x, p.y)).norm() >= kClearance_m;
      }
      if (clear || attempt > 200) break;
    }
    sim_->place_ball({b.x(), b.y()});
    return b;
  }

  v1::Welcome welcome(std::size_t k) const {
    v1::Welcome w;
    w.set_team(0);
    w.set_number(number(k));
    *w.mutable_match() = wire::match_info(model_, model_.mode);
    return w;
  }

  /// Fresh bots, one per field player, with the brains `brain(k)` makes.
  /// Their first percepts are of the world as placed: the cameras' delay
  /// passes before they start (a percept describes the world its delay ago,
  /// and the placement moved the robots and the ball there at once).
  void start_bots(const std::function<std::unique_ptr<agents::Brain>(std::size_t)>& brain) {
    double delay_s = 0;
    for (const sim::RobotDef& r : model_.robots) delay_s = std::max(delay_s, r.perception.delay_s);
    const double until_s = sim_->state().time_s + delay_s;
    do sim_->advance_cycle();
    while (sim_->state().time_s < until_s - 1e-9);
    bots_.clear();
    for (std::size_t k = 0; k < size(); ++k) {
      agents::BotOptions o = options_;
      const sim::PerceptionDef& seen = model_.robots[robots_[k].value].perception;
      o.sensors.own_position_sigma_m = seen.own_position_sigma_m;
      o.sensors.teammate_sigma_m = seen.teammate_sigma_m;
      o.sensors.ball_sigma_m = seen.ball_sigma_m;
      o.sensors.ball_sigma_per_m = seen.ball_sigma_per_m;
      bots_.push_back(std::make_unique<agents::Bot>(welcome(k), [&brain, k](const agents::Roster&) { return brain(k); }, o));
    }
  }

  /// One control cycle of every bot.
  void cycle() {
    replies_.resize(size());  // the commands' radio payloads are views of these until submitted
    for (std::size_t k = 0; k < size(); ++k) {
      v1::Percept p;
      wire::to_wire(sim_->percept(robots_[k]), running(), p);
      replies_[k] = bots_[k]->step(p);
      sim_->submit(robots_[k], wire::from_wire(replies_[k]));
    }
    sim_->advance_cycle();
  }

  /// Robot k's approach to the ball from the present state, alone: a fresh
  /// bot of its type (the real brain, knowing nothing of before), driven
  /// from the true state as in the episodes its model was learned from;
  /// the others stand. Its time until the ball is at its handler (or
  /// kicked), or infinity after `timeout_s`.
  double approach(std::size_t k, double timeout_s, bool others_stand) {
    if (!others_stand)  // the ablation: the others wait outside the barrier
      for (std::size_t j = 0; j < size(); ++j)
        if (j != k)
          sim_->place_robot(robots_[j], {-3.0 + static_cast<double>(j), model_.field.half_width() + model_.field.boundary_m + 1.0, 0});
    std::vector<sim::RobotId> standing;
    for (std::size_t j = 0; j < size(); ++j)
      if (j != k) standing.push_back(robots_[j]);
    return detail::roll_out_approach(*sim_, model_, detail::solo_welcome(welcome(k).match(), 0, number(k)), robots_[k],
                                     standing, running(), timeout_s);
  }

 private:
  static const v1::RefereeState& running() { return detail::running_play(); }

  sim::MatchModel model_;
  detail::Draws& draws_;
  std::unique_ptr<sim::Simulation> sim_;
  std::vector<sim::RobotId> robots_;
  agents::BotOptions options_;
  std::vector<std::unique_ptr<agents::Bot>> bots_;
  std::vector<v1::Command> replies_;
};

// every pair's agreement and how many robots would go, from the bots' record
// of this cycle; false (and nothing counted) when no robot knows the ball
bool tally(TeamLab& lab, UnitResult& out) {
  bool known = false;
  for (std::size_t k = 0; k < lab.size(); ++k) known = known || lab.bot(k).belief().ball_known();
  if (!known) return false;
  std::array<PairCounts, kPairs>& pairs = out.pairs;
  for (int b = 0; b < kPairs; ++b) {
    bool judged = true;
    for (std::size_t k = 0; k < lab.size(); ++k) judged = judged && (lab.bot(k).last_would_go().judged >> b & 1u);
    if (!judged) continue;
    PairCounts& c = pairs[static_cast<std::size_t>(b)];
    ++c.samples;
    const std::uint32_t first = lab.bot(0).last_would_go().named[static_cast<std::size_t>(b)];
    bool same = first != 0, nobody = false;
    int going = 0;
    for (std::size_t k = 0; k < lab.size(); ++k) {
      const std::uint32_t named = lab.bot(k).last_would_go().named[static_cast<std::size_t>(b)];
      same = same && named == first;
      nobody = nobody || named == 0;
      going += named == lab.number(k);
    }
    c.agree += same;
    c.some_named_nobody += !same && nobody;
    ++c.going[static_cast<std::size_t>(std::min(going, 4))];
  }
  return true;
}

// what the robots really decided this sample, and Q5's examples from it
void tally_acted(TeamLab& lab, UnitResult& out) {
  bool known = false;
  for (std::size_t k = 0; k < lab.size(); ++k) known = known || lab.bot(k).belief().ball_known();
  if (!known) return;  // nobody can go for a ball nobody knows: counted as ball_unknown
  int going = 0;
  for (std::size_t k = 0; k < lab.size(); ++k) {
    const agents::Coordination& c = lab.bot(k).last_coordination();
    going += lab.bot(k).belief().ball_known() && c.interceptor == lab.number(k);
    out.acted_fallbacks += c.failure_predicted;
  }
  ++out.acted_samples;
  ++out.acted_going[static_cast<std::size_t>(std::min(going, 4))];
  for (std::size_t k = 0; k < lab.size(); ++k) {
    const agents::Coordination& c = lab.bot(k).last_coordination();
    if (!lab.bot(k).belief().ball_known() || c.times.empty()) continue;
    // to the microsecond: a tenth of the size in units.jsonl, and no figure of ours needs more
    for (double v : agents::FailurePredictor::features(c.times, lab.number(k)))
      out.failure_rows.push_back(std::round(v * 1e6) / 1e6);
    out.failure_rows.push_back(going == 1 ? 1.0 : 0.0);
  }
}

// Q5's examples as a table for the C4.5 learner
models::Dataset failure_dataset(const std::vector<double>& rows) {
  models::Dataset d;
  d.relation = "coordination_failure";
  d.features = agents::FailurePredictor::feature_names();
  d.target = "outcome";
  d.classes = agents::FailurePredictor::class_names();
  const std::size_t width = d.features.size() + 1;
  for (std::size_t i = 0; i + width <= rows.size(); i += width)
    d.add(std::span<const double>(rows.data() + i, d.features.size()), rows[i + width - 1]);
  return d;
}

const agents::TeamTimeModels& learned_models() {
  static const agents::TeamTimeModels models = [] {
    auto m = agents::TeamTimeModels::named("learned", {"agilo", "sparrow"});
    return m ? std::move(*m) : agents::TeamTimeModels{};
  }();
  return models;
}

std::uint64_t unit_seed(std::uint64_t master, const std::string& team, const std::string& part) {
  std::uint64_t h = master;
  for (char ch : team + "/" + part) h = detail::chain_seed(h, static_cast<unsigned char>(ch));
  return h;
}

class Chapter7 {
 public:
  explicit Chapter7(const Ch7Options& o) : o_(o) {}
  /// The merge: every unit from the shards, nothing computed, run.json listing their runs.
  Chapter7(const Ch7Options& o, std::map<std::string, json> units, json shard_runs)
      : o_(o), store_(std::move(units)), merging_(true), shard_runs_(std::move(shard_runs)) {}

  Result<std::string> run() {
    for (const std::string& team : o_.teams)
      if (match_file_of(team).empty())
        return Error{"unknown team '" + team + "' (homogeneous, mixed, mixed_2_1)"};
    if (o_.static_configurations < 1 || o_.dynamic_s <= 0 || o_.segment_s <= 0 || o_.warm_up_s < 0)
      return Error{"the static configurations and the dynamic time must be positive"};
    for (double fov : o_.fovs_deg)
      if (!(fov >= 0 && fov <= 360)) return Error{"a field of view of " + fixed(fov, 1) + " deg is outside 0 to 360 deg"};
    for (const auto* sigmas : {&o_.noise_sigmas_m, &o_.fallback_sigmas_m})
      for (double sigma : *sigmas)
        if (!(sigma >= 0 && sigma <= 10)) return Error{"a noise of " + fixed(sigma, 2) + " m is outside 0 to 10 m"};
    if (o_.failure_prediction && !o_.fallback_sigmas_m.empty() &&
        (o_.fallback_costs.empty() ||
         std::any_of(o_.fallback_costs.begin(), o_.fallback_costs.end(), [](double c) { return !(c > 0); })))
      return Error{"the fallback needs costs of a missed failure, each above 0"};
    for (double q : o_.qualities)
      if (!(q >= 0 && q <= 1)) return Error{"a radio quality of " + fixed(q, 2) + " is outside 0 to 1"};
    if (o_.fig_7_12 && (o_.fig_7_12_seeds < 1 || o_.fig_7_12_cell_s <= 0 || o_.qualities.empty() || o_.fovs_deg.empty()))
      return Error{"Fig. 7.12 needs qualities, fields of view, seeds and a positive time a cell"};
    if (o_.shard_count < 1 || o_.shard_index < 1 || o_.shard_index > o_.shard_count)
      return Error{"a shard " + std::to_string(o_.shard_index) + "/" + std::to_string(o_.shard_count) +
                   " does not exist: shard i/n needs 1 <= i <= n"};
    // every team's set-up, before anything runs
    for (const std::string& team : o_.teams) {
      sim::LoadResult model = load_team(team);
      if (!model) return model.error();
      if (auto bad = unfit(team, *model)) return *bad;
    }
    std::error_code ec;
    fs::create_directories(o_.out_dir, ec);
    if (ec) return Error{"cannot create the output directory: " + ec.message(), o_.out_dir};
    if (!merging_) {
      if (auto ok = open_store(); !ok) return ok.error();
    }
    const auto started = std::chrono::steady_clock::now();
    json table = json::object();
    std::string csv = "team,ball,configuration,number,type,x_m,y_m,theta_rad,measured_s,predicted_true_s,predicted_self_s,"
                      "named_learned,named_distance,pose_error_m,heading_error_rad,speed_belief_mps,ball_error_m,"
                      "ball_speed_belief_mps\n";
    std::string text = "Table 7.1: implicit coordination with shared belief (ours beside the seed's)\n";
    std::map<std::string, std::vector<UnitResult>> dynamic_segments;  // Q5 learns from them
    for (const std::string& team : o_.teams) {
      sim::LoadResult model = load_team(team);
      if (!model) return model.error();
      say(team + ": dynamic experiment, " + fixed(o_.dynamic_s, 0) + " s");
      const int segments = static_cast<int>(std::ceil(o_.dynamic_s / o_.segment_s - 1e-9));
      std::vector<UnitResult> segment_results = each_unit(team + "/dynamic", segments, [&](int k) {
        return dynamic_run(*model, unit_seed(o_.seed, team, "dynamic"), k,
                           std::min(o_.segment_s, o_.dynamic_s - k * o_.segment_s));
      }, true);
      UnitResult dynamic;
      for (const UnitResult& r : segment_results) dynamic.add(r);
      // Fig. 7.9's sigma 0: the same runs (a shard has only its share of them)
      if (team == "homogeneous" && !shard()) noisy_runs_[0.0] = dynamic;
      dynamic_segments[team] = std::move(segment_results);
      say(team + ": static experiment, fixed ball, " + std::to_string(o_.static_configurations) + " configurations");
      UnitResult fixed_ball =
          run_units(team + "/static-fixed", o_.static_configurations, [&](int k) { return configuration(*model, team, false, k); });
      say(team + ": static experiment, random ball");
      UnitResult random_ball =
          run_units(team + "/static-random", o_.static_configurations, [&](int k) { return configuration(*model, team, true, k); });
      csv += fixed_ball.csv + random_ball.csv;
      table[team] = team_json(dynamic, fixed_ball, random_ball);
      text += summary(team, table[team]);
      sim_s_ += dynamic.sim_s + fixed_ball.sim_s + random_ball.sim_s;
    }
    if (o_.fig_7_9) {
      auto bars = fig_7_9();
      if (!bars) return bars.error();
      text += *bars;
    }
    if (o_.failure_prediction) {
      auto q5 = failure_prediction(dynamic_segments);
      if (!q5) return q5.error();
      text += *q5;
    }
    if (o_.fig_7_12) {
      auto grid = fig_7_12();
      if (!grid) return grid.error();
      text += *grid;
    }
    if (!store_error_.empty()) return Error{store_error_ + ": the run's units cannot be kept (nor resumed)"};
    const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    char host[256] = "unknown";
    ::gethostname(host, sizeof host - 1);
    json run = {{"wall_s", wall_s}, {"host", host}, {"jobs", o_.jobs}, {"seed", o_.seed}, {"sim_s", sim_s_},
                {"units_computed", computed_.load()}, {"units_resumed", resumed_}};
    if (shard()) {
      run["shard"] = std::to_string(o_.shard_index) + "/" + std::to_string(o_.shard_count);
      json manifest = {{"format", "midsize-ch7-shard"}, {"fingerprint", fingerprint_}, {"shard", o_.shard_index},
                       {"of", o_.shard_count}, {"complete", true}, {"options", options_json(o_)}, {"run", run}};
      if (auto ok = models::write_text_file((fs::path(o_.out_dir) / "shard.json").string(), manifest.dump(1) + "\n"); !ok)
        return ok.error();
      return "shard " + std::to_string(o_.shard_index) + "/" + std::to_string(o_.shard_count) + ": " +
             std::to_string(computed_.load()) + " units computed, " + std::to_string(resumed_) + " resumed, in " +
             o_.out_dir + "; join the shards with midsize-learn merge\n";
    }
    if (auto ok = save("table_7_1.json", table.dump(1) + "\n"); !ok) return ok.error();
    if (auto ok = save("static_decisions.csv", csv); !ok) return ok.error();
    if (auto ok = save("table_7_1.csv", table_csv(table)); !ok) return ok.error();
    if (plots()) {
      if (auto ok = detail::plot(o_.out_dir, "table_7_1", table_script()); !ok) return ok.error();
    }
    if (merging_) run = {{"shards", shard_runs_}, {"merge", {{"wall_s", wall_s}, {"host", host}}}};
    if (auto ok = save("run.json", run.dump(1) + "\n"); !ok) return ok.error();
    return text;
  }

 private:
  // a team's shipped match file (config/matches/ch7-*.yaml)
  sim::LoadResult load_team(const std::string& team) const {
    sim::LoadOptions load;
    load.config_dir = o_.config_dir;
    const std::string dir = o_.config_dir.empty() ? sim::default_config_dir() : o_.config_dir;
    return sim::load_match_file(dir + "/matches/" + match_file_of(team) + ".yaml", load);
  }

  // why a team's match file cannot run the experiments: too few field
  // players, more than the field has spots for (the placements keep them
  // kClearance_m apart and kInset_m inside the lines), or a robot type
  // without its learned approachBall model (or with another type's)
  std::optional<Error> unfit(const std::string& team, const sim::MatchModel& model) const {
    const std::string file = match_file_of(team) + ".yaml";
    const std::size_t players = model.teams[0].robots.size();
    if (players < 2) return Error{"the team needs two field players or more", file};
    const auto across = [&](double length_m) {
      return static_cast<std::size_t>(std::floor((length_m - 2 * kInset_m) / kClearance_m + 1e-9)) + 1;
    };
    const std::size_t spots = across(model.field.length_m) * across(model.field.width_m) - 1;  // one for the ball
    if (players > spots)
      return Error{"team '" + team + "': " + std::to_string(players) + " field players, but the field has spots for only " +
                       std::to_string(spots) + " (" + fixed(kClearance_m, 1) + " m apart, " + fixed(kInset_m, 1) +
                       " m inside the lines, one for the ball)",
                   file};
    std::vector<std::string> types;
    for (sim::RobotId id : model.teams[0].robots) types.push_back(model.type_of(id).name);
    if (auto learned = agents::TeamTimeModels::named("learned", types); !learned)
      return Error{"team '" + team + "': " + learned.error().message()};
    return std::nullopt;
  }

  void say(const std::string& line) const {
    if (o_.progress) o_.progress(line);
  }

  bool shard() const { return o_.shard_count > 1; }
  // a shard writes its units and its manifest only
  bool plots() const { return o_.plots && !shard(); }

  // out_dir/units.jsonl: a header naming the run, then one finished unit a
  // line, flushed as it finishes. Killed, a run resumes from the whole
  // lines; a file of another set-up or build is started afresh.
  Result<bool> open_store() {
    const fs::path path = fs::path(o_.out_dir) / "units.jsonl";
    fingerprint_ = fingerprint(o_);  // reads this program once a run
    const json header = {{"format", "midsize-ch7-units"}, {"fingerprint", fingerprint_},
                         {"shard", o_.shard_index}, {"of", o_.shard_count}};
    auto opened = store_file_.open(path, header, [](const json& u) { return u.contains("result"); });
    if (!opened) return opened.error();
    if (opened->other_run) say("ch7: " + path.string() + " holds the units of another set-up or build: starting afresh");
    for (json& u : opened->lines) {
      const std::string key = u["key"];  // (before the move: json's assignment takes its value first)
      store_[key] = std::move(u["result"]);
    }
    resumed_available_ = store_.size();
    if (resumed_available_ > 0) say("ch7: resuming, " + std::to_string(resumed_available_) + " units done");
    return true;
  }

  Result<bool> save(const std::string& name, const std::string& body) const {
    if (shard()) return true;
    const fs::path path = fs::path(o_.out_dir) / name;
    std::ofstream out(path, std::ios::binary);
    out << body;
    if (!out) return Error{"cannot write", path.string()};
    return true;
  }

  template <typename Unit>
  UnitResult run_units(const std::string& phase, int count, Unit unit) {
    UnitResult sum;
    for (const UnitResult& r : each_unit(phase, count, unit)) sum.add(r);  // in unit order, whoever ran them
    return sum;
  }

  // The `count` units of `phase`: each from units.jsonl when it is there,
  // else run here if it is this shard's (or `everywhere(k)`: what every
  // shard needs whole, as the fallback's training runs), else left empty.
  // Q5's examples are kept only with `keep_rows`. Every result is read back
  // from its JSON, so a merged run sees exactly what the whole run saw.
  template <typename Unit>
  std::vector<UnitResult> each_unit(const std::string& phase, int count, Unit unit, bool keep_rows = false,
                                    const std::function<bool(int)>& everywhere = {}) {
    std::vector<UnitResult> results(static_cast<std::size_t>(count));
    std::vector<int> todo;
    for (int k = 0; k < count; ++k) {
      const std::string key = phase + "/" + std::to_string(k);
      if (const auto it = store_.find(key); it != store_.end()) {
        results[static_cast<std::size_t>(k)] = unit_of(it->second);
        ++resumed_;
      } else if (merging_) {
        throw std::runtime_error("the shards hold no unit '" + key + "': a shard's units.jsonl is incomplete");
      } else if (!shard() || fnv(key) % static_cast<std::uint64_t>(o_.shard_count) ==
                                 static_cast<std::uint64_t>(o_.shard_index - 1) ||
                 (everywhere && everywhere(k))) {
        todo.push_back(k);
      }
    }
    const int total = static_cast<int>(todo.size());
    std::atomic<int> next{0}, done{0};
    const auto t0 = std::chrono::steady_clock::now();
    auto worker = [&] {
      for (int i; (i = next.fetch_add(1)) < total;) {
        const int k = todo[static_cast<std::size_t>(i)];
        UnitResult r = unit(k);
        if (!keep_rows) r.failure_rows.clear();
        json j = unit_json(r);
        results[static_cast<std::size_t>(k)] = unit_of(j);
        if (auto ok = store_file_.append(json{{"key", phase + "/" + std::to_string(k)}, {"result", std::move(j)}}); !ok) {
          const std::lock_guard<std::mutex> lock(store_error_mutex_);  // said when the run ends
          if (store_error_.empty()) store_error_ = ok.error().message();
        }
        ++computed_;
        const int d = ++done;
        if (o_.count) {
          o_.count(static_cast<std::uint64_t>(d), static_cast<std::uint64_t>(total));
        } else if (d % std::max(1, total / 10) == 0 || d == total) {
          const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
          say("  " + std::to_string(d) + " / " + std::to_string(total) + ", " + fixed(d / std::max(secs, 1e-9), 1) +
              " a second, ETA " + fixed((total - d) * secs / d, 0) + " s");
        }
      }
    };
    const int jobs = std::clamp(o_.jobs, 1, std::max(total, 1));
    std::vector<std::thread> threads;
    for (int j = 1; j < jobs; ++j) threads.emplace_back(worker);
    worker();
    for (std::thread& t : threads) t.join();
    return results;
  }

  // Q1: navigating at random, never to the ball; sampled at 10 Hz after the warm-up
  // `length_s` of it, after the warm-up, in a simulation of its own from (seed, segment)
  // With `noise_sigma`, the robots' estimates of each other carry the Fig. 7.9 noise.
  // With `fallback`, the robots fall back on the locker-room agreement where it predicts failure (Q5).
  UnitResult dynamic_run(const sim::MatchModel& model, std::uint64_t seed, int segment, double length_s,
                         double noise_sigma = 0, std::shared_ptr<const agents::FailurePredictor> fallback = nullptr) {
    UnitResult out;
    detail::Draws draws(seed, static_cast<std::uint64_t>(segment));
    TeamLab lab(model, detail::chain_seed(seed, static_cast<std::uint64_t>(segment)), draws);
    if (noise_sigma > 0)
      lab.set_estimate_noise(noise_sigma, detail::chain_seed(seed ^ 0xf179ULL, static_cast<std::uint64_t>(segment)));
    lab.set_failure_prediction(std::move(fallback));
    Eigen::Vector2d ball = lab.random_point(kClearance_m);
    lab.sim().place_ball({ball.x(), ball.y()});
    lab.place_robots(ball);
    std::vector<std::shared_ptr<NavigationGoal>> goals;
    std::vector<double> goal_since(lab.size(), 0.0);
    for (std::size_t k = 0; k < lab.size(); ++k) goals.push_back(std::make_shared<NavigationGoal>());
    auto new_goal = [&](std::size_t k) {
      // clear of the others' goals, and a straight way to it clear of the ball
      const sim::Pose2& p = lab.sim().state().robots[lab.id(k).value].pose;
      Eigen::Vector2d g;
      for (int attempt = 0;; ++attempt) {
        g = lab.random_point(kInset_m);
        bool clear = distance_to_segment(ball, {p.x, p.y}, g) >= 0.6;
        for (std::size_t j = 0; j < lab.size(); ++j)
          if (j != k) clear = clear && (goals[j]->position - g).norm() >= kClearance_m;
        if (clear || attempt > 200) break;
      }
      goals[k]->position = g;
      goals[k]->theta_rad = lab.random_angle();
      goal_since[k] = lab.sim().state().time_s;
    };
    for (std::size_t k = 0; k < lab.size(); ++k) new_goal(k);
    lab.start_bots([&](std::size_t k) -> std::unique_ptr<agents::Brain> {
      return std::make_unique<NavigateBrain>(detail::limits_of(lab.type(k), lab.model().ball.radius_m), lab.agilo(k),
                                             goals[k]);
    });
    const double cycle_s = model.rates.control_cycle_s;
    const auto warm_up = static_cast<long>(std::lround(o_.warm_up_s / cycle_s));
    const auto cycles = static_cast<long>(std::lround(length_s / cycle_s));
    const auto every = std::max(1L, std::lround(0.1 / cycle_s));  // 10 Hz
    const auto replace = std::max(1L, std::lround(o_.ball_replace_s / cycle_s));
    for (long c = 0; c < warm_up + cycles; ++c) {
      const long since = c - warm_up;
      if (since > 0 && since % replace == 0) ball = lab.place_ball();
      for (std::size_t k = 0; k < lab.size(); ++k) {
        const sim::Pose2& p = lab.sim().state().robots[lab.id(k).value].pose;
        const double now = lab.sim().state().time_s;
        if ((goals[k]->position - Eigen::Vector2d(p.x, p.y)).norm() < 0.3 || now - goal_since[k] > 15) new_goal(k);
      }
      lab.cycle();
      if (since >= 0 && since % every == 0) {
        if (!tally(lab, out)) ++out.ball_unknown;
        tally_acted(lab, out);
      }
    }
    out.sim_s = (warm_up + cycles) * cycle_s;
    return out;
  }

  // Q4: the homogeneous team's dynamic experiment again, the robots' estimates of each other noisier
  Result<std::string> fig_7_9() {
    sim::LoadResult team = load_team("homogeneous");
    if (!team) return team.error();
    const int segments = static_cast<int>(std::ceil(o_.dynamic_s / o_.segment_s - 1e-9));
    const int sigmas = static_cast<int>(o_.noise_sigmas_m.size());
    say("Fig. 7.9: " + std::to_string(sigmas) + " noise levels x " + fixed(o_.dynamic_s, 0) + " s");
    // the dynamic experiment's own runs (the same seeds): at sigma 0 they are Table 7.1's samples
    const std::uint64_t seed = unit_seed(o_.seed, "homogeneous", "dynamic");
    // a noise the fallback learns from is needed whole by every shard, and its examples kept
    auto trains_fallback = [&](int u) {
      const double sigma = o_.noise_sigmas_m[static_cast<std::size_t>(u / segments)];
      return o_.failure_prediction &&
             std::find(o_.fallback_sigmas_m.begin(), o_.fallback_sigmas_m.end(), sigma) != o_.fallback_sigmas_m.end();
    };
    std::vector<UnitResult> runs(static_cast<std::size_t>(sigmas * segments));
    for (int k = 0; k < sigmas; ++k) {
      const bool whole = trains_fallback(k * segments);
      const std::vector<UnitResult> level = each_unit(
          "fig_7_9/" + fixed(o_.noise_sigmas_m[static_cast<std::size_t>(k)], 2), segments,
          [&](int g) {
            return dynamic_run(*team, seed, g, std::min(o_.segment_s, o_.dynamic_s - g * o_.segment_s),
                               o_.noise_sigmas_m[static_cast<std::size_t>(k)]);
          },
          whole, [whole](int) { return whole; });
      std::copy(level.begin(), level.end(), runs.begin() + k * segments);
    }
    std::string csv = "sigma_m,intending_0,intending_1,intending_2,intending_3,n,ball_unknown\n";
    std::string text = "Fig. 7.9: robots intending to go (0 / 1 / 2 / 3, %), three AGILO, shared belief, learned model,\n"
                       "          noise of sigma on their estimates of each other (x, y in m; heading in rad)\n";
    const std::size_t bit = static_cast<std::size_t>(agents::WouldGo::bit(agents::Strategy::kImplicitSharedBelief, 0));
    for (int k = 0; k < sigmas; ++k) {
      UnitResult sum;
      for (int g = 0; g < segments; ++g) sum.add(runs[static_cast<std::size_t>(k * segments + g)]);
      if (!shard() || trains_fallback(k * segments)) noisy_runs_[o_.noise_sigmas_m[static_cast<std::size_t>(k)]] = sum;
      const PairCounts& c = sum.pairs[bit];
      // as Table 7.1: the samples some robot knows the ball in (the others are counted apart)
      const std::uint64_t n = c.samples;
      const double shares[4] = {share(c.going[0], n), share(c.going[1], n), share(c.going[2], n),
                                share(c.going[3] + c.going[4], n)};
      const double sigma = o_.noise_sigmas_m[static_cast<std::size_t>(k)];
      csv += fixed(sigma, 2);
      char line[160];
      std::snprintf(line, sizeof line, "  sigma %.2f:  %5.1f %5.1f %5.1f %5.1f   (n %llu; %llu more in which no robot knew the ball)\n",
                    sigma, 100 * shares[0], 100 * shares[1], 100 * shares[2], 100 * shares[3],
                    static_cast<unsigned long long>(n), static_cast<unsigned long long>(sum.ball_unknown));
      text += line;
      // appended piece by piece: "," + a temporary trips GCC 12's -Wrestrict (a false positive)
      for (double v : shares) (csv += ',') += fixed(100 * v, 2);
      ((csv += ',') += std::to_string(n)) += ',';
      (csv += std::to_string(sum.ball_unknown)) += '\n';
    }
    if (auto ok = save("fig_7_9.csv", csv); !ok) return ok.error();
    if (plots()) {
      if (auto ok = detail::plot(o_.out_dir, "fig_7_9", fig_7_9_script()); !ok) return ok.error();
    }
    return text;
  }

  static std::string fig_7_9_script() {
    return "set title 'Fig. 7.9: robots intending to approach the ball (three AGILO, shared belief)'\n"
           "set style data histograms\nset style histogram rowstacked\nset style fill solid 0.8 border -1\n"
           "set boxwidth 0.75\nset xlabel 'noise on the estimates of the teammates (sigma, m and rad)'\n"
           "set ylabel 'share of samples (%)'\nset yrange [0:100]\nset key outside right\n"
           "plot 'fig_7_9.csv' using 2:xtic(1) title '0', '' using 3 title '1 (success)', '' using 4 title '2', "
           "'' using 5 title '3'\n";
  }

  // The homogeneous team's dynamic runs at a Fig. 7.9 noise: Fig. 7.9's own when it ran them
  const UnitResult& noisy_runs(const sim::MatchModel& team, double sigma) {
    if (auto it = noisy_runs_.find(sigma); it != noisy_runs_.end()) return it->second;
    const int segments = static_cast<int>(std::ceil(o_.dynamic_s / o_.segment_s - 1e-9));
    const std::uint64_t seed = unit_seed(o_.seed, "homogeneous", "dynamic");
    UnitResult sum;
    for (const UnitResult& r :
         each_unit("fallback-train/" + fixed(sigma, 2), segments,
                   [&](int k) { return dynamic_run(team, seed, k, std::min(o_.segment_s, o_.dynamic_s - k * o_.segment_s), sigma); },
                   true, [](int) { return true; }))
      sum.add(r);
    return noisy_runs_[sigma] = sum;
  }

  // J48's defaults, as the seed's WEKA; `missed_failure_cost` > 1 weights
  // the Fail examples up (J48 with a cost matrix, by re-weighting)
  static models::DecisionTree failure_tree(const models::Dataset& data, double missed_failure_cost = 1) {
    models::DecisionTreeOptions options;
    if (missed_failure_cost != 1) options.costs = {{0, missed_failure_cost}, {1, 0}};
    return models::DecisionTree::train(data, options);
  }

  // Q5 (Figs. 7.10, 7.11): when does implicit coordination fail, and does
  // falling back on the locker-room agreement where it is predicted help?
  Result<std::string> failure_prediction(const std::map<std::string, std::vector<UnitResult>>& dynamic) {
    json report = json::object();
    std::string trees, text = "Fig. 7.10: predicting that coordination fails (more or fewer than one robot goes),\n"
                              "           a C4.5 tree per team from the dynamic samples (ours; the seed gives no accuracy)\n";
    std::shared_ptr<const agents::FailurePredictor> homogeneous;
    for (const auto& [team, segments] : dynamic) {
      // held out: learned on the even segments, judged on the odd ones
      std::vector<double> even, odd, all;
      for (std::size_t k = 0; k < segments.size(); ++k) {
        std::vector<double>& half = k % 2 == 0 ? even : odd;
        half.insert(half.end(), segments[k].failure_rows.begin(), segments[k].failure_rows.end());
        all.insert(all.end(), segments[k].failure_rows.begin(), segments[k].failure_rows.end());
      }
      const models::Dataset data = failure_dataset(all), train = failure_dataset(even), test = failure_dataset(odd);
      if (data.size() == 0 || train.size() == 0) continue;
      const models::DecisionTree held = failure_tree(train);
      const models::DecisionTree tree = failure_tree(data);
      std::uint64_t success = 0, test_success = 0;
      for (double y : data.y) success += y > 0.5;
      for (double y : test.y) test_success += y > 0.5;
      const double majority = test.size() ? std::max(share(test_success, test.size()), 1 - share(test_success, test.size())) : 0.0;
      const double accuracy = test.size() ? held.accuracy(test) : 0.0;
      const auto confusion = test.size() ? held.confusion(test) : std::vector<std::vector<std::size_t>>{};
      report[team] = {{"examples", data.size()},
                      {"success_share", share(success, data.size())},
                      {"held_out_examples", test.size()},
                      {"held_out_accuracy", accuracy},
                      {"held_out_majority_accuracy", majority},
                      {"held_out_confusion", confusion},
                      {"leaves", tree.leaves()}};
      trees += "=== " + team + ": " + std::to_string(data.size()) + " examples (a robot's view of a sample), " +
               fixed(100 * share(success, data.size()), 1) + " % Success; held out " + fixed(100 * accuracy, 1) +
               " % correct against " + fixed(100 * majority, 1) + " % for always the majority\n" + tree.to_weka_string() + "\n";
      if (auto ok = save("fig_7_10_" + team + ".json", tree.to_json() + "\n"); !ok) return ok.error();
      // the examples too, for WEKA (J48 on this ARFF grows the same tree)
      if (auto ok = save("fig_7_10_" + team + ".arff", models::to_arff(data)); !ok) return ok.error();
      char line[200];
      std::snprintf(line, sizeof line, "  %-12s %6zu examples, %4.1f %% Success, %zu leaves; held out %4.1f %% correct (majority %4.1f %%)\n",
                    team.c_str(), data.size(), 100 * share(success, data.size()), tree.leaves(), 100 * accuracy, 100 * majority);
      text += line;
      if (team == "homogeneous") {
        auto p = agents::FailurePredictor::of(tree);
        if (!p) return p.error();
        homogeneous = std::make_shared<const agents::FailurePredictor>(std::move(*p));
      }
    }
    if (auto ok = save("fig_7_10_tree.txt", trees); !ok) return ok.error();
    // on line, at the Fig. 7.9 noises: a tree from that noise's runs, then fresh runs with and without it
    sim::LoadResult team = load_team("homogeneous");
    if (!team) return team.error();
    json fallbacks = json::array();
    std::shared_ptr<const agents::FailurePredictor> online;  // the first fallback's tree
    text += "  the locker-room fallback on line (three AGILO, fresh runs, the same with and without it):\n";
    const int segments = static_cast<int>(std::ceil(o_.dynamic_s / o_.segment_s - 1e-9));
    for (double sigma : o_.fallback_sigmas_m) {
      say("Q5: the fallback at noise " + fixed(sigma, 2) + " m");
      const models::Dataset data = failure_dataset(noisy_runs(*team, sigma).failure_rows);
      if (data.size() == 0) continue;
      if (auto ok = save("fallback_sigma_" + fixed(sigma, 2) + ".arff", models::to_arff(data)); !ok) return ok.error();
      // the cost of a missed failure against a needless fallback, chosen on
      // validation runs of their own seeds; the test runs then judge it
      auto predictor_at = [&](double cost) -> Result<std::shared_ptr<const agents::FailurePredictor>> {
        auto p = agents::FailurePredictor::of(failure_tree(data, cost));
        if (!p) return p.error();
        return std::make_shared<const agents::FailurePredictor>(std::move(*p));
      };
      // every shard runs the validation whole: the test runs depend on the choice it makes
      auto runs_with = [&](const std::string& part, const std::vector<std::shared_ptr<const agents::FailurePredictor>>& trees,
                           bool whole) {
        const std::uint64_t seed = unit_seed(o_.seed, "homogeneous", part);
        const int count = static_cast<int>(trees.size());
        const std::vector<UnitResult> runs = each_unit("fallback/" + fixed(sigma, 2) + "/" + part, count * segments, [&](int u) {
          const int k = u % segments;
          return dynamic_run(*team, seed, k, std::min(o_.segment_s, o_.dynamic_s - k * o_.segment_s), sigma,
                             trees[static_cast<std::size_t>(u / segments)]);
        }, false, [whole](int) { return whole; });
        std::vector<UnitResult> sums(trees.size());
        for (int u = 0; u < count * segments; ++u) sums[static_cast<std::size_t>(u / segments)].add(runs[static_cast<std::size_t>(u)]);
        for (const UnitResult& r : sums) sim_s_ += r.sim_s;
        return sums;
      };
      auto failures = [](const UnitResult& r) { return r.acted_samples - r.acted_going[1]; };
      std::vector<std::shared_ptr<const agents::FailurePredictor>> candidates;
      for (double cost : o_.fallback_costs) {
        auto p = predictor_at(cost);
        if (!p) return p.error();
        candidates.push_back(*p);
      }
      const std::vector<UnitResult> validation = runs_with("fallback-validation", candidates, true);
      std::size_t chosen = 0;
      json swept = json::array();
      for (std::size_t k = 0; k < validation.size(); ++k) {
        swept.push_back({{"cost", o_.fallback_costs[k]},
                         {"failures", share(failures(validation[k]), validation[k].acted_samples)},
                         {"leaves", candidates[k]->tree().leaves()}});
        if (share(failures(validation[k]), validation[k].acted_samples) <
            share(failures(validation[chosen]), validation[chosen].acted_samples))
          chosen = k;
      }
      const auto shared = candidates[chosen];
      if (!online) online = shared;
      if (auto ok = save("fallback_sigma_" + fixed(sigma, 2) + "_tree.json", shared->tree().to_json() + "\n"); !ok)
        return ok.error();
      const std::vector<UnitResult> test = runs_with("fallback-test", {nullptr, shared}, false);
      const UnitResult& without = test[0];
      const UnitResult& with = test[1];
      const double before = share(failures(without), without.acted_samples), after = share(failures(with), with.acted_samples);
      fallbacks.push_back({{"sigma_m", sigma},
                           {"tree_examples", data.size()},
                           {"validation", swept},
                           {"cost", o_.fallback_costs[chosen]},
                           {"tree_leaves", shared->tree().leaves()},
                           {"n", without.acted_samples},
                           {"failures_without", before},
                           {"failures_without_ci95", ci95(failures(without), without.acted_samples)},
                           {"failures_with", after},
                           {"failures_with_ci95", ci95(failures(with), with.acted_samples)},
                           {"failures_ratio", before > 0 ? after / before : 0.0},
                           {"intending_without", intending(without)},
                           {"intending_with", intending(with)},
                           {"fallback_decisions", share(with.acted_fallbacks, with.acted_samples * 3)}});
      std::string costs;
      for (std::size_t k = 0; k < validation.size(); ++k)
        costs += (k ? ", " : "") + fixed(o_.fallback_costs[k], 0) + ": " +
                 fixed(100 * share(failures(validation[k]), validation[k].acted_samples), 1) + " %";
      text += "    sigma " + fixed(sigma, 2) + " m, failures on the validation runs by the cost of a missed failure: " + costs + "\n";
      char line[240];
      std::snprintf(line, sizeof line,
                    "    sigma %.2f m, test runs, cost %.0f: failures %4.1f %% without, %4.1f %% with (x %.2f; goal x 0.50), "
                    "the fallback decided %4.1f %% of the decisions (n %llu)\n",
                    sigma, o_.fallback_costs[chosen], 100 * before, 100 * after, before > 0 ? after / before : 0.0,
                    100 * share(with.acted_fallbacks, with.acted_samples * 3),
                    static_cast<unsigned long long>(without.acted_samples));
      text += line;
    }
    report["fallback"] = fallbacks;
    if (auto ok = save("failure_prediction.json", report.dump(1) + "\n"); !ok) return ok.error();
    // Fig. 7.11 shows the tree used on line (the first fallback's), else Fig. 7.10's
    if (online) homogeneous = online;
    if (homogeneous) {
      auto drawn = fig_7_11(*team, *homogeneous, online ? "the tree used on line at noise " + fixed(o_.fallback_sigmas_m.front(), 2) + " m" : "Fig. 7.10's homogeneous tree");
      if (!drawn) return drawn.error();
      text += *drawn;
    }
    return text;
  }

  static json intending(const UnitResult& r) {
    json out = json::object();
    for (std::size_t k = 0; k < r.acted_going.size(); ++k)
      out[k == 4 ? "4+" : std::to_string(k)] = share(r.acted_going[k], r.acted_samples);
    return out;
  }

  // Fig. 7.11: three AGILO standing, the ball rolling slowly left to right;
  // every 5 cm of its way who goes by the learned model on the true state,
  // and where the tree predicts that coordination may fail
  Result<std::string> fig_7_11(const sim::MatchModel& team, const agents::FailurePredictor& predictor,
                               const std::string& which) {
    const std::array<sim::Pose2, 3> robots = {sim::Pose2{-2.6, -1.3, 0.6}, sim::Pose2{-0.2, 1.5, -1.4},
                                              sim::Pose2{2.0, -1.1, 2.4}};
    const std::size_t n = std::min<std::size_t>(robots.size(), team.teams[0].robots.size());
    const double speed = 0.5, decel = team.ball.rolling_resistance * 9.81;
    std::string csv = "ball_x_m,ball_y_m,robot_x_m,robot_y_m,line\n";  // line 1: the one who goes; 2: a confused pair
    std::string robots_csv = "x_m,y_m,dx,dy,number\n";
    for (std::size_t k = 0; k < n; ++k)
      robots_csv += fixed(robots[k].x, 2) + "," + fixed(robots[k].y, 2) + "," + fixed(0.4 * std::cos(robots[k].theta), 3) +
                    "," + fixed(0.4 * std::sin(robots[k].theta), 3) + "," + std::to_string(k + 1) + "\n";
    int predicted_fail = 0, points = 0;
    for (double x = -4.0; x <= 4.0 + 1e-9; x += 0.05, ++points) {
      std::vector<agents::Candidate> times;
      for (std::size_t k = 0; k < n; ++k) {
        const sim::RobotTypeDef& type = team.type_of(team.teams[0].robots[k]);
        times.push_back({static_cast<std::uint32_t>(k + 1),
                         learned_models().time_to_ball(type.name, detail::limits_of(type, team.ball.radius_m),
                                                       {robots[k].x, robots[k].y, robots[k].theta, 0, 0},
                                                       {x, 0, speed, 0, decel}, {team.field.half_length(), 0})});
      }
      bool fail = false;  // any robot's view (its own rank differs) predicts failure
      for (std::size_t k = 0; k < n; ++k) fail = fail || predictor.predicts_failure(times, static_cast<std::uint32_t>(k + 1));
      predicted_fail += fail;
      std::vector<agents::Candidate> ranked = times;
      std::sort(ranked.begin(), ranked.end(), [](const auto& a, const auto& b) { return a.time_s < b.time_s; });
      for (std::size_t i = 0; i < (fail ? std::min<std::size_t>(2, ranked.size()) : 1); ++i) {
        const sim::Pose2& r = robots[ranked[i].number - 1];
        csv += fixed(x, 2) + ",0," + fixed(r.x, 2) + "," + fixed(r.y, 2) + (fail ? ",2\n" : ",1\n");
      }
    }
    if (auto ok = save("fig_7_11.csv", csv); !ok) return ok.error();
    if (auto ok = save("fig_7_11_robots.csv", robots_csv); !ok) return ok.error();
    if (plots()) {
      const double hx = team.field.half_length(), hy = team.field.half_width();
      std::string script =
          "set terminal pngcairo size 1000,660 font 'Sans,11'\nset output 'fig_7_11.png'\n"
          "set title 'Fig. 7.11: who goes as the ball rolls left to right (every 5 cm); red dashed: failure predicted'\n"
          "set size ratio -1\nunset grid\nset key below\n"
          "set xrange [" + fixed(-hx - 0.3, 1) + ":" + fixed(hx + 0.3, 1) + "]\nset yrange [" + fixed(-hy - 0.3, 1) + ":" +
          fixed(hy + 0.3, 1) + "]\n"
          "set object 1 rect from " + fixed(-hx, 2) + "," + fixed(-hy, 2) + " to " + fixed(hx, 2) + "," + fixed(hy, 2) +
          " fs empty border lc rgb 'black'\n"
          "plot 'fig_7_11.csv' using 1:($5==1?$2:NaN):($3-$1):($4-$2) with vectors nohead lw 1 lc rgb '#2e8b57' "
          "title 'only one robot goes', "
          "'' using 1:($5==2?$2:NaN):($3-$1):($4-$2) with vectors nohead dt 2 lw 1 lc rgb '#d62728' "
          "title 'coordination predicted to fail', "
          "'fig_7_11_robots.csv' using 1:2:3:4 with vectors lw 3 lc rgb 'black' title 'robots (heading)', "
          "'' using 1:2:(sprintf('%d', $5)) with labels offset 1.2,1.2 notitle\n";
      if (auto ok = detail::plot(o_.out_dir, "fig_7_11", script); !ok) return ok.error();
    }
    return "Fig. 7.11: " + which + " on a ball rolling at " + fixed(speed, 1) +
           " m/s past three standing AGILO: failure predicted at " + std::to_string(predicted_fail) + " of " +
           std::to_string(points) + " points\n";
  }

  // Q6: the homogeneous team under every radio quality and field of view
  Result<std::string> fig_7_12() {
    sim::LoadResult team = load_team("homogeneous");
    if (!team) return team.error();
    const int q_count = static_cast<int>(o_.qualities.size()), f_count = static_cast<int>(o_.fovs_deg.size());
    const int seeds = o_.fig_7_12_seeds, cells = q_count * f_count;
    say("Fig. 7.12: " + std::to_string(cells) + " cells x " + std::to_string(seeds) + " runs of " +
        fixed(o_.fig_7_12_cell_s, 0) + " s");
    // every cell runs the same seeds: the same starts and goals, so cells differ by radio and camera only
    const std::uint64_t seed = unit_seed(o_.seed, "homogeneous", "fig_7_12");
    const std::vector<UnitResult> runs = each_unit("fig_7_12", cells * seeds, [&](int u) {
      sim::MatchModel m = *team;
      m.radio.quality = o_.qualities[static_cast<std::size_t>(u / (f_count * seeds))];
      m.radio.burstiness = 1.0;  // the seed's: the link is switched off, in both directions, for a while
      const double fov = o_.fovs_deg[static_cast<std::size_t>(u / seeds % f_count)];
      for (sim::RobotId id : m.teams[0].robots) m.robots[id.value].perception.fov_deg = fov;
      return dynamic_run(m, seed, u % seeds, o_.fig_7_12_cell_s);
    });
    const std::vector<std::pair<agents::Strategy, std::string>> strategies = {
        {agents::Strategy::kExplicit, "explicit"},
        {agents::Strategy::kImplicitNoComm, "implicit_no_comm"},
        {agents::Strategy::kImplicitSharedBelief, "implicit_shared_belief"},
        {agents::Strategy::kCommonGround, "common_ground"}};
    // success: exactly one robot intends; a sample in which nobody knows the ball fails
    auto counts = [&](const UnitResult& r, agents::Strategy s) {
      const PairCounts& c = r.pairs[static_cast<std::size_t>(agents::WouldGo::bit(s, 0))];
      return std::pair<std::uint64_t, std::uint64_t>{c.going[1], c.samples + r.ball_unknown};
    };
    std::string csv = "strategy,quality,fov_deg,seed,success,n\n";
    std::map<std::string, std::vector<std::pair<std::uint64_t, std::uint64_t>>> cell_sums;
    for (const auto& [strategy, name] : strategies) {
      auto& sums = cell_sums[name];
      sums.assign(static_cast<std::size_t>(cells), {0, 0});
      for (int u = 0; u < cells * seeds; ++u) {
        const auto [success, n] = counts(runs[static_cast<std::size_t>(u)], strategy);
        csv += name + "," + fixed(o_.qualities[static_cast<std::size_t>(u / (f_count * seeds))], 2) + "," +
               fixed(o_.fovs_deg[static_cast<std::size_t>(u / seeds % f_count)], 0) + "," + std::to_string(u % seeds) +
               "," + std::to_string(success) + "," + std::to_string(n) + "\n";
        sums[static_cast<std::size_t>(u / seeds)].first += success;
        sums[static_cast<std::size_t>(u / seeds)].second += n;
      }
    }
    if (auto ok = save("fig_7_12.csv", csv); !ok) return ok.error();
    std::string text = "Fig. 7.12: exactly one robot intends (%), homogeneous team, learned model; rows: field of view, "
                       "columns: radio quality " + fixed(o_.qualities.front(), 1) + " .. " + fixed(o_.qualities.back(), 1) + "\n";
    int worse = 0;
    for (const auto& [strategy, name] : strategies) {
      std::string heat = "quality,fov_deg,success_percent\n";
      text += "  " + name + "\n";
      for (int f = 0; f < f_count; ++f) {
        char label[32];
        std::snprintf(label, sizeof label, "    %5.0f deg ", o_.fovs_deg[static_cast<std::size_t>(f)]);
        text += label;
        for (int q = 0; q < q_count; ++q) {
          const auto [success, n] = cell_sums[name][static_cast<std::size_t>(q * f_count + f)];
          const double rate = share(success, n);
          heat += fixed(o_.qualities[static_cast<std::size_t>(q)], 2) + "," +
                  fixed(o_.fovs_deg[static_cast<std::size_t>(f)], 0) + "," + fixed(100 * rate, 2) + "\n";
          char v[8];
          std::snprintf(v, sizeof v, "%4.0f", 100 * rate);
          text += v;
        }
        text += "\n";
      }
      if (auto ok = save("fig_7_12_" + name + ".csv", heat); !ok) return ok.error();
    }
    // the goal: shared belief nowhere significantly below the better of the seed's other two
    for (int c = 0; c < cells; ++c) {
      const auto [s, n] = cell_sums["implicit_shared_belief"][static_cast<std::size_t>(c)];
      double best = 0;
      for (const char* other : {"explicit", "implicit_no_comm"}) {
        const auto [os, on] = cell_sums[other][static_cast<std::size_t>(c)];
        best = std::max(best, share(os, on));
      }
      worse += ci95(s, n)[1].get<double>() < best;
    }
    text += "  cells where shared belief is significantly below the better of explicit and no-comm (95 %): " +
            std::to_string(worse) + " of " + std::to_string(cells) + "\n";
    if (plots()) {
      if (auto ok = detail::plot(o_.out_dir, "fig_7_12", fig_7_12_script()); !ok) return ok.error();
    }
    return text;
  }

  std::string fig_7_12_script() const {
    const double dq = o_.qualities.size() > 1 ? (o_.qualities.back() - o_.qualities.front()) / (o_.qualities.size() - 1) : 0.1;
    const double df = o_.fovs_deg.size() > 1 ? (o_.fovs_deg.back() - o_.fovs_deg.front()) / (o_.fovs_deg.size() - 1) : 45;
    std::string s = "set terminal pngcairo size 1500,520 font 'Sans,11'\nset output 'fig_7_12.png'\n"
                    "set multiplot layout 1,3 title 'Fig. 7.12: exactly one robot intends (%), three AGILO, learned model'\n"
                    "set xlabel 'communication quality'\nset ylabel 'field of view (deg)'\nset cbrange [0:100]\n"
                    "set palette rgbformulae 22,13,10\nunset grid\n";
    s += "set xrange [" + fixed(o_.qualities.front() - dq / 2, 3) + ":" + fixed(o_.qualities.back() + dq / 2, 3) + "]\n";
    s += "set yrange [" + fixed(o_.fovs_deg.front() - df / 2, 1) + ":" + fixed(o_.fovs_deg.back() + df / 2, 1) + "]\n";
    for (const auto& [name, title] : {std::pair{"explicit", "explicit"}, std::pair{"implicit_no_comm", "implicit, no communication"},
                                      std::pair{"implicit_shared_belief", "implicit, shared belief"}})
      s += std::string("set title '") + title + "'\nplot 'fig_7_12_" + name + ".csv' using 1:2:3 with image notitle\n";
    s += "unset multiplot\n";
    return s;
  }

  // Q2, Q3: robots at rest decide; then each one's approach is rolled out from that instant
  UnitResult configuration(const sim::MatchModel& model, const std::string& team, bool random_ball, int index) {
    UnitResult out;
    const std::uint64_t seed = unit_seed(o_.seed, team, random_ball ? "static-random-ball" : "static-fixed-ball");
    detail::Draws draws(seed, static_cast<std::uint64_t>(index));
    TeamLab lab(model, detail::chain_seed(seed, static_cast<std::uint64_t>(index)), draws);
    // the seed's fixed goal: the centre spot
    const Eigen::Vector2d ball = random_ball ? lab.random_point(kClearance_m) : Eigen::Vector2d::Zero();
    lab.sim().place_ball({ball.x(), ball.y()});
    lab.place_robots(ball);
    lab.start_bots([](std::size_t) { return std::make_unique<StandBrain>(); });
    const auto warm_up = std::max(1L, std::lround(o_.warm_up_s / model.rates.control_cycle_s));
    for (long c = 0; c < warm_up; ++c) lab.cycle();
    if (!tally(lab, out)) {
      // nobody sees the ball nor has heard of it: no decision to judge
      out.ball_unknown = 1;
      return out;
    }
    // what each decided, before anything moves
    std::vector<agents::WouldGo> decided;
    std::vector<std::vector<agents::Candidate>> predicted;
    std::vector<sim::Pose2> poses;
    std::vector<std::array<double, 5>> errors;  // of each robot's belief at the decision
    for (std::size_t k = 0; k < lab.size(); ++k) {
      poses.push_back(lab.sim().state().robots[lab.id(k).value].pose);
      const agents::BeliefState& b = lab.bot(k).belief();
      const Eigen::Vector3d own = b.own_pose();
      const sim::Pose2& p = poses.back();
      const agents::PointEstimate be = b.ball();
      errors.push_back({std::hypot(own.x() - p.x, own.y() - p.y), std::abs(std::remainder(own.z() - p.theta, 2 * kPi)),
                        b.own_speed_mps(), b.ball_known() ? (be.position - ball).norm() : -1.0,
                        b.ball_known() ? be.velocity.norm() : -1.0});
      decided.push_back(lab.bot(k).last_would_go());
      predicted.push_back(lab.bot(k).last_coordination().times);
    }
    const sim::SimulationSnapshot at = lab.sim().snapshot();
    std::vector<double> measured(lab.size(), kInf);
    std::map<std::uint32_t, double> measured_by_number;
    for (std::size_t k = 0; k < lab.size(); ++k) {
      lab.sim().restore(at);
      measured[k] = lab.approach(k, o_.approach_timeout_s, o_.others_stand);
      measured_by_number[lab.number(k)] = measured[k];
      out.unreachable += !std::isfinite(measured[k]);
      out.sim_s += std::isfinite(measured[k]) ? measured[k] : o_.approach_timeout_s;
    }
    out.sim_s += o_.warm_up_s;
    const double quickest = *std::min_element(measured.begin(), measured.end());
    if (!random_ball && index < o_.ceiling_configurations && std::isfinite(quickest)) {
      // the same instant again under other noise: how often each robot turns out quickest
      std::vector<int> wins(lab.size(), 0);
      auto count = [&](const std::vector<double>& t) {
        const double best = *std::min_element(t.begin(), t.end());
        for (std::size_t k = 0; k < t.size(); ++k) wins[k] += std::isfinite(best) && t[k] <= best + o_.tie_s;
      };
      count(measured);
      for (int r = 1; r <= o_.ceiling_repeats; ++r) {
        std::vector<double> again(lab.size(), kInf);
        for (std::size_t k = 0; k < lab.size(); ++k) {
          lab.sim().restore(at);
          lab.sim().reseed_noise(detail::chain_seed(seed ^ static_cast<std::uint64_t>(index), static_cast<std::uint64_t>(r)));
          again[k] = lab.approach(k, o_.approach_timeout_s, o_.others_stand);
          out.sim_s += std::isfinite(again[k]) ? again[k] : o_.approach_timeout_s;
        }
        count(again);
      }
      out.ceiling_sum += *std::max_element(wins.begin(), wins.end()) / static_cast<double>(o_.ceiling_repeats + 1);
      out.ceiling_n = 1;
    }
    if (!std::isfinite(quickest)) {
      out.unmeasurable = 1;
    } else {
      for (int b = 0; b < kPairs; ++b) {
        PairCounts& c = out.pairs[static_cast<std::size_t>(b)];
        for (std::size_t k = 0; k < lab.size(); ++k) {
          if (!(decided[k].judged >> b & 1u)) continue;
          ++c.decisions;
          const std::uint32_t named = decided[k].named[static_cast<std::size_t>(b)];
          const auto it = measured_by_number.find(named);
          if (it == measured_by_number.end() || !(it->second <= quickest + o_.tie_s)) continue;
          ++c.correct;
          for (const auto& [n, t] : measured_by_number)
            if (n != named && std::abs(t - it->second) <= o_.tie_s) {
              ++c.ties;
              break;
            }
        }
      }
      // the playing pair (shared belief, learned): its predictions against the roll-outs
      for (const auto& times : predicted)
        for (const agents::Candidate& cand : times) {
          const auto it = measured_by_number.find(cand.number);
          if (it == measured_by_number.end() || !std::isfinite(it->second)) continue;
          out.abs_error_sum_s += std::abs(cand.time_s - it->second);
          ++out.predictions;
        }
    }
    const int learned = agents::WouldGo::bit(agents::Strategy::kImplicitSharedBelief, 0);
    const int distance = agents::WouldGo::bit(agents::Strategy::kImplicitSharedBelief, 3);
    char row[320];
    for (std::size_t k = 0; k < lab.size(); ++k) {
      const sim::Pose2& p = poses[k];
      // the learned model on the true state (its own error) and on the robot's belief (with estimation's)
      const double on_truth = learned_models().time_to_ball(
          lab.type(k).name, detail::limits_of(lab.type(k), model.ball.radius_m), {p.x, p.y, p.theta, 0, 0},
          {ball.x(), ball.y(), 0, 0, model.ball.rolling_resistance * 9.81}, {model.field.half_length(), 0});
      double on_belief = kInf;
      for (const agents::Candidate& cand : predicted[k])
        if (cand.number == lab.number(k)) on_belief = cand.time_s;
      std::snprintf(row, sizeof row, "%s,%s,%d,%u,%s,%.3f,%.3f,%.3f,%s,%.2f,%s,%u,%u,%.3f,%.3f,%.3f,%.3f,%.3f\n", team.c_str(),
                    random_ball ? "random" : "fixed", index, lab.number(k), lab.type(k).name.c_str(), p.x, p.y,
                    p.theta, std::isfinite(measured[k]) ? fixed(measured[k], 2).c_str() : "", on_truth,
                    std::isfinite(on_belief) ? fixed(on_belief, 2).c_str() : "",
                    decided[k].named[static_cast<std::size_t>(learned)],
                    decided[k].named[static_cast<std::size_t>(distance)], errors[k][0], errors[k][1], errors[k][2],
                    errors[k][3], errors[k][4]);
      out.csv += row;
    }
    return out;
  }

  static std::string fixed(double v, int decimals) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
    return buf;
  }

  // Wilson's score interval of a share, 95 %
  static json ci95(std::uint64_t hits, std::uint64_t n) {
    const auto [low, high] = detail::wilson95(hits, n);
    return json::array({low, high});
  }
  static double share(std::uint64_t hits, std::uint64_t n) { return n ? static_cast<double>(hits) / static_cast<double>(n) : 0.0; }

  static json cell(const PairCounts& dynamic, const PairCounts& fixed_ball, const PairCounts& random_ball) {
    json intending = json::object();
    for (std::size_t k = 0; k < dynamic.going.size(); ++k)
      intending[k == 4 ? "4+" : std::to_string(k)] = share(dynamic.going[k], dynamic.samples);
    return {{"agree", share(dynamic.agree, dynamic.samples)},
            {"agree_ci95", ci95(dynamic.agree, dynamic.samples)},
            {"n", dynamic.samples},
            {"disagree_named_nobody", share(dynamic.some_named_nobody, dynamic.samples)},
            {"intending", intending},
            {"quickest", share(fixed_ball.correct, fixed_ball.decisions)},
            {"quickest_ci95", ci95(fixed_ball.correct, fixed_ball.decisions)},
            {"n_quickest", fixed_ball.decisions},
            {"quickest_ties", share(fixed_ball.ties, fixed_ball.decisions)},
            {"agree_static", share(fixed_ball.agree, fixed_ball.samples)},
            {"quickest_random_ball", share(random_ball.correct, random_ball.decisions)},
            {"quickest_random_ball_ci95", ci95(random_ball.correct, random_ball.decisions)},
            {"n_quickest_random_ball", random_ball.decisions},
            {"agree_static_random_ball", share(random_ball.agree, random_ball.samples)}};
  }

  json team_json(const UnitResult& dynamic, const UnitResult& fixed_ball, const UnitResult& random_ball) const {
    auto pair = [](const UnitResult& r, agents::Strategy s, int m) -> const PairCounts& {
      return r.pairs[static_cast<std::size_t>(agents::WouldGo::bit(s, m))];
    };
    const agents::Strategy shared = agents::Strategy::kImplicitSharedBelief;
    json t = cell(pair(dynamic, shared, 0), pair(fixed_ball, shared, 0), pair(random_ball, shared, 0));
    json by_model = json::object();
    for (int m = 0; m < 4; ++m) {
      std::string key = agents::time_model_names()[static_cast<std::size_t>(m)];
      std::replace(key.begin(), key.end(), '-', '_');
      by_model[key] = cell(pair(dynamic, shared, m), pair(fixed_ball, shared, m), pair(random_ball, shared, m));
    }
    t["by_time_model"] = by_model;
    json by_strategy = json::object();  // the learned model under every strategy
    for (int s = 0; s < agents::kStrategyCount; ++s) {
      std::string key = agents::strategy_names()[static_cast<std::size_t>(s)];
      std::replace(key.begin(), key.end(), '-', '_');
      const auto strategy = static_cast<agents::Strategy>(s);
      by_strategy[key] = cell(pair(dynamic, strategy, 0), pair(fixed_ball, strategy, 0), pair(random_ball, strategy, 0));
    }
    t["by_strategy"] = by_strategy;
    const std::uint64_t predictions = fixed_ball.predictions + random_ball.predictions;
    t["prediction_mae_s"] =
        predictions ? (fixed_ball.abs_error_sum_s + random_ball.abs_error_sum_s) / static_cast<double>(predictions) : 0.0;
    t["unreachable_approaches"] = fixed_ball.unreachable + random_ball.unreachable;
    t["unmeasurable_configurations"] = fixed_ball.unmeasurable + random_ball.unmeasurable;
    t["quickest_ceiling"] = fixed_ball.ceiling_n ? fixed_ball.ceiling_sum / static_cast<double>(fixed_ball.ceiling_n) : 0.0;
    t["n_ceiling"] = fixed_ball.ceiling_n;
    t["ball_unknown_samples"] = dynamic.ball_unknown;
    t["ball_unknown_configurations"] = fixed_ball.ball_unknown;
    t["ball_unknown_configurations_random_ball"] = random_ball.ball_unknown;
    return t;
  }

  static std::string percent(double share) { return fixed(100 * share, 1) + " %"; }

  std::string summary(const std::string& team, const json& t) const {
    std::string s = "  " + team + " (dynamic " + std::to_string(t["n"].get<std::uint64_t>()) + " samples, static " +
                    std::to_string(t["n_quickest"].get<std::uint64_t>()) + " decisions)\n";
    auto seed = [&team](const std::map<std::string, SeedCell>& table, bool agree) {
      const auto v = seed_share(table, team, agree);
      return v ? percent(*v) : std::string("—");
    };
    const json& d = t["by_time_model"]["distance"];
    s += "    chose the same robot   learned " + percent(t["agree"].get<double>()) + " (seed " +
         seed(kSeedModel, true) + ")   distance " + percent(d["agree"].get<double>()) + " (seed " +
         seed(kSeedDistance, true) + ")\n";
    s += "    chose the quickest     learned " + percent(t["quickest"].get<double>()) + " (seed " +
         seed(kSeedModel, false) + ")   distance " + percent(d["quickest"].get<double>()) + " (seed " +
         seed(kSeedDistance, false) + ")\n";
    s += "    random ball: quickest  learned " + percent(t["quickest_random_ball"].get<double>()) + "   distance " +
         percent(d["quickest_random_ball"].get<double>()) + "; learned model's MAE on the roll-outs " +
         fixed(t["prediction_mae_s"].get<double>(), 3) + " s\n";
    s += "    the ceiling of \"quickest\" (the likeliest quickest robot's share of " +
         std::to_string(o_.ceiling_repeats + 1) + " roll-outs, " + std::to_string(t["n_ceiling"].get<std::uint64_t>()) +
         " configurations): " + percent(t["quickest_ceiling"].get<double>()) + "\n";
    return s;
  }

  static std::string table_csv(const json& table) {
    std::string csv = "cell,seed_learned,learned,seed_distance,distance\n";
    for (const auto& [team, t] : table.items()) {
      auto seed = [&team](const std::map<std::string, SeedCell>& table, bool agree) {
        const auto v = seed_share(table, team, agree);
        return v ? fixed(100 * *v, 1) : std::string();
      };
      std::string label = team == "mixed_2_1" ? "mixed 2+1" : team;  // gnuplot reads _ as a subscript
      for (const char* what : {"agree", "quickest"}) {
        const bool agree = std::string(what) == "agree";
        csv += label + " " + what + "," + seed(kSeedModel, agree) + "," + fixed(100 * t[what].get<double>(), 1) +
               "," + seed(kSeedDistance, agree) + "," +
               fixed(100 * t["by_time_model"]["distance"][what].get<double>(), 1) + "\n";
      }
    }
    return csv;
  }

  static std::string table_script() {
    return "set title 'Table 7.1: implicit coordination with shared belief'\n"
           "set style data histograms\nset style histogram clustered gap 1\nset style fill solid 0.7\n"
           "set boxwidth 0.9\nset ylabel 'share of decisions (%)'\nset yrange [0:105]\nset xtics rotate by -20\n"
           "set key below horizontal\nset rmargin 10\n"
           "plot 'table_7_1.csv' using 2:xtic(1) title 'seed, learned model', '' using 3 title 'ours, learned model', "
           "'' using 4 title 'seed, distance', '' using 5 title 'ours, distance'\n";
  }

  Ch7Options o_;
  double sim_s_ = 0;
  std::map<double, UnitResult> noisy_runs_;  // the homogeneous dynamic runs at each Fig. 7.9 noise
  std::map<std::string, json> store_;        // finished units by key (units.jsonl, or the shards')
  std::size_t resumed_available_ = 0;
  detail::UnitStore store_file_;
  std::string store_error_;  // the first unit that could not be kept: the run fails at its end
  std::mutex store_error_mutex_;
  bool merging_ = false;
  json shard_runs_;
  std::atomic<int> computed_{0};  // units run here (from the workers)
  int resumed_ = 0;
  std::string fingerprint_;  // of this run's set-up and build (open_store)
};

}  // namespace

Result<std::string> reproduce_ch7(const Ch7Options& options) { return Chapter7(options).run(); }

Result<std::string> merge_ch7(const std::vector<std::string>& shard_dirs, const std::string& out_dir, int jobs,
                              const std::function<void(const std::string&)>& progress) {
  std::vector<std::string> dirs;
  auto read = detail::read_shards(shard_dirs, "ch7", dirs);
  if (!read) return read.error();
  const std::vector<json>& manifests = *read;
  Ch7Options o = options_of(manifests.front()["options"]);
  o.out_dir = out_dir;
  o.jobs = jobs;
  o.progress = progress;
  if (fingerprint(o) != manifests.front()["fingerprint"].get<std::string>())
    return Error{"the shards were run by another build of midsize-learn or with another config: merge with the same one"};
  std::map<std::string, json> units;
  json runs = json::array();
  for (std::size_t k = 0; k < manifests.size(); ++k) {
    runs.push_back(manifests[k]["run"]);
    auto lines = detail::read_units(dirs[k]);
    if (!lines) return lines.error();
    for (json& u : *lines) {
      const std::string key = u["key"];
      units[key] = std::move(u["result"]);
    }
  }
  try {
    return Chapter7(o, std::move(units), std::move(runs)).run();
  } catch (const std::exception& e) {
    return Error{e.what(), out_dir};
  }
}

}  // namespace midsize::experiments
