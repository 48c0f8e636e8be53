#include "midsize/experiments/ch5.hpp"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <boost/math/distributions/students_t.hpp>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>
#include <thread>

#include "detail/draws.hpp"
#include "detail/jobs.hpp"
#include "detail/lab.hpp"
#include "detail/plot.hpp"
#include "midsize/agents/action_models.hpp"
#include "midsize/agents/agilo.hpp"
#include "midsize/agents/refinement.hpp"
#include "midsize/experiments/series.hpp"
#include "midsize/models/dataset.hpp"
#include "midsize/models/decision_tree.hpp"
#include "midsize/models/model_tree.hpp"
#include "midsize/sim/format.hpp"

namespace midsize::experiments {
namespace {

using json = nlohmann::json;
constexpr double kPi = std::numbers::pi;
constexpr double kMaxSpeedAtBall_mps = 0.3;  // the seed's range of the speed at the ball
constexpr double kTolerance_m = 0.10;        // the dribble's end: the ball this near the destination
constexpr double kBallLost_m = 0.6;          // the ball this far from the robot: out of the rail

// the seed's Table 5.1, soccer (simulation)
constexpr int kSeedN = 1000;
constexpr double kSeedTh1 = 9.8, kSeedTh2 = 9.1, kSeedImprovement = 0.066, kSeedP = 0.00;

/// The lab, its robot's limits and the two actions' models.
struct Setup {
  sim::MatchModel lab;
  agents::MotionLimits limits;
  agents::ApproachModels models;  // goToPose and dribbleBall
};

/// Table 5.1's problem: the robot at rest, the handler at the ball (a reach off), the speed at most the seed's.
agents::ApproachProblem problem_of(const Setup& s, const Ch5Episode& e) {
  agents::ApproachProblem p;
  p.robot = {e.robot_x_m, e.robot_y_m, e.robot_theta_rad, 0, 0};
  p.ball = {e.ball_x_m, e.ball_y_m};
  p.destination = {e.destination_x_m, e.destination_y_m};
  p.stand_off_m = s.limits.reach_m;
  p.max_speed_at_ball_mps = kMaxSpeedAtBall_mps;
  return p;
}

/// Where the robot stands when its handler holds the ball, arriving along `heading`.
Eigen::Vector2d approach_point(const Setup& s, double ball_x, double ball_y, double heading) {
  return {ball_x - s.limits.reach_m * std::cos(heading), ball_y - s.limits.reach_m * std::sin(heading)};
}

/// The sequence to refine: goToPose onto the ball at (φ, v), then dribbleBall
/// to the destination — the one the AGILO refines in a match (agents/refinement.hpp).
planning::Sequence sequence_of(const Setup& s, const Ch5Episode& e) {
  return agents::approach_then_dribble(s.models, problem_of(s, e));
}

/// Runs the sequence in the lab from the episode's state with the subgoal
/// (φ, v); the noise derives from the episode alone, so h = 1 and h = 2 run
/// from the identical state under identical noise.
/// Where the robot and the ball were, each cycle (for the trajectory plots).
struct PathPoint {
  double t_s, robot_x_m, robot_y_m, ball_x_m, ball_y_m;
};
using Path = std::vector<PathPoint>;

void record(const sim::Simulation& sim, Path* path) {
  if (!path) return;
  const sim::WorldState& w = sim.state();
  path->push_back({w.time_s, w.robots[0].pose.x, w.robots[0].pose.y, w.ball.position.x, w.ball.position.y});
}

void execute(const Setup& s, const Ch5Options& o, const Ch5Episode& e, SequenceRun& run, Path* path = nullptr) {
  sim::MatchModel model = s.lab;
  model.seed = detail::chain_seed(o.seed, e.index);
  sim::Simulation sim(model);
  const sim::RobotId robot{0};
  sim.place_robot(robot, {e.robot_x_m, e.robot_y_m, e.robot_theta_rad});
  sim.place_ball({e.ball_x_m, e.ball_y_m});
  const Eigen::Vector2d at = approach_point(s, e.ball_x_m, e.ball_y_m, run.heading_rad);
  const agents::agilo::PoseGoal goal{at, run.heading_rad, run.speed_mps};
  auto pose = [&] {
    const sim::Pose2& p = sim.state().robots[0].pose;
    return Eigen::Vector3d(p.x, p.y, p.theta);
  };
  auto step = [&](const agents::Action& a) {
    sim::Command c;
    c.v_mps = a.v_mps;
    c.omega_radps = a.omega_radps;
    sim.submit(robot, c);
    sim.advance_cycle();
    record(sim, path);
  };
  record(sim, path);
  // goToPose onto the ball: done once the ball is in the rail
  const double t0 = sim.state().time_s;
  while (!detail::ball_at_handler(sim, model, robot)) {
    if (sim.state().time_s - t0 >= o.timeout_s) {
      run.failure = "approach timed out";
      return;
    }
    const sim::RobotState& r = sim.state().robots[0];
    const sim::Vec2 b = sim.state().ball.position;
    if (std::hypot(b.x - e.ball_x_m, b.y - e.ball_y_m) > 0.3 && std::hypot(b.x - r.pose.x, b.y - r.pose.y) > kBallLost_m) {
      run.failure = "the approach pushed the ball away";  // Ch. 6's problem
      return;
    }
    step(agents::agilo::go_to_pose(s.limits, pose(), goal));
  }
  run.approach_s = sim.state().time_s - t0;
  // dribbleBall to the destination: done once the ball is there
  const double t1 = sim.state().time_s;
  for (;;) {
    const sim::Vec2 b = sim.state().ball.position;
    if (std::hypot(b.x - e.destination_x_m, b.y - e.destination_y_m) <= kTolerance_m) break;
    const sim::RobotState& r = sim.state().robots[0];
    if (std::hypot(b.x - r.pose.x, b.y - r.pose.y) > kBallLost_m) {
      run.failure = "the dribble lost the ball";
      return;
    }
    if (sim.state().time_s - t1 >= o.timeout_s) {
      run.failure = "dribble timed out";
      return;
    }
    const sim::RobotState& now = sim.state().robots[0];
    const double forward = now.velocity.x * std::cos(now.pose.theta) + now.velocity.y * std::sin(now.pose.theta);
    step(agents::agilo::dribble_ball(s.limits, pose(), forward, {e.destination_x_m, e.destination_y_m}));
  }
  run.dribble_s = sim.state().time_s - t1;
  run.completed = true;
}

/// A random (robot, ball, destination) triple of episode `index`, from the master seed alone.
Ch5Episode draw_episode(const sim::MatchModel& lab, std::uint64_t seed, std::uint32_t index) {
  detail::Draws draws(seed ^ 0x5ec5ULL, index);
  const double hx = lab.field.half_length(), hy = lab.field.half_width();
  Ch5Episode e;
  e.index = index;
  for (;;) {
    e.robot_x_m = draws.uniform(-hx + 0.5, hx - 0.5);
    e.robot_y_m = draws.uniform(-hy + 0.5, hy - 0.5);
    e.robot_theta_rad = draws.uniform(-kPi, kPi);
    e.ball_x_m = draws.uniform(-hx + 1.0, hx - 1.0);
    e.ball_y_m = draws.uniform(-hy + 1.0, hy - 1.0);
    e.destination_x_m = draws.uniform(-hx + 1.0, hx - 1.0);
    e.destination_y_m = draws.uniform(-hy + 1.0, hy - 1.0);
    if (std::hypot(e.ball_x_m - e.robot_x_m, e.ball_y_m - e.robot_y_m) > 1.0 &&
        std::hypot(e.destination_x_m - e.ball_x_m, e.destination_y_m - e.ball_y_m) > 1.0)
      return e;
  }
}

constexpr double kMaxWaypointSpeed_mps = 1.0;  // the goToPose model learned v_g in [0, 1] m/s
constexpr double kHeadingTolerance_rad = 0.25;  // a pose reached: as the goToPose episodes end

// the seed's Tables 5.2(b)/5.3, soccer: mean totals by horizon, each action's (h = 1, 2), improvements
constexpr double kSeedWaypointT[kWaypoints] = {22.7, 20.3, 20.2, 20.2};
constexpr double kSeedWaypointImprovement[kWaypoints] = {0, 0.106, 0.007, 0.002};
constexpr double kSeedWaypointP[kWaypoints] = {1, 0.000, 0.001, 0.053};
constexpr double kSeedWaypointActions[2][kWaypoints] = {{4.2, 6.0, 5.8, 6.7}, {4.8, 4.9, 5.6, 5.0}};

/// The start and four way-points of episode `index`, from the master seed alone:
/// inside the field, each way-point at least a metre from the point before it.
WaypointEpisode draw_waypoints(const sim::MatchModel& lab, std::uint64_t seed, std::uint32_t index) {
  detail::Draws draws(seed ^ 0x5ec53ULL, index);
  const double hx = lab.field.half_length(), hy = lab.field.half_width();
  WaypointEpisode e;
  e.index = index;
  e.robot_x_m = draws.uniform(-hx + 0.5, hx - 0.5);
  e.robot_y_m = draws.uniform(-hy + 0.5, hy - 0.5);
  e.robot_theta_rad = draws.uniform(-kPi, kPi);
  double x = e.robot_x_m, y = e.robot_y_m;
  for (int w = 0; w < kWaypoints; ++w) {
    do {
      e.x_m[w] = draws.uniform(-hx + 1.0, hx - 1.0);
      e.y_m[w] = draws.uniform(-hy + 1.0, hy - 1.0);
    } while (std::hypot(e.x_m[w] - x, e.y_m[w] - y) < 1.0);
    x = e.x_m[w];
    y = e.y_m[w];
  }
  return e;
}

/// Way-point w's free heading and speed: ids 2w + 1 and 2w + 2.
int heading_id(int w) { return 2 * w + 1; }
int speed_id(int w) { return 2 * w + 2; }

/// The goToPose actions from way-point `first` on, the robot now in `now`.
planning::Sequence waypoint_sequence(const Setup& s, const WaypointEpisode& e, int first,
                                     const agents::RobotMotion& now) {
  planning::Sequence q;
  for (int w = first; w < kWaypoints; ++w) {
    q.free[heading_id(w)] = {-kPi, kPi, true};
    q.free[speed_id(w)] = {0.0, kMaxWaypointSpeed_mps};
    const double gx = e.x_m[w], gy = e.y_m[w];
    if (w == first) {
      q.steps.push_back({"goToPose", {heading_id(w), speed_id(w)},
                         [&s, now, gx, gy](std::span<const double> p) -> std::optional<double> {
                           return s.models.go_to_pose.predict(agents::go_to_pose_features(now, gx, gy, p[0], p[1]));
                         }, {}});
      continue;
    }
    const double fx = e.x_m[w - 1], fy = e.y_m[w - 1];
    q.steps.push_back({"goToPose", {heading_id(w - 1), speed_id(w - 1), heading_id(w), speed_id(w)},
                       [&s, fx, fy, gx, gy](std::span<const double> p) -> std::optional<double> {
                         // it starts where the action before it ends: at that way-point, at its heading and speed
                         const agents::RobotMotion from{fx, fy, p[0], p[1] * std::cos(p[0]), p[1] * std::sin(p[0])};
                         return s.models.go_to_pose.predict(agents::go_to_pose_features(from, gx, gy, p[2], p[3]));
                       }, {}});
  }
  return q;
}

/// Drives through the way-points with a receding horizon h: at each, the next
/// h actions are refined from the state reached and the first is driven.
void drive_waypoints(const Setup& s, const Ch5Options& o, const WaypointEpisode& e, int horizon, WaypointRun& run,
                     Path* path = nullptr) {
  sim::MatchModel model = s.lab;
  model.seed = detail::chain_seed(o.seed ^ 0x5ec53ULL, e.index);  // the same noise for every horizon
  sim::Simulation sim(model);
  const sim::RobotId robot{0};
  sim.place_robot(robot, {e.robot_x_m, e.robot_y_m, e.robot_theta_rad});
  record(sim, path);
  for (int w = 0; w < kWaypoints; ++w) {
    const sim::RobotState& r = sim.state().robots[0];
    const agents::RobotMotion now{r.pose.x, r.pose.y, r.pose.theta, r.velocity.x, r.velocity.y};
    const planning::Sequence q = waypoint_sequence(s, e, w, now);
    planning::RefineOptions ro;
    ro.optimizer = o.optimizer;
    ro.ga.seed = detail::chain_seed(o.seed ^ 0x5ec53ULL,
                                    (static_cast<std::uint64_t>(e.index) * kWaypoints + static_cast<std::uint64_t>(w)) *
                                            kWaypoints + static_cast<std::uint64_t>(horizon));
    ro.sampling_seed = ro.ga.seed;
    const auto refined = planning::refine(q, std::min(horizon, kWaypoints - w), ro);
    if (!refined || !refined->found) {
      run.failure = "no valid subgoal at way-point " + std::to_string(w + 1);
      return;
    }
    run.heading_rad[w] = refined->values.at(heading_id(w));
    run.speed_mps[w] = refined->values.at(speed_id(w));
    run.predicted_s[w] = refined->step_predicted_s.front();
    run.plan_s[w] = refined->predicted_s;
    const agents::agilo::PoseGoal goal{{e.x_m[w], e.y_m[w]}, run.heading_rad[w], run.speed_mps[w]};
    const double t0 = sim.state().time_s;
    for (;;) {
      const sim::Pose2& p = sim.state().robots[0].pose;
      if (std::hypot(p.x - goal.position.x(), p.y - goal.position.y()) <= kTolerance_m &&
          std::abs(std::remainder(p.theta - goal.theta_rad, 2 * kPi)) <= kHeadingTolerance_rad)
        break;
      if (sim.state().time_s - t0 >= o.timeout_s) {
        run.failure = "way-point " + std::to_string(w + 1) + " timed out";
        return;
      }
      detail::drive_to_pose(sim, robot, s.limits, goal);
      record(sim, path);
    }
    run.action_s[w] = sim.state().time_s - t0;
  }
  run.completed = true;
}

Result<Setup> set_up(const Ch5Options& o) {
  Setup s;
  auto lab = sim::load_match_file(detail::lab_file(o.config_dir, "agilo"));
  if (!lab) return Result<Setup>::failure(lab.error().message());
  s.lab = std::move(*lab);
  s.limits = detail::limits_of(s.lab.type_of(sim::RobotId{0}), s.lab.ball.radius_m);
  auto models = agents::ApproachModels::load(
      (o.config_dir.empty() ? sim::default_config_dir() : o.config_dir) + "/models", "agilo");
  if (!models) return Result<Setup>::failure(models.error().message());
  s.models = std::move(*models);
  return s;
}

}  // namespace

namespace {

/// The lab and models for a table of `episodes` episodes run by the GA or
/// sampling; refused with `too_few` or `not_exact` (why the analytic
/// minimiser does not apply to it) before anything runs.
Result<Setup> set_up_table(const Ch5Options& o, int episodes, const std::string& too_few, const std::string& not_exact) {
  if (episodes < 1) return Result<Setup>::failure("ch5: " + too_few);
  if (o.optimizer == planning::Optimizer::kAnalytic)
    return Result<Setup>::failure("ch5: the analytic minimiser is not exact " + not_exact +
                                  " (App. C.3.4); use the genetic algorithm or sampling");
  return set_up(o);
}

}  // namespace

Result<Table51> table_5_1(const Ch5Options& o) {
  const Result<Setup> setup = set_up_table(
      o, o.episodes, "--episodes must be at least 1",
      "here: the approach's features are not affine in the heading at the ball");
  if (!setup) return Result<Table51>::failure(setup.error().message());
  Table51 t;
  t.optimizer = o.optimizer;
  t.episodes.resize(static_cast<std::size_t>(o.episodes));
  std::atomic<int> done{0};
  std::mutex progress_mutex;
  std::vector<std::string> problems(static_cast<std::size_t>(o.episodes));  // each episode's own, said in index order
  detail::for_each_index(o.episodes, o.jobs, [&](int k) {
    const std::uint32_t index = static_cast<std::uint32_t>(o.first_episode + k);
    Ch5Episode e = draw_episode(setup->lab, o.seed, index);
    const planning::Sequence q = sequence_of(*setup, e);
    for (int h : {1, 2}) {
      planning::RefineOptions ro;
      ro.optimizer = o.optimizer;
      ro.ga.seed = detail::chain_seed(o.seed, static_cast<std::uint64_t>(index) * 2 + static_cast<std::uint64_t>(h));
      ro.sampling_seed = ro.ga.seed;
      const auto r = planning::refine(q, h, ro);
      SequenceRun& run = h == 1 ? e.greedy : e.refined;
      if (!r || !r->found) {
        problems[static_cast<std::size_t>(k)] = r ? "no valid subgoal for episode " + std::to_string(index) : r.error().message();
        continue;
      }
      run.heading_rad = r->values.at(1);
      run.speed_mps = r->values.at(2);
      run.predicted_s = *planning::predicted_time(q, 2, r->values);
      execute(*setup, o, e, run);
    }
    t.episodes[static_cast<std::size_t>(k)] = e;
    const int d = ++done;
    if (o.count) {
      const std::lock_guard lock(progress_mutex);
      o.count(static_cast<std::uint64_t>(d), static_cast<std::uint64_t>(o.episodes));
    }
  });
  for (const std::string& problem : problems)
    if (!problem.empty()) return Result<Table51>::failure("ch5: " + problem);

  std::vector<double> base, refined;
  for (const Ch5Episode& e : t.episodes) {
    if (!e.greedy.completed || !e.refined.completed) continue;
    base.push_back(e.greedy.total_s());
    refined.push_back(e.refined.total_s());
  }
  t.compared = base.size();
  if (t.compared < 2) return t;  // nothing to compare: the episodes say why (their failures)
  const PairedTimes c = compare_paired(base, refined);
  t.t_h1_s = c.t_base_s;
  t.t_h2_s = c.t_new_s;
  t.improvement_eq53 = c.improvement_eq53;
  t.improvement_lo = c.improvement_lo;
  t.improvement_hi = c.improvement_hi;
  t.p_value = c.p_value;
  return t;
}

Effect effect_of(const Ch5Episode& e) {
  const double gain = e.greedy.total_s() - e.refined.total_s();
  return gain >= kSameS ? Effect::kBetter : gain <= -kSameS ? Effect::kWorse : Effect::kSame;
}

std::vector<double> meta_features(const Ch5Episode& e) {
  const double to_ball = std::atan2(e.ball_y_m - e.robot_y_m, e.ball_x_m - e.robot_x_m);
  const double onwards = std::atan2(e.destination_y_m - e.ball_y_m, e.destination_x_m - e.ball_x_m);
  return {std::hypot(e.ball_x_m - e.robot_x_m, e.ball_y_m - e.robot_y_m),
          std::abs(std::remainder(onwards - to_ball, 2 * kPi)),
          std::hypot(e.destination_x_m - e.ball_x_m, e.destination_y_m - e.ball_y_m)};
}

EffectCounts count_effects(const std::vector<const Ch5Episode*>& pairs, const std::vector<bool>* refined_where) {
  EffectCounts c;
  c.n = pairs.size();
  double sum[3] = {};
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    const Ch5Episode& e = *pairs[i];
    const bool refined = !refined_where || (*refined_where)[i];
    // not refined: the greedy run again, the same to the bit (identical state and noise)
    const Effect k = refined ? effect_of(e) : Effect::kSame;
    const double improvement = refined ? 1.0 - e.refined.total_s() / e.greedy.total_s() : 0.0;
    ++c.count[static_cast<int>(k)];
    sum[static_cast<int>(k)] += improvement;
  }
  for (int k = 0; k < 3; ++k) c.mean_improvement[k] = c.count[k] ? sum[k] / static_cast<double>(c.count[k]) : 0.0;
  return c;
}

PairedTimes compare_paired(const std::vector<double>& base_s, const std::vector<double>& new_s) {
  MIDSIZE_ASSERT(base_s.size() == new_s.size());
  PairedTimes c;
  c.n = base_s.size();
  if (c.n < 2) return c;
  std::vector<double> improvement, difference;
  double sum_base = 0, sum_new = 0;
  for (std::size_t k = 0; k < c.n; ++k) {
    sum_base += base_s[k];
    sum_new += new_s[k];
    improvement.push_back(1.0 - new_s[k] / base_s[k]);
    difference.push_back(base_s[k] - new_s[k]);
  }
  const double n = static_cast<double>(c.n);
  c.t_base_s = sum_base / n;
  c.t_new_s = sum_new / n;
  const Interval i = interval95(improvement);
  c.improvement_eq53 = i.mean;
  c.improvement_lo = i.lo;
  c.improvement_hi = i.hi;
  // the paired (dependent) t-test of the durations, two-sided
  const Interval d = interval95(difference);
  double ss = 0;
  for (double v : difference) ss += (v - d.mean) * (v - d.mean);
  const double sd = std::sqrt(ss / (n - 1));
  if (sd > 0) {
    const double stat = d.mean / (sd / std::sqrt(n));
    const boost::math::students_t dist(n - 1);
    c.p_value = 2 * boost::math::cdf(boost::math::complement(dist, std::abs(stat)));
  } else {
    c.p_value = d.mean == 0 ? 1.0 : 0.0;
  }
  return c;
}

Result<Table53> table_5_3(const Ch5Options& o) {
  const Result<Setup> setup = set_up_table(
      o, o.waypoint_episodes, "the way-point episodes must be at least 1",
      "for goToPose way-points: its features are not affine in the heading at a way-point");
  if (!setup) return Result<Table53>::failure(setup.error().message());
  Table53 t;
  t.optimizer = o.optimizer;
  t.episodes.resize(static_cast<std::size_t>(o.waypoint_episodes));
  std::atomic<int> done{0};
  std::mutex progress_mutex;
  detail::for_each_index(o.waypoint_episodes, o.jobs, [&](int k) {
    WaypointEpisode e = draw_waypoints(setup->lab, o.seed, static_cast<std::uint32_t>(k));
    for (int h = 1; h <= kWaypoints; ++h) drive_waypoints(*setup, o, e, h, e.runs[h - 1]);
    t.episodes[static_cast<std::size_t>(k)] = e;
    const int d = ++done;
    if (o.count) {
      const std::lock_guard lock(progress_mutex);
      o.count(static_cast<std::uint64_t>(d), static_cast<std::uint64_t>(o.waypoint_episodes));
    }
  });
  std::vector<const WaypointEpisode*> compared;
  for (const WaypointEpisode& e : t.episodes)
    if (std::all_of(std::begin(e.runs), std::end(e.runs), [](const WaypointRun& r) { return r.completed; }))
      compared.push_back(&e);
  t.compared = compared.size();
  for (int h = 1; h <= kWaypoints; ++h) {
    HorizonRow row;
    row.horizon = h;
    std::vector<double> previous, now;
    for (const WaypointEpisode* e : compared) {
      const WaypointRun& r = e->runs[h - 1];
      now.push_back(r.total_s());
      if (h > 1) previous.push_back(e->runs[h - 2].total_s());
      for (int w = 0; w < kWaypoints; ++w) row.action_s[w] += r.action_s[w] / static_cast<double>(t.compared);
      row.t_s += r.total_s() / static_cast<double>(t.compared);
    }
    if (h > 1) row.against_previous = compare_paired(previous, now);
    t.rows.push_back(row);
  }
  return t;
}

namespace {

double wrap(double a) { return std::remainder(a, 2 * kPi); }

/// Table 5.1's sequence with the approach's goal at the ball itself (not
/// the point a reach before it): then every feature of both actions is
/// affine in one free parameter between the angles where a formula turns
/// (App. C.3.4), and the analytic minimiser is exact — with rules.
planning::Sequence sequence_at_ball(const Setup& s, const Ch5Episode& e, std::string* not_exact) {
  planning::Sequence q;
  q.free[1] = {-kPi, kPi, true};
  q.free[2] = {0.0, kMaxSpeedAtBall_mps};
  const agents::RobotMotion start{e.robot_x_m, e.robot_y_m, e.robot_theta_rad, 0, 0};
  const double bx = e.ball_x_m, by = e.ball_y_m, dx = e.destination_x_m, dy = e.destination_y_m;
  const planning::FeatureFunction approach = [start, bx, by](std::span<const double> p) {
    return agents::go_to_pose_features(start, bx, by, p[0], p[1]);
  };
  const planning::FeatureFunction dribble = [bx, by, dx, dy](std::span<const double> p) {
    const agents::RobotMotion at{bx, by, p[0], p[1] * std::cos(p[0]), p[1] * std::sin(p[0])};
    return agents::go_to_position_features(at, dx, dy);
  };
  // where the formulas turn: angle_at wraps opposite the bearing to the ball,
  // delta_angle turns at the start heading and wraps opposite it; the
  // dribble's angle_to turns at the bearing to the destination and wraps opposite it
  const double to_ball = std::atan2(by - e.robot_y_m, bx - e.robot_x_m), to_goal = std::atan2(dy - by, dx - bx);
  const std::vector<double> breaks{wrap(to_ball + kPi), wrap(e.robot_theta_rad), wrap(e.robot_theta_rad + kPi),
                                   wrap(to_goal), wrap(to_goal + kPi)};
  const std::vector<std::pair<double, double>> ranges{{-kPi, kPi}, {0.0, kMaxSpeedAtBall_mps}};
  auto approach_rules = planning::exact_rules(planning::RuleSet::from_model_tree(s.models.go_to_pose), approach, {"1", "2"},
                                              ranges, {breaks, {}});
  auto dribble_rules = planning::exact_rules(planning::RuleSet::from_model_tree(s.models.dribble), dribble, {"1", "2"},
                                             ranges, {breaks, {}});
  if (!approach_rules || !dribble_rules)
    *not_exact = !approach_rules ? approach_rules.error().message() : dribble_rules.error().message();
  const models::ModelTree *a = &s.models.go_to_pose, *d = &s.models.dribble;
  q.steps.push_back({"goToPose", {1, 2},
                     [a, approach](std::span<const double> p) -> std::optional<double> { return a->predict(approach(p)); },
                     approach_rules ? std::optional<planning::RuleSet>(std::move(*approach_rules)) : std::nullopt});
  q.steps.push_back({"dribbleBall", {1, 2},
                     [d, dribble](std::span<const double> p) -> std::optional<double> { return d->predict(dribble(p)); },
                     dribble_rules ? std::optional<planning::RuleSet>(std::move(*dribble_rules)) : std::nullopt});
  return q;
}

/// The first way-point's goToPose alone (h = 1), with rules: from a start at
/// rest its features are affine in one free parameter between the turns.
planning::Sequence first_waypoint(const Setup& s, const WaypointEpisode& e, std::string* not_exact) {
  const agents::RobotMotion start{e.robot_x_m, e.robot_y_m, e.robot_theta_rad, 0, 0};
  planning::Sequence q = waypoint_sequence(s, e, 0, start);
  q.steps.resize(1);
  for (int w = 1; w < kWaypoints; ++w) {
    q.free.erase(heading_id(w));
    q.free.erase(speed_id(w));
  }
  const double gx = e.x_m[0], gy = e.y_m[0];
  const planning::FeatureFunction features = [start, gx, gy](std::span<const double> p) {
    return agents::go_to_pose_features(start, gx, gy, p[0], p[1]);
  };
  const double bearing = std::atan2(gy - e.robot_y_m, gx - e.robot_x_m);
  auto rules = planning::exact_rules(
      planning::RuleSet::from_model_tree(s.models.go_to_pose), features, {"1", "2"}, {{-kPi, kPi}, {0.0, kMaxWaypointSpeed_mps}},
      {{wrap(bearing + kPi), wrap(e.robot_theta_rad), wrap(e.robot_theta_rad + kPi)}, {}});
  if (rules) q.steps[0].rules = std::move(*rules);
  else *not_exact = rules.error().message();
  return q;
}

struct Solved {
  double optimum_s = 0, ms = 0;
  std::size_t evaluations = 0, merged = 0;
  bool found = false;
  bool analytic = false;  // the analytic minimiser ran (it falls back to the GA where a rule set is missing)
};

Solved solve(const std::function<planning::Sequence()>& build, int horizon, planning::Optimizer optimizer,
             std::uint64_t seed) {
  const auto t0 = std::chrono::steady_clock::now();
  const planning::Sequence q = build();  // the analytic's rules are part of its cost
  planning::RefineOptions o;
  o.optimizer = optimizer;
  o.ga.seed = seed;
  o.sampling_seed = seed;
  const auto r = planning::refine(q, horizon, o);
  Solved out;
  out.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  if (!r || !r->found) return out;
  out.found = true;
  out.analytic = r->used == planning::Optimizer::kAnalytic;
  out.optimum_s = r->predicted_s;
  out.evaluations = r->evaluations;
  out.merged = r->merged_rules;
  return out;
}

double median_of(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

}  // namespace

Result<std::vector<OptimizerProblem>> compare_optimizers(const Ch5Options& o) {
  if (o.optimizer_problems < 1) return Result<std::vector<OptimizerProblem>>::failure("ch5: the optimiser problems must be at least 1");
  const Result<Setup> setup = set_up(o);
  if (!setup) return Result<std::vector<OptimizerProblem>>::failure(setup.error().message());
  const Setup& s = *setup;
  struct Kind {
    std::string name, description;
    int horizon;
    bool analytic;
    std::function<planning::Sequence(int, std::string*)> build;
  };
  const std::vector<Kind> kinds{
      {"approach_dribble", "Table 5.1 as run: goToPose to the point a reach before the ball, then dribbleBall", 2,
       true,
       [&](int k, std::string* why) {
         const Ch5Episode e = draw_episode(s.lab, o.seed, static_cast<std::uint32_t>(k));
         planning::Sequence q = sequence_of(s, e);
         // its approach's goal moves with the heading: dist and angle_to are not affine in it
         const agents::RobotMotion start{e.robot_x_m, e.robot_y_m, e.robot_theta_rad, 0, 0};
         const planning::FeatureFunction f = [&s, &e, start](std::span<const double> p) {
           const Eigen::Vector2d at = approach_point(s, e.ball_x_m, e.ball_y_m, p[0]);
           return agents::go_to_pose_features(start, at.x(), at.y(), p[0], p[1]);
         };
         const auto r = planning::exact_rules(planning::RuleSet::from_model_tree(s.models.go_to_pose), f, {"1", "2"},
                                              {{-kPi, kPi}, {0.0, kMaxSpeedAtBall_mps}}, {{}, {}});
         if (!r) *why = "goToPose: " + r.error().message();
         return q;
       }},
      {"approach_dribble_at_ball", "Table 5.1 with the approach's goal at the ball itself: exact between the angles where a formula turns", 2,
       true, [&](int k, std::string* why) {
         return sequence_at_ball(s, draw_episode(s.lab, o.seed, static_cast<std::uint32_t>(k)), why);
       }},
      {"first_waypoint", "Table 5.3's first goToPose alone (h = 1) from rest: exact between the angles where a formula turns", 1,
       true, [&](int k, std::string* why) {
         return first_waypoint(s, draw_waypoints(s.lab, o.seed, static_cast<std::uint32_t>(k)), why);
       }},
      {"two_waypoints", "Table 5.3 with h = 2: the second goToPose's delta_angle moves with both headings", 2, false,
       [&](int k, std::string* why) {
         const WaypointEpisode e = draw_waypoints(s.lab, o.seed, static_cast<std::uint32_t>(k));
         *why = "the second goToPose's delta_angle = |norm(phi_2 - phi_1)| is a feature of two free parameters";
         return waypoint_sequence(s, e, 0, {e.robot_x_m, e.robot_y_m, e.robot_theta_rad, 0, 0});
       }}};
  std::vector<OptimizerProblem> out;
  for (const Kind& kind : kinds) {
    OptimizerProblem p;
    p.name = kind.name;
    p.description = kind.description;
    std::string why;
    (void)kind.build(0, &why);
    p.exact = why.empty();
    p.not_exact = why;
    std::vector<planning::Optimizer> optimizers{planning::Optimizer::kGenetic, planning::Optimizer::kSampling};
    if (p.exact) optimizers.insert(optimizers.begin(), planning::Optimizer::kAnalytic);
    const int n = o.optimizer_problems;
    std::vector<std::vector<Solved>> solved(optimizers.size(), std::vector<Solved>(static_cast<std::size_t>(n)));
    // one problem at a time on one thread: the times are the optimisers', not the machine's load
    for (int k = 0; k < n; ++k) {
      for (std::size_t m = 0; m < optimizers.size(); ++m) {
        const auto build = [&] {
          std::string ignored;
          return kind.build(k, &ignored);
        };
        solved[m][static_cast<std::size_t>(k)] =
            solve(build, kind.horizon, optimizers[m], detail::chain_seed(o.seed ^ 0x0e7ULL, static_cast<std::uint64_t>(k)));
      }
      if (o.count) o.count(static_cast<std::uint64_t>(k + 1), static_cast<std::uint64_t>(n));
    }
    p.n = static_cast<std::size_t>(n);
    for (std::size_t m = 0; m < optimizers.size(); ++m) {
      OptimizerRun r;
      r.optimizer = planning::name(optimizers[m]);
      std::vector<double> ms;
      for (const Solved& x : solved[m]) {
        r.mean_optimum_s += x.optimum_s / n;
        r.mean_evaluations += static_cast<double>(x.evaluations) / n;
        ms.push_back(x.ms);
        if (optimizers[m] == planning::Optimizer::kAnalytic) {
          p.merged_rules_mean += static_cast<double>(x.merged) / n;
          p.merged_rules_max = std::max(p.merged_rules_max, x.merged);
        }
      }
      r.median_ms = median_of(ms);
      p.runs.push_back(r);
    }
    if (p.exact) {
      int no_worse = 0, within = 0;
      for (int k = 0; k < n; ++k) p.analytic_fallbacks += !solved[0][static_cast<std::size_t>(k)].analytic;
      for (int k = 0; k < n; ++k) {
        const double analytic = solved[0][static_cast<std::size_t>(k)].optimum_s;
        const double ga = solved[1][static_cast<std::size_t>(k)].optimum_s;
        no_worse += analytic <= ga + 1e-9;
        within += ga <= 1.01 * analytic + 1e-9;
      }
      p.analytic_no_worse_share = static_cast<double>(no_worse) / n;
      p.ga_within_1pct_share = static_cast<double>(within) / n;
    }
    out.push_back(std::move(p));
  }
  return out;
}

namespace {

Result<bool> write_path(const std::string& file, const Path& path) {
  std::ostringstream csv;
  csv << "t_s,robot_x_m,robot_y_m,ball_x_m,ball_y_m\n";
  for (const PathPoint& p : path)
    csv << p.t_s << ',' << p.robot_x_m << ',' << p.robot_y_m << ',' << p.ball_x_m << ',' << p.ball_y_m << '\n';
  if (auto ok = models::write_text_file(file, csv.str()); !ok) return ok.error();
  return true;
}

/// Figs. 5.8 and 5.1 in the seed's own situation (robot at (0, 1) facing +x
/// at rest, ball at (3, 1), destination (1, 3)) and Fig. 5.15 (episode 0 of
/// the way-points, h = 1 against h = 2): CSVs and, with plots, PNGs.
Result<std::string> figures(const Ch5Options& o) {
  const Result<Setup> setup = set_up(o);
  if (!setup) return setup.error();
  const Setup& s = *setup;
  Ch5Episode e;
  e.robot_x_m = 0, e.robot_y_m = 1, e.robot_theta_rad = 0;
  e.ball_x_m = 3, e.ball_y_m = 1, e.destination_x_m = 1, e.destination_y_m = 3;
  const planning::Sequence q = sequence_of(s, e);
  // Fig. 5.8: each action's predicted time against the angle at the ball (the best speed at each)
  std::ostringstream csv;
  csv << "angle_deg,approach_s,dribble_s,total_s\n";
  double fastest_approach = 1e9, fastest_angle = 0, total_there = 0, best_total = 1e9, best_angle = 0;
  for (int deg = 0; deg <= 360; deg += 2) {
    const double phi = wrap(deg * kPi / 180);
    double a_best = 1e9, d_best = 0, t_best = 1e9;
    for (int k = 0; k <= 30; ++k) {
      const std::map<int, double> values{{1, phi}, {2, kMaxSpeedAtBall_mps * k / 30}};
      const auto a = planning::predicted_time(q, 1, values), t = planning::predicted_time(q, 2, values);
      if (!a || !t) continue;
      if (*t < t_best) t_best = *t, a_best = *a, d_best = *t - *a;
    }
    csv << deg << ',' << a_best << ',' << d_best << ',' << t_best << '\n';
    if (a_best < fastest_approach) fastest_approach = a_best, fastest_angle = deg, total_there = t_best;
    if (t_best < best_total) best_total = t_best, best_angle = deg;
  }
  if (auto ok = models::write_text_file(o.out_dir + "/fig_5_8.csv", csv.str()); !ok) return ok.error();
  char text[400];
  std::snprintf(text, sizeof text,
                "Fig. 5.8 (robot (0, 1) at rest facing +x, ball (3, 1), destination (1, 3)): the fastest approach "
                "%.2f s at %.0f deg, %.2f s in all there; the optimum %.2f s at %.0f deg (the seed's 2.5 s at 0 deg, "
                "7.4 s; 6.5 s at 50 deg)\n",
                fastest_approach, fastest_angle, total_there, best_total, best_angle);
  std::string summary = text;
  // Fig. 5.1: the same situation driven with h = 1 and h = 2
  Path paths[2];
  for (int h : {1, 2}) {
    planning::RefineOptions ro;
    ro.ga.seed = detail::chain_seed(o.seed, 0xf158ULL + static_cast<std::uint64_t>(h));
    const auto r = planning::refine(q, h, ro);
    if (!r || !r->found) return Error{"ch5: Fig. 5.1's situation has no valid subgoal", ""};
    SequenceRun run;
    run.heading_rad = r->values.at(1);
    run.speed_mps = r->values.at(2);
    execute(s, o, e, run, &paths[h - 1]);
    std::snprintf(text, sizeof text, "Fig. 5.1, h = %d: at the ball %.0f deg, %.2f m/s; %s %.2f s (approach %.2f s)\n", h,
                  run.heading_rad * 180 / kPi, run.speed_mps, run.completed ? "done in" : run.failure.c_str(),
                  run.total_s(), run.approach_s);
    summary += text;
  }
  for (int h : {1, 2})
    if (auto ok = write_path(o.out_dir + "/fig_5_1_h" + std::to_string(h) + ".csv", paths[h - 1]); !ok) return ok.error();
  // Fig. 5.15: way-point episode 0 with h = 1 and h = 2
  const WaypointEpisode w = draw_waypoints(s.lab, o.seed, 0);
  std::ostringstream points;
  points << "x_m,y_m\n" << w.robot_x_m << ',' << w.robot_y_m << '\n';
  for (int k = 0; k < kWaypoints; ++k) points << w.x_m[k] << ',' << w.y_m[k] << '\n';
  if (auto ok = models::write_text_file(o.out_dir + "/fig_5_15_waypoints.csv", points.str()); !ok) return ok.error();
  for (int h : {1, 2}) {
    WaypointRun run;
    Path path;
    drive_waypoints(s, o, w, h, run, &path);
    if (auto ok = write_path(o.out_dir + "/fig_5_15_h" + std::to_string(h) + ".csv", path); !ok) return ok.error();
    std::snprintf(text, sizeof text, "Fig. 5.15, h = %d: %s %.2f s\n", h, run.completed ? "through the way-points in" : run.failure.c_str(),
                  run.total_s());
    summary += text;
  }
  if (!o.plots) return summary;
  const double hx = s.lab.field.half_length(), hy = s.lab.field.half_width();
  char range[160];
  std::snprintf(range, sizeof range, "set xrange [%.2f:%.2f]\nset yrange [%.2f:%.2f]\n", -hx, hx, -hy, hy);
  if (auto ok = detail::plot(o.out_dir, "fig_5_8",
                             "set title \"Fig. 5.8: predicted time (s) against the angle at the ball\\n"
                             "the seed's: approach 2.5 s at 0 deg, 7.4 s in all; optimum 6.5 s at 50 deg\"\n"
                             "set polar\nset angles degrees\nset size square\nunset xtics\nunset ytics\nset ttics 0,45\n"
                             "set grid polar 30\nset border 0\nset raxis\nset key outside right bottom\n"
                             "plot 'fig_5_8.csv' using 1:2 with lines lw 2 title 'approach (goToPose)', "
                             "'' using 1:3 with lines lw 2 title 'dribbleBall', "
                             "'' using 1:4 with lines lw 3 title 'both'\n");
      !ok)
    return ok.error();
  if (auto ok = detail::plot(
          o.out_dir, "fig_5_1",
          std::string("set title \"Fig. 5.1: approach and dribble, greedy (h = 1) and refined (h = 2)\"\n"
                      "set size ratio -1\nset xlabel 'x (m)'\nset ylabel 'y (m)'\nset xrange [-0.5:4]\nset yrange [-0.5:3.5]\n"
                      "set object 1 circle at 3,1 size 0.11 fc rgb 'orange' fs solid front\n"
                      "set object 2 circle at 1,3 size 0.1 fc rgb 'black' fs empty front\n"
                      "set label 1 'ball' at 3.15,0.85 front\nset label 2 'destination' at 1.15,3.1 front\n"
                      "plot 'fig_5_1_h1.csv' using 2:3 with lines lw 2 title 'robot, h = 1', "
                      "'fig_5_1_h2.csv' using 2:3 with lines lw 2 title 'robot, h = 2', "
                      "'fig_5_1_h1.csv' using 4:5 with lines dt 2 title 'ball, h = 1', "
                      "'fig_5_1_h2.csv' using 4:5 with lines dt 2 title 'ball, h = 2'\n"));
      !ok)
    return ok.error();
  if (auto ok = detail::plot(o.out_dir, "fig_5_15",
                             std::string("set title \"Fig. 5.15: four goToPose way-points, h = 1 and h = 2 (episode 0)\"\n"
                                         "set size ratio -1\nset xlabel 'x (m)'\nset ylabel 'y (m)'\n") +
                                 range +
                                 "plot 'fig_5_15_h1.csv' using 2:3 with lines lw 2 title 'h = 1', "
                                 "'fig_5_15_h2.csv' using 2:3 with lines lw 2 title 'h = 2', "
                                 "'fig_5_15_waypoints.csv' using 1:2 with linespoints pt 7 ps 1.5 dt 3 lc rgb 'black' "
                                 "title 'start and way-points'\n");
      !ok)
    return ok.error();
  return summary;
}

}  // namespace

namespace {

const char* const kEffectNames[3] = {"better", "same", "worse"};

// the seed's Tables 5.4–5.6
constexpr std::size_t kSeedEffects[3] = {573, 267, 160};
constexpr double kSeedEffectImprovement[3] = {0.162, 0.0, -0.171};
constexpr double kSeedMetaAccuracy = 0.867;
constexpr std::size_t kSeedFiltered[3] = {557, 389, 54};
constexpr double kSeedFilteredImprovement = 0.086, kSeedMadeWorse = 0.160, kSeedFilteredMadeWorse = 0.054;

json effects_json(const EffectCounts& c) {
  json j = {{"n", c.n}};
  for (int k = 0; k < 3; ++k)
    j[kEffectNames[k]] = {{"count", c.count[k]},
                          {"share", c.n ? static_cast<double>(c.count[k]) / static_cast<double>(c.n) : 0.0},
                          {"mean_improvement", c.mean_improvement[k]}};
  return j;
}

std::string effects_text(const EffectCounts& c) {
  char text[240];
  std::snprintf(text, sizeof text, "better %zu (%+.1f %%), same %zu, worse %zu (%+.1f %%) of %zu", c.count[0],
                100 * c.mean_improvement[0], c.count[1], c.count[2], 100 * c.mean_improvement[2], c.n);
  return text;
}

std::vector<const Ch5Episode*> completed_pairs(const Table51& t) {
  std::vector<const Ch5Episode*> out;
  for (const Ch5Episode& e : t.episodes)
    if (e.greedy.completed && e.refined.completed) out.push_back(&e);
  return out;
}

models::Dataset meta_dataset(const std::vector<const Ch5Episode*>& pairs) {
  models::Dataset d;
  d.relation = "ch5_meta_model";
  d.features = {"robot_ball_m", "alignment_rad", "ball_destination_m"};
  d.target = "effect";
  d.classes = {"better", "same", "worse"};
  for (const Ch5Episode* e : pairs) d.add(meta_features(*e), static_cast<double>(effect_of(*e)));
  return d;
}

double share_of(const EffectCounts& c, Effect k) {
  return c.n ? static_cast<double>(c.count[static_cast<int>(k)]) / static_cast<double>(c.n) : 0.0;
}

}  // namespace

Result<std::string> when_refinement_helps(const Ch5Options& o, const Table51& t) {
  const std::vector<const Ch5Episode*> pairs = completed_pairs(t);
  if (pairs.size() < 6)
    return std::string("Tables 5.4-5.6: too few completed pairs (" + std::to_string(pairs.size()) + ")\n");
  // Table 5.4
  const EffectCounts all = count_effects(pairs);
  json t54 = effects_json(all);
  t54["same_threshold_s"] = kSameS;
  t54["optimizer"] = planning::name(t.optimizer);
  t54["seed"] = {{"n", 1000}};
  for (int k = 0; k < 3; ++k)
    t54["seed"][kEffectNames[k]] = {{"count", kSeedEffects[k]}, {"mean_improvement", kSeedEffectImprovement[k]}};
  if (auto ok = models::write_text_file(o.out_dir + "/table_5_4.json", t54.dump(1) + "\n"); !ok) return ok.error();
  // Table 5.5: trained on two thirds, judged on the held-out third (every third pair), never on its training set
  std::vector<const Ch5Episode*> train, test;
  for (std::size_t i = 0; i < pairs.size(); ++i) (i % 3 == 2 ? test : train).push_back(pairs[i]);
  const models::Dataset train_set = meta_dataset(train), test_set = meta_dataset(test);
  const models::DecisionTree meta = models::DecisionTree::train(train_set);
  Table55 m;
  m.train_n = train.size();
  m.test_n = test.size();
  m.accuracy = meta.accuracy(test_set);
  m.confusion = meta.confusion(test_set);
  m.leaves = meta.leaves();
  m.rules = meta.to_weka_string();
  std::size_t largest = 0;
  for (const auto& row : m.confusion) {
    std::size_t sum = 0;
    for (std::size_t v : row) sum += v;
    largest = std::max(largest, sum);
  }
  m.majority_accuracy = m.test_n ? static_cast<double>(largest) / static_cast<double>(m.test_n) : 0.0;
  const json t55 = {{"train_n", m.train_n},
                    {"test_n", m.test_n},
                    {"accuracy", m.accuracy},
                    {"majority_accuracy", m.majority_accuracy},
                    {"leaves", m.leaves},
                    {"rules", m.rules},
                    {"confusion", m.confusion},
                    {"classes", {"better", "same", "worse"}},
                    {"features", {"robot_ball_m", "alignment_rad", "ball_destination_m"}},
                    {"seed", {{"accuracy", kSeedMetaAccuracy}, {"rules", 4}}}};
  if (auto ok = models::write_text_file(o.out_dir + "/table_5_5.json", t55.dump(1) + "\n"); !ok) return ok.error();
  if (auto ok = models::write_text_file(o.out_dir + "/meta_model.json", meta.to_json()); !ok) return ok.error();
  // Table 5.6: fresh episodes (the indices after Table 5.1's), both runs of each; the
  // filtered run is the refined one where "better" is predicted, else the greedy one
  Ch5Options fresh = o;
  fresh.first_episode = o.first_episode + o.episodes;
  if (o.progress)
    o.progress("Table 5.6: " + std::to_string(o.episodes) + " fresh episodes, refined where the meta-model says better");
  const Result<Table51> f = table_5_1(fresh);
  if (!f) return f.error();
  const std::vector<const Ch5Episode*> fresh_pairs = completed_pairs(*f);
  std::vector<bool> refine_here;
  std::vector<double> greedy_s, filtered_s, refined_s;
  for (const Ch5Episode* e : fresh_pairs) {
    const bool better = meta.predict(meta_features(*e)) == static_cast<int>(Effect::kBetter);
    refine_here.push_back(better);
    greedy_s.push_back(e->greedy.total_s());
    filtered_s.push_back(better ? e->refined.total_s() : e->greedy.total_s());
    refined_s.push_back(e->refined.total_s());
  }
  const EffectCounts unfiltered = count_effects(fresh_pairs), filtered = count_effects(fresh_pairs, &refine_here);
  const PairedTimes gain = compare_paired(greedy_s, filtered_s), gain_all = compare_paired(greedy_s, refined_s);
  const std::size_t refined_count = static_cast<std::size_t>(std::count(refine_here.begin(), refine_here.end(), true));
  json t56 = effects_json(filtered);
  t56["improvement_eq53"] = gain.improvement_eq53;
  t56["improvement_ci95"] = {gain.improvement_lo, gain.improvement_hi};
  t56["p_value"] = gain.p_value;
  t56["made_worse_share"] = share_of(filtered, Effect::kWorse);
  t56["refined_share"] =
      fresh_pairs.empty() ? 0.0 : static_cast<double>(refined_count) / static_cast<double>(fresh_pairs.size());
  t56["without_filter"] = effects_json(unfiltered);
  t56["without_filter"]["improvement_eq53"] = gain_all.improvement_eq53;
  t56["without_filter"]["made_worse_share"] = share_of(unfiltered, Effect::kWorse);
  t56["episodes"] = f->episodes.size();
  t56["seed"] = {{"improvement_eq53", kSeedFilteredImprovement},
                 {"made_worse_share", kSeedFilteredMadeWorse},
                 {"made_worse_share_without_filter", kSeedMadeWorse}};
  for (int k = 0; k < 3; ++k) t56["seed"][kEffectNames[k]] = {{"count", kSeedFiltered[k]}};
  if (auto ok = models::write_text_file(o.out_dir + "/table_5_6.json", t56.dump(1) + "\n"); !ok) return ok.error();
  // Fig. 5.16: Table 5.1's pairs in the meta-model's features, by class
  std::ostringstream fig;
  fig << "robot_ball_m,alignment_deg,ball_destination_m,effect,improvement\n";
  for (const Ch5Episode* e : pairs) {
    const std::vector<double> x = meta_features(*e);
    fig << x[0] << ',' << x[1] * 180 / kPi << ',' << x[2] << ',' << static_cast<int>(effect_of(*e)) << ','
        << 1.0 - e->refined.total_s() / e->greedy.total_s() << '\n';
  }
  if (auto ok = models::write_text_file(o.out_dir + "/fig_5_16.csv", fig.str()); !ok) return ok.error();
  if (o.plots) {
    if (auto ok = detail::plot(
            o.out_dir, "fig_5_16",
            "set title \"Fig. 5.16: where refinement helps (Table 5.1's pairs)\"\n"
            "set xlabel 'angle between robot->ball and ball->destination (deg)'\n"
            "set ylabel 'robot-ball distance (m)'\nset xrange [0:180]\n"
            "plot 'fig_5_16.csv' using ($4==0?$2:1/0):1 with points pt 7 ps 0.6 lc rgb 'forest-green' title 'better', "
            "'' using ($4==1?$2:1/0):1 with points pt 7 ps 0.6 lc rgb 'gray60' title 'same', "
            "'' using ($4==2?$2:1/0):1 with points pt 7 ps 0.6 lc rgb 'red' title 'worse'\n");
        !ok)
      return ok.error();
  }
  char text[1000];
  std::snprintf(text, sizeof text,
                "Table 5.4 (|dt| < %.1f s is the same): %s; the seed's better 573 (+16.2 %%), same 267, worse 160 "
                "(-17.1 %%)\n"
                "Table 5.5: meta-model (C4.5 on the robot-ball distance, the alignment angle, the ball-destination "
                "distance) %.1f %% on the held-out third (n %zu; its largest class %.1f %%), %zu leaves; the seed's "
                "86.7 %%, 4 rules\n"
                "Table 5.6 (%zu fresh pairs, refined where 'better' is predicted: %zu): %s; improvement (Eq. 5.3) "
                "%.1f %% [%.1f, %.1f], made worse %.1f %% (without the filter: %.1f %% improvement, %.1f %% made "
                "worse); the seed's 8.6 %%, made worse 16.0 %% -> 5.4 %%\n",
                kSameS, effects_text(all).c_str(), 100 * m.accuracy, m.test_n, 100 * m.majority_accuracy, m.leaves,
                fresh_pairs.size(), refined_count, effects_text(filtered).c_str(), 100 * gain.improvement_eq53,
                100 * gain.improvement_lo, 100 * gain.improvement_hi, 100 * share_of(filtered, Effect::kWorse),
                100 * gain_all.improvement_eq53, 100 * share_of(unfiltered, Effect::kWorse));
  return std::string(text);
}

Result<std::string> reproduce_ch5(const Ch5Options& o) {
  const auto started = std::chrono::steady_clock::now();
  if (o.progress) o.progress("Table 5.1: " + std::to_string(o.episodes) + " approachBall + dribbleBall episodes, h = 1 and h = 2");
  const Result<Table51> t = table_5_1(o);
  if (!t) return Result<std::string>::failure(t.error().message());
  std::error_code ec;
  std::filesystem::create_directories(o.out_dir, ec);
  if (ec) return Result<std::string>::failure("cannot create " + o.out_dir + ": " + ec.message());
  const json table = {{"n", t->compared},
                      {"episodes", t->episodes.size()},
                      {"t_h1_s", t->t_h1_s},
                      {"t_h2_s", t->t_h2_s},
                      {"improvement_eq53", t->improvement_eq53},
                      {"improvement_ci95", {t->improvement_lo, t->improvement_hi}},
                      {"p_value", t->p_value},
                      {"optimizer", planning::name(t->optimizer)},
                      {"seed", {{"n", kSeedN}, {"t_h1_s", kSeedTh1}, {"t_h2_s", kSeedTh2},
                                {"improvement_eq53", kSeedImprovement}, {"p_value", kSeedP}}}};
  if (auto ok = models::write_text_file(o.out_dir + "/table_5_1.json", table.dump(1) + "\n"); !ok)
    return Result<std::string>::failure(ok.error().message());
  std::ostringstream csv;
  csv << "episode,robot_x_m,robot_y_m,robot_theta_rad,ball_x_m,ball_y_m,destination_x_m,destination_y_m,"
         "h1_heading_rad,h1_speed_mps,h1_predicted_s,h1_approach_s,h1_dribble_s,h1_completed,"
         "h2_heading_rad,h2_speed_mps,h2_predicted_s,h2_approach_s,h2_dribble_s,h2_completed,h1_failure,h2_failure\n";
  csv.precision(17);
  for (const Ch5Episode& e : t->episodes) {
    csv << e.index << ',' << e.robot_x_m << ',' << e.robot_y_m << ',' << e.robot_theta_rad << ',' << e.ball_x_m << ','
        << e.ball_y_m << ',' << e.destination_x_m << ',' << e.destination_y_m;
    for (const SequenceRun* r : {&e.greedy, &e.refined})
      csv << ',' << r->heading_rad << ',' << r->speed_mps << ',' << r->predicted_s << ',' << r->approach_s << ','
          << r->dribble_s << ',' << (r->completed ? 1 : 0);
    csv << ',' << e.greedy.failure << ',' << e.refined.failure << '\n';
  }
  if (auto ok = models::write_text_file(o.out_dir + "/episodes_5_1.csv", csv.str()); !ok)
    return Result<std::string>::failure(ok.error().message());

  // Tables 5.4–5.6: where does refinement help, and can a meta-model tell?
  const Result<std::string> effects = when_refinement_helps(o, *t);
  if (!effects) return Result<std::string>::failure(effects.error().message());
  if (o.progress)
    o.progress("Tables 5.2(b)/5.3: " + std::to_string(o.waypoint_episodes) + " drives through four way-points, h = 1 … 4");
  const Result<Table53> w = table_5_3(o);
  if (!w) return Result<std::string>::failure(w.error().message());
  json rows = json::array();
  std::string rows_text;
  for (const HorizonRow& r : w->rows) {
    const int k = r.horizon - 1;
    json row = {{"horizon", r.horizon},
                {"n", w->compared},
                {"t_s", r.t_s},
                {"action_s", std::vector<double>(std::begin(r.action_s), std::end(r.action_s))},
                {"seed", {{"t_s", kSeedWaypointT[k]}}}};
    if (r.horizon <= 2)
      row["seed"]["action_s"] = std::vector<double>(std::begin(kSeedWaypointActions[k]), std::end(kSeedWaypointActions[k]));
    char text[320];
    if (r.horizon > 1) {
      const PairedTimes& c = r.against_previous;
      row["against_horizon"] = r.horizon - 1;
      row["improvement_eq53"] = c.improvement_eq53;
      row["improvement_ci95"] = {c.improvement_lo, c.improvement_hi};
      row["p_value"] = c.p_value;
      row["seed"]["improvement_eq53"] = kSeedWaypointImprovement[k];
      row["seed"]["p_value"] = kSeedWaypointP[k];
      std::snprintf(text, sizeof text, "  h = %d: %.2f s (%.2f/%.2f/%.2f/%.2f), against h = %d %.1f %% [%.1f, %.1f], p %.2g; the seed's %.1f s, %.1f %%, p %.3f\n",
                    r.horizon, r.t_s, r.action_s[0], r.action_s[1], r.action_s[2], r.action_s[3], r.horizon - 1,
                    100 * c.improvement_eq53, 100 * c.improvement_lo, 100 * c.improvement_hi, c.p_value,
                    kSeedWaypointT[k], 100 * kSeedWaypointImprovement[k], kSeedWaypointP[k]);
    } else {
      std::snprintf(text, sizeof text, "  h = 1: %.2f s (%.2f/%.2f/%.2f/%.2f); the seed's %.1f s (4.2/6.0/5.8/6.7)\n", r.t_s,
                    r.action_s[0], r.action_s[1], r.action_s[2], r.action_s[3], kSeedWaypointT[0]);
    }
    rows_text += text;
    rows.push_back(row);
  }
  const json table53 = {{"n", w->compared}, {"episodes", w->episodes.size()}, {"optimizer", planning::name(w->optimizer)},
                        {"seed_n", 100}, {"horizons", rows}};
  if (auto ok = models::write_text_file(o.out_dir + "/table_5_3.json", table53.dump(1) + "\n"); !ok)
    return Result<std::string>::failure(ok.error().message());
  std::ostringstream csv53;
  csv53.precision(17);
  csv53 << "episode,robot_x_m,robot_y_m,robot_theta_rad";
  for (int k = 1; k <= kWaypoints; ++k) csv53 << ",waypoint" << k << "_x_m,waypoint" << k << "_y_m";
  for (int h = 1; h <= kWaypoints; ++h) {
    for (int k = 1; k <= kWaypoints; ++k)
      csv53 << ",h" << h << "_heading" << k << "_rad,h" << h << "_speed" << k << "_mps,h" << h << "_action" << k
            << "_s,h" << h << "_predicted" << k << "_s,h" << h << "_plan" << k << "_s";
    csv53 << ",h" << h << "_completed,h" << h << "_failure";
  }
  csv53 << '\n';
  for (const WaypointEpisode& e : w->episodes) {
    csv53 << e.index << ',' << e.robot_x_m << ',' << e.robot_y_m << ',' << e.robot_theta_rad;
    for (int k = 0; k < kWaypoints; ++k) csv53 << ',' << e.x_m[k] << ',' << e.y_m[k];
    for (const WaypointRun& r : e.runs) {
      for (int k = 0; k < kWaypoints; ++k)
        csv53 << ',' << r.heading_rad[k] << ',' << r.speed_mps[k] << ',' << r.action_s[k] << ',' << r.predicted_s[k]
              << ',' << r.plan_s[k];
      csv53 << ',' << (r.completed ? 1 : 0) << ',' << r.failure;
    }
    csv53 << '\n';
  }
  if (auto ok = models::write_text_file(o.out_dir + "/episodes_5_3.csv", csv53.str()); !ok)
    return Result<std::string>::failure(ok.error().message());

  if (o.progress)
    o.progress("the optimisers compared: " + std::to_string(o.optimizer_problems) + " problems of each of 4 kinds");
  const auto compared = compare_optimizers(o);
  if (!compared) return Result<std::string>::failure(compared.error().message());
  json problems = json::array();
  std::string optimizers_text = "Optimisers (mean optimum, median time per solve):\n";
  for (const OptimizerProblem& p : *compared) {
    json runs = json::array();
    optimizers_text += "  " + p.name + ":";
    for (const OptimizerRun& r : p.runs) {
      runs.push_back({{"optimizer", r.optimizer}, {"mean_optimum_s", r.mean_optimum_s}, {"median_ms", r.median_ms},
                      {"mean_evaluations", r.mean_evaluations}});
      char text[160];
      std::snprintf(text, sizeof text, " %s %.3f s in %.2f ms;", r.optimizer.c_str(), r.mean_optimum_s, r.median_ms);
      optimizers_text += text;
    }
    json entry = {{"problem", p.name}, {"description", p.description}, {"n", p.n}, {"exact", p.exact}, {"runs", runs}};
    if (p.exact) {
      entry["merged_rules_mean"] = p.merged_rules_mean;
      entry["merged_rules_max"] = p.merged_rules_max;
      entry["analytic_no_worse_share"] = p.analytic_no_worse_share;
      entry["ga_within_1pct_share"] = p.ga_within_1pct_share;
      entry["analytic_fallbacks"] = p.analytic_fallbacks;
      char text[200];
      std::snprintf(text, sizeof text, " merged rules %.0f (max %zu); analytic <= GA in %.1f %%, GA within 1 %% in %.1f %%",
                    p.merged_rules_mean, p.merged_rules_max, 100 * p.analytic_no_worse_share, 100 * p.ga_within_1pct_share);
      optimizers_text += text;
    } else {
      entry["not_exact"] = p.not_exact;
      optimizers_text += " analytic not exact";
    }
    optimizers_text += "\n";
    problems.push_back(entry);
  }
  const json optimizers = {{"problems", problems},
                           {"goal", {{"analytic_no_worse_share", 1.0}, {"ga_within_1pct_share", 0.99},
                                     {"ga_ms_2_params", 50}, {"ga_ms_8_params", 500}, {"analytic_ms", 5}}},
                           {"seed", {{"ga_extreme_case_s", 0.5}, {"merged_rules", "about 0.4 r1 r2 (150 to 4000)"}}}};
  if (auto ok = models::write_text_file(o.out_dir + "/optimizers.json", optimizers.dump(1) + "\n"); !ok)
    return Result<std::string>::failure(ok.error().message());

  if (o.progress) o.progress("Figs. 5.1, 5.8 and 5.15");
  const Result<std::string> pictures = figures(o);
  if (!pictures) return Result<std::string>::failure(pictures.error().message());

  char host[256] = {};
  ::gethostname(host, sizeof host - 1);
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  const json run = {{"wall_s", wall_s}, {"host", host}, {"jobs", o.jobs}, {"seed", o.seed}};
  if (auto ok = models::write_text_file(o.out_dir + "/run.json", run.dump(1) + "\n"); !ok)
    return Result<std::string>::failure(ok.error().message());
  char line[512];
  std::snprintf(line, sizeof line,
                "Table 5.1 (soccer, simulation; %s): n %zu of %zu, t_h1 %.2f s, t_h2 %.2f s, improvement (Eq. 5.3) "
                "%.1f %% [%.1f, %.1f], p %.2g\n  the seed's: n %d, %.1f s -> %.1f s, %.1f %%, p %.2f\n",
                planning::name(t->optimizer), t->compared, t->episodes.size(), t->t_h1_s, t->t_h2_s,
                100 * t->improvement_eq53, 100 * t->improvement_lo, 100 * t->improvement_hi, t->p_value, kSeedN,
                kSeedTh1, kSeedTh2, 100 * kSeedImprovement, kSeedP);
  char head53[160];
  std::snprintf(head53, sizeof head53, "Tables 5.2(b)/5.3 (four goToPose way-points; %s): n %zu of %zu\n",
                planning::name(w->optimizer), w->compared, w->episodes.size());
  return std::string(line) + *effects + head53 + rows_text + optimizers_text + *pictures + "results: " + o.out_dir + "/table_5_1.json (" + sim::format_number(wall_s, 1) + " s)\n";
}

}  // namespace midsize::experiments
