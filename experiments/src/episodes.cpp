#include "midsize/experiments/episodes.hpp"

#include <algorithm>
#include <atomic>
#include <mutex>
#include <cmath>
#include <numbers>
#include <thread>

#include "detail/draws.hpp"
#include "detail/lab.hpp"
#include "midsize/agents/action_models.hpp"
#include "midsize/agents/agilo.hpp"
#include "midsize/agents/belief.hpp"
#include "midsize/agents/bot.hpp"
#include "midsize/agents/sparrow.hpp"
#include "midsize/sim/match_loader.hpp"
#include "midsize/sim/simulation.hpp"
#include "midsize/wire/convert.hpp"

namespace midsize::experiments {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kSampleInterval_s = 0.1;  // the seed's 10 Hz
constexpr double kGravity_mps2 = 9.81;

double wrap(double a) {
  while (a > kPi) a -= 2 * kPi;
  while (a < -kPi) a += 2 * kPi;
  return a;
}

using detail::limits_of;

v1::Welcome welcome_of(const sim::MatchModel& model) {
  v1::Welcome w;
  w.set_team(0);
  w.set_number(static_cast<std::uint32_t>(model.robots[0].number));
  *w.mutable_match() = wire::match_info(model, model.mode);
  return w;
}

// One chain: a simulation of the lab whose robot runs `count` episodes, each
// starting where the last one ended.
class Chain {
 public:
  Chain(const sim::MatchModel& lab, const GatherOptions& o, std::uint32_t chain)
      : options_(o), chain_(chain), model_(lab), draws_(o.seed, chain) {
    model_.seed = detail::chain_seed(o.seed, chain);  // the simulation's own noise streams
    if (o.noise_seed != 0) model_.seed = detail::chain_seed(model_.seed, o.noise_seed);
    sim_ = std::make_unique<sim::Simulation>(model_);
    const sim::RobotTypeDef& type = model_.type_of(sim::RobotId{0});
    limits_ = limits_of(type, model_.ball.radius_m);
    // the ball waits outside the barrier: these actions do not involve it
    sim_->place_ball({0.0, model_.field.half_width() + model_.field.boundary_m + 1.0});
    const Goal start = random_goal();
    sim_->place_robot(sim::RobotId{0}, {start.x_m, start.y_m, start.theta_rad});
    if (o.drive == Drive::kBelief) belief_.emplace(welcome_of(model_));
    welcome_ = welcome_of(model_);
  }

  std::vector<Episode> run(int count, double& sim_seconds) {
    std::vector<Episode> out;
    for (int k = 0; k < count; ++k) {
      out.push_back(episode(static_cast<std::uint32_t>(k)));
      sim_seconds += out.back().duration_s;
      if (!out.back().reached) {
        // a robot that timed out may be stuck (wedged in a goal): the chain goes on from a new start
        const Goal start = random_goal();
        sim_->place_robot(sim::RobotId{0}, {start.x_m, start.y_m, start.theta_rad});
      }
    }
    return out;
  }

 private:
  // where the ball lies when the robot stands at the goal pose: at its handler (and the gap beyond)
  sim::Vec2 ball_at(const Goal& g) const {
    const double reach =
        0.5 * model_.type_of(sim::RobotId{0}).length_m + model_.ball.radius_m + options_.ball_gap_m;
    return {g.x_m + reach * std::cos(g.theta_rad), g.y_m + reach * std::sin(g.theta_rad)};
  }

  // a goal whose ball (in the collision experiment) lies inside the field
  // and clear of the robot where it stands
  Goal next_goal() {
    for (;;) {
      const Goal g = random_goal();
      if (options_.action == Action::kApproachBall) {
        // the ball rolls out and stops inside the field: leaving it is the referee's business
        const double decel = model_.ball.rolling_resistance * 9.81;
        const double run = g.v_mps * g.v_mps / (2 * decel);
        const double sx = g.x_m + run * std::cos(g.theta_rad), sy = g.y_m + run * std::sin(g.theta_rad);
        const sim::Pose2& p = sim_->state().robots[0].pose;
        if (std::abs(sx) < model_.field.half_length() - options_.goal_inset_m &&
            std::abs(sy) < model_.field.half_width() - options_.goal_inset_m &&
            std::hypot(g.x_m - p.x, g.y_m - p.y) > 0.6)
          return g;
        continue;
      }
      if (!options_.ball_at_goal) return g;
      const sim::Vec2 b = options_.action == Action::kApproachBall ? sim::Vec2{g.x_m, g.y_m} : ball_at(g);
      const sim::Pose2& p = sim_->state().robots[0].pose;
      if (std::abs(b.x) < model_.field.half_length() && std::abs(b.y) < model_.field.half_width() &&
          std::hypot(b.x - p.x, b.y - p.y) > 0.6)
        return g;
    }
  }

  Goal random_goal() {
    const double hx = model_.field.half_length() - options_.goal_inset_m;
    const double hy = model_.field.half_width() - options_.goal_inset_m;
    Goal g;
    g.x_m = draws_.uniform(-hx, hx);
    g.y_m = draws_.uniform(-hy, hy);
    g.theta_rad = draws_.uniform(-kPi, kPi);
    g.v_mps = draws_.uniform(0.0, options_.max_goal_speed_mps);
    if (options_.action == Action::kGoToPosition || options_.action == Action::kDribbleBall) {
      g.theta_rad = 0;  // a position has no heading: not drawn into the features
      g.v_mps = 0;
    }
    if (options_.action == Action::kApproachBall) {
      // the ball's speed: still (a dead ball, a set piece) or rolling; both drawn, whichever is used
      const bool still = draws_.uniform(0.0, 1.0) < options_.still_ball_share;
      const double rolling = draws_.uniform(0.0, options_.max_ball_speed_mps);
      g.v_mps = still ? 0.0 : rolling;
      g.target_x_m = model_.field.half_length();  // the bot shoots at the opponents' goal
      g.target_y_m = 0;
      g.limits = limits_;
      g.ball_deceleration_mps2 = model_.ball.rolling_resistance * kGravity_mps2;
    }
    return g;
  }

  Sample sample(double t_s) const {
    const sim::RobotState& r = sim_->state().robots[0];
    Sample s;
    s.t_s = t_s;
    s.x_m = r.pose.x;
    s.y_m = r.pose.y;
    s.theta_rad = r.pose.theta;
    s.vx_mps = r.velocity.x;
    s.vy_mps = r.velocity.y;
    s.omega_radps = r.omega_radps;
    const sim::BallState& ball = sim_->state().ball;
    s.ball_x_m = ball.position.x;
    s.ball_y_m = ball.position.y;
    s.ball_vx_mps = ball.velocity.x;
    s.ball_vy_mps = ball.velocity.y;
    if (bot_) {
      const Eigen::Vector3d p = bot_->belief().own_pose();
      s.belief_x_m = p.x();
      s.belief_y_m = p.y();
      s.belief_theta_rad = p.z();
      s.belief_v_mps = bot_->belief().own_speed_mps();
    } else if (belief_) {
      const Eigen::Vector3d p = belief_->own_pose();
      s.belief_x_m = p.x();
      s.belief_y_m = p.y();
      s.belief_theta_rad = p.z();
      s.belief_v_mps = belief_->own_speed_mps();
    } else {
      s.belief_x_m = s.x_m;
      s.belief_y_m = s.y_m;
      s.belief_theta_rad = s.theta_rad;
      s.belief_v_mps = r.velocity.x * std::cos(r.pose.theta) + r.velocity.y * std::sin(r.pose.theta);
    }
    return s;
  }

  bool ball_at_handler() const { return detail::ball_at_handler(*sim_, model_, sim::RobotId{0}); }

  bool reached(const Goal& g) const {
    // a kick is the ball at the plate, even when it is gone by the cycle's end
    if (options_.action == Action::kApproachBall)
      return ball_at_handler() || sim_->state().counters.kicks != kicks_at_start_;
    if (options_.action == Action::kDribbleBall) {
      const sim::Vec2 b = sim_->state().ball.position;
      return std::hypot(g.x_m - b.x, g.y_m - b.y) <= options_.position_tolerance_m;
    }
    const sim::RobotState& r = sim_->state().robots[0];
    const double d = std::hypot(g.x_m - r.pose.x, g.y_m - r.pose.y);
    if (d > options_.position_tolerance_m) return false;
    if (options_.action == Action::kGoToPosition) return true;
    return std::abs(wrap(g.theta_rad - r.pose.theta)) <= options_.heading_tolerance_rad;
  }

  /// The robot's true forward speed (the belief's when driven from it).
  double forward_speed() const {
    if (belief_) return belief_->own_speed_mps();
    const sim::RobotState& r = sim_->state().robots[0];
    return r.velocity.x * std::cos(r.pose.theta) + r.velocity.y * std::sin(r.pose.theta);
  }

  agents::Action act(const Goal& g) {
    Eigen::Vector3d pose;
    if (belief_) {
      pose = belief_->own_pose();
    } else {
      const sim::Pose2& p = sim_->state().robots[0].pose;
      pose = {p.x, p.y, p.theta};
    }
    switch (options_.action) {
      case Action::kGoToPose:
        return agents::agilo::go_to_pose(limits_, pose,
                                         {{g.x_m, g.y_m}, g.theta_rad, g.v_mps});
      case Action::kGoToPosition:
        return agents::sparrow::go_to_position(limits_, pose, {g.x_m, g.y_m});
      case Action::kDribbleBall:
        return agents::agilo::dribble_ball(limits_, pose, forward_speed(), {g.x_m, g.y_m});
      case Action::kApproachBall:
        break;
    }
    return {};
  }

  // the whole bot, its brain and belief, on this cycle's percept; driven
  // from the true state, its percept carries the true pose and ball
  sim::Command bot_command() {
    sim::Percept p = sim_->percept(sim::RobotId{0});
    if (options_.drive == Drive::kTrueState) {
      const sim::WorldState& w = sim_->state();
      p.own_pose = w.robots[0].pose;
      p.ball_seen = true;
      p.ball_position = w.ball.position;
      p.observed_time_s = w.time_s;
    }
    v1::Percept wire_percept;
    v1::RefereeState running;
    running.set_state(v1::GAME_STATE_RUNNING);
    running.set_phase(v1::MATCH_PHASE_FIRST_HALF);
    running.set_play(v1::PLAY_STATE_RUNNING);
    wire::to_wire(p, running, wire_percept);
    // the command's radio payload is a view of the bot's message: it must live until submitted
    bot_reply_ = bot_->step(wire_percept);
    return wire::from_wire(bot_reply_);
  }

  void perceive() {
    if (!belief_) return;
    v1::Percept p;
    wire::to_wire(sim_->percept(sim::RobotId{0}), v1::RefereeState{}, p);
    belief_->update(p);
  }

  // approachBall's run-up: a random command for a random time (drawn from
  // the chain's stream), so the approach starts in motion
  void run_up() {
    if (options_.action != Action::kApproachBall || options_.approach_run_up_max_s <= 0 ||
        options_.approach_run_up_share <= 0)
      return;
    // drawn whether or not it runs up, so one choice does not shift the later draws
    const bool runs_up = draws_.uniform(0.0, 1.0) < options_.approach_run_up_share;
    const double length_s = draws_.uniform(0.0, options_.approach_run_up_max_s);
    const sim::RobotTypeDef& type = model_.type_of(sim::RobotId{0});
    sim::Command c;
    c.v_mps = draws_.uniform(-type.max_reverse_speed_mps, type.max_speed_mps);
    c.omega_radps = draws_.uniform(-type.max_omega_radps, type.max_omega_radps);
    if (!runs_up) return;
    const double until_s = sim_->state().time_s + length_s;
    while (sim_->state().time_s < until_s - 1e-9) {
      sim_->submit(sim::RobotId{0}, c);
      sim_->advance_cycle();
    }
  }

  Episode episode(std::uint32_t index) {
    Episode e;
    e.chain = chain_;
    e.index = index;
    e.action = options_.action;
    run_up();
    e.goal = next_goal();
    const double t0 = sim_->state().time_s;
    sim::Vec2 ball_start{};
    std::uint64_t touches_before = 0;
    if (options_.ball_at_goal) {
      ball_start = ball_at(e.goal);
      sim_->place_ball(ball_start);
      touches_before = sim_->state().counters.ball_touches;
    }
    kicks_at_start_ = sim_->state().counters.kicks;
    if (options_.action == Action::kDribbleBall && !ball_at_handler()) {
      // the ball in the rail: just in front of the kicker plate
      const sim::Pose2& p = sim_->state().robots[0].pose;
      const double reach = 0.5 * model_.type_of(sim::RobotId{0}).length_m + model_.ball.radius_m;
      sim_->place_ball({p.x + reach * std::cos(p.theta), p.y + reach * std::sin(p.theta)});
    }
    if (options_.action == Action::kApproachBall) {
      sim_->place_ball({e.goal.x_m, e.goal.y_m},
                       {e.goal.v_mps * std::cos(e.goal.theta_rad), e.goal.v_mps * std::sin(e.goal.theta_rad)});
      // a fresh bot each episode: it starts the action knowing nothing of the last one
      const bool agilo = model_.type_of(sim::RobotId{0}).name == "agilo";
      bot_ = std::make_unique<agents::Bot>(welcome_, [agilo](const agents::Roster& roster) {
        return agilo ? agents::agilo::make_brain(roster) : agents::sparrow::make_brain(roster);
      });
    }
    double next_sample = 0;
    perceive();
    for (;;) {
      const double t = sim_->state().time_s - t0;
      if (options_.ball_at_goal && !e.ball_disturbed) {
        const sim::BallState& b = sim_->state().ball;
        e.ball_disturbed = sim_->state().counters.ball_touches != touches_before ||
                           std::hypot(b.position.x - ball_start.x, b.position.y - ball_start.y) >
                               options_.ball_moved_tolerance_m;
      }
      if (reached(e.goal)) {
        e.reached = true;
        e.duration_s = t;
        break;
      }
      if (t >= options_.timeout_s) {
        e.duration_s = t;
        break;
      }
      if (options_.action == Action::kDribbleBall) {
        const sim::RobotState& r = sim_->state().robots[0];
        const sim::Vec2 b = sim_->state().ball.position;
        if (std::hypot(b.x - r.pose.x, b.y - r.pose.y) > 0.6) {  // out of the rail: not dribbled
          e.ball_lost = true;
          e.duration_s = t;
          break;
        }
      }
      if (t >= next_sample - 1e-9) {
        e.samples.push_back(sample(t));
        next_sample += kSampleInterval_s;
      }
      sim::Command c;
      if (bot_) {
        c = bot_command();
      } else {
        const agents::Action a = act(e.goal);
        c.v_mps = a.v_mps;
        c.omega_radps = a.omega_radps;
      }
      sim_->submit(sim::RobotId{0}, c);
      sim_->advance_cycle();
      perceive();
    }
    return e;
  }

  GatherOptions options_;
  std::uint32_t chain_;
  sim::MatchModel model_;
  detail::Draws draws_;
  std::unique_ptr<sim::Simulation> sim_;
  agents::MotionLimits limits_;
  std::optional<agents::BeliefState> belief_;
  v1::Welcome welcome_;
  std::unique_ptr<agents::Bot> bot_;  // approachBall: the whole bot
  v1::Command bot_reply_;              // its latest command, which the submitted one refers to
  std::uint64_t kicks_at_start_ = 0;
};

}  // namespace

const char* name(Action action) {
  switch (action) {
    case Action::kGoToPose: return "goToPose";
    case Action::kGoToPosition: return "goToPosition";
    case Action::kApproachBall: return "approachBall";
    case Action::kDribbleBall: return "dribbleBall";
  }
  return "?";
}

const char* robot_of(Action action) {
  switch (action) {
    case Action::kGoToPose: return "agilo";
    case Action::kGoToPosition: return "sparrow";
    case Action::kApproachBall: return "";
    case Action::kDribbleBall: return "agilo";
  }
  return "";
}

std::string robot_for(const GatherOptions& options) {
  const std::string own = robot_of(options.action);
  return own.empty() ? (options.robot.empty() ? "agilo" : options.robot) : own;
}

Result<Action> parse_action(const std::string& text) {
  for (Action a : {Action::kGoToPose, Action::kGoToPosition, Action::kApproachBall, Action::kDribbleBall})
    if (text == name(a)) return a;
  return Result<Action>::failure("unknown action '" + text +
                                 "' (goToPose, goToPosition, approachBall, dribbleBall)");
}

Result<Gathered> gather(const GatherOptions& options) {
  sim::LoadOptions load;
  load.config_dir = options.config_dir;
  const std::string robot = robot_for(options);
  if (robot != "agilo" && robot != "sparrow")
    return Result<Gathered>::failure("unknown robot '" + robot + "' (agilo, sparrow)");
  sim::LoadResult lab = sim::load_match_file(detail::lab_file(options.config_dir, robot), load);
  if (!lab) return lab.error();
  if (options.episodes <= 0 || options.chain_length <= 0)
    return Result<Gathered>::failure("the number of episodes and the chain length must be positive");
  const int chains = (options.episodes + options.chain_length - 1) / options.chain_length;
  std::vector<std::vector<Episode>> results(static_cast<std::size_t>(chains));
  std::vector<double> seconds(static_cast<std::size_t>(chains), 0.0);
  std::atomic<int> next{0};
  int episodes_done = 0;
  std::mutex progress_mutex;
  auto worker = [&] {
    for (int c; (c = next.fetch_add(1)) < chains;) {
      const int count = std::min(options.chain_length, options.episodes - c * options.chain_length);
      Chain chain(*lab, options, static_cast<std::uint32_t>(c));
      results[static_cast<std::size_t>(c)] = chain.run(count, seconds[static_cast<std::size_t>(c)]);
      if (options.progress) {
        const std::lock_guard<std::mutex> lock(progress_mutex);
        episodes_done += count;
        options.progress(episodes_done, options.episodes);
      }
    }
  };
  const int jobs = std::clamp(options.jobs, 1, chains);
  std::vector<std::thread> threads;
  for (int j = 1; j < jobs; ++j) threads.emplace_back(worker);
  worker();
  for (std::thread& t : threads) t.join();
  Gathered out;
  for (std::size_t c = 0; c < results.size(); ++c) {
    out.sim_seconds += seconds[c];
    for (Episode& e : results[c]) {
      out.dropped += !e.reached;
      out.ball_lost += e.ball_lost;
      out.episodes.push_back(std::move(e));
    }
  }
  return out;
}

std::vector<std::string> feature_names(Action action) {
  switch (action) {
    case Action::kGoToPose: return agents::go_to_pose_feature_names();
    case Action::kGoToPosition: return agents::go_to_position_feature_names();
    case Action::kApproachBall: return agents::approach_ball_feature_names();
    case Action::kDribbleBall: return agents::go_to_position_feature_names();
  }
  return {};
}

// one definition of each action's features: the bots' library, which predicts with them
std::vector<double> features(Action action, const Sample& s, const Goal& g) {
  const agents::RobotMotion robot{s.x_m, s.y_m, s.theta_rad, s.vx_mps, s.vy_mps};
  switch (action) {
    case Action::kGoToPose: return agents::go_to_pose_features(robot, g.x_m, g.y_m, g.theta_rad, g.v_mps);
    case Action::kGoToPosition: return agents::go_to_position_features(robot, g.x_m, g.y_m);
    case Action::kApproachBall:
      return agents::approach_ball_features(
          g.limits, robot, {s.ball_x_m, s.ball_y_m, s.ball_vx_mps, s.ball_vy_mps, g.ball_deceleration_mps2},
          {g.target_x_m, g.target_y_m});
    case Action::kDribbleBall: return agents::go_to_position_features(robot, g.x_m, g.y_m);
  }
  return {};
}

std::vector<std::string> direct_feature_names() {
  return {"x", "y", "phi", "v", "x_g", "y_g", "phi_g"};
}
std::vector<double> direct_features(const Sample& s, const Goal& g) {
  const double v = s.vx_mps * std::cos(s.theta_rad) + s.vy_mps * std::sin(s.theta_rad);
  return {s.x_m, s.y_m, s.theta_rad, v, g.x_m, g.y_m, g.theta_rad};
}
std::vector<std::string> translation_invariant_feature_names() {
  return {"dx", "dy", "phi", "v", "phi_g"};
}
std::vector<double> translation_invariant_features(const Sample& s, const Goal& g) {
  const double v = s.vx_mps * std::cos(s.theta_rad) + s.vy_mps * std::sin(s.theta_rad);
  return {g.x_m - s.x_m, g.y_m - s.y_m, s.theta_rad, v, g.theta_rad};
}

models::Dataset examples(const std::vector<Episode>& episodes, Action action, int per_episode,
                         const std::string& space) {
  models::Dataset d;
  d.relation = std::string(name(action));
  d.target = "time_s";
  d.features = space == "direct"      ? direct_feature_names()
               : space == "invariant" ? translation_invariant_feature_names()
               : space == "seed4"     ? std::vector<std::string>{"v", "dist", "angle_to", "angle_at"}
                                      : feature_names(action);
  for (const Episode& e : episodes) {
    if (!e.reached) continue;
    const std::size_t n = per_episode <= 0 ? e.samples.size()
                                           : std::min<std::size_t>(e.samples.size(), static_cast<std::size_t>(per_episode));
    for (std::size_t k = 0; k < n; ++k) {
      const Sample& s = e.samples[k];
      std::vector<double> f = space == "direct"      ? direct_features(s, e.goal)
                              : space == "invariant" ? translation_invariant_features(s, e.goal)
                                                     : features(action, s, e.goal);
      f.resize(d.features.size());  // "seed4": the first four of Table 4.1
      d.add(f, e.duration_s - s.t_s);
    }
  }
  return d;
}

models::Dataset collision_examples(const std::vector<Episode>& episodes) {
  models::Dataset d;
  d.relation = "agilo-goToPose-collision";
  d.features = feature_names(Action::kGoToPose);
  d.target = "outcome";
  d.classes = {"Fail", "Success"};
  for (const Episode& e : episodes) {
    if ((!e.reached && !e.ball_disturbed) || e.samples.empty()) continue;
    d.add(features(Action::kGoToPose, e.samples.front(), e.goal), e.ball_disturbed ? 0 : 1);
  }
  return d;
}

std::string episodes_csv(const std::vector<Episode>& episodes) {
  std::string out =
      "chain,index,action,reached,duration_s,goal_x_m,goal_y_m,goal_theta_rad,goal_v_mps,t_s,x_m,y_m,"
      "theta_rad,vx_mps,vy_mps,omega_radps,belief_x_m,belief_y_m,belief_theta_rad,belief_v_mps,ball_x_m,"
      "ball_y_m,ball_vx_mps,ball_vy_mps\n";
  char buf[640];
  for (const Episode& e : episodes) {
    for (const Sample& s : e.samples) {
      std::snprintf(buf, sizeof buf,
                    "%u,%u,%s,%d,%.2f,%.4f,%.4f,%.4f,%.4f,%.2f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,"
                    "%.4f,%.4f,%.4f,%.4f\n",
                    e.chain, e.index, name(e.action), e.reached ? 1 : 0, e.duration_s, e.goal.x_m,
                    e.goal.y_m, e.goal.theta_rad, e.goal.v_mps, s.t_s, s.x_m, s.y_m, s.theta_rad,
                    s.vx_mps, s.vy_mps, s.omega_radps, s.belief_x_m, s.belief_y_m,
                    s.belief_theta_rad, s.belief_v_mps, s.ball_x_m, s.ball_y_m, s.ball_vx_mps,
                    s.ball_vy_mps);
      out += buf;
    }
  }
  return out;
}

}  // namespace midsize::experiments
