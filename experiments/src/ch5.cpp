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
#include "detail/lab.hpp"
#include "midsize/agents/action_models.hpp"
#include "midsize/agents/agilo.hpp"
#include "midsize/experiments/series.hpp"
#include "midsize/models/dataset.hpp"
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

Result<models::ModelTree> load_tree(const std::string& path) {
  std::ifstream in(path);
  if (!in) return Result<models::ModelTree>::failure("cannot read the model " + path);
  std::stringstream text;
  text << in.rdbuf();
  return models::ModelTree::from_json(text.str(), path);
}

/// The lab, its robot's limits and the two actions' models.
struct Setup {
  sim::MatchModel lab;
  agents::MotionLimits limits;
  models::ModelTree approach, dribble;
};

/// Where the robot stands when its handler holds the ball, arriving along `heading`.
Eigen::Vector2d approach_point(const Setup& s, double ball_x, double ball_y, double heading) {
  return {ball_x - s.limits.reach_m * std::cos(heading), ball_y - s.limits.reach_m * std::sin(heading)};
}

/// The sequence to refine: goToPose onto the ball at (φ, v), then dribbleBall to the destination.
planning::Sequence sequence_of(const Setup& s, const Ch5Episode& e) {
  planning::Sequence q;
  q.free[1] = {-kPi, kPi, true};           // φ at the ball, rad
  q.free[2] = {0.0, kMaxSpeedAtBall_mps};  // v at the ball, m/s
  const agents::RobotMotion start{e.robot_x_m, e.robot_y_m, e.robot_theta_rad, 0, 0};
  q.steps.push_back({"goToPose", {1, 2}, [&s, &e, start](std::span<const double> p) -> std::optional<double> {
                       const Eigen::Vector2d at = approach_point(s, e.ball_x_m, e.ball_y_m, p[0]);
                       return s.approach.predict(agents::go_to_pose_features(start, at.x(), at.y(), p[0], p[1]));
                     }, {}});
  q.steps.push_back({"dribbleBall", {1, 2}, [&s, &e](std::span<const double> p) -> std::optional<double> {
                       const Eigen::Vector2d at = approach_point(s, e.ball_x_m, e.ball_y_m, p[0]);
                       const agents::RobotMotion arrived{at.x(), at.y(), p[0], p[1] * std::cos(p[0]),
                                                         p[1] * std::sin(p[0])};
                       return s.dribble.predict(
                           agents::go_to_position_features(arrived, e.destination_x_m, e.destination_y_m));
                     }, {}});
  return q;
}

/// Runs the sequence in the lab from the episode's state with the subgoal
/// (φ, v); the noise derives from the episode alone, so h = 1 and h = 2 run
/// from the identical state under identical noise.
void execute(const Setup& s, const Ch5Options& o, const Ch5Episode& e, SequenceRun& run) {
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
  };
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
    step(agents::agilo::dribble_ball(pose(), {e.destination_x_m, e.destination_y_m}));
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

Result<Setup> set_up(const Ch5Options& o) {
  Setup s;
  auto lab = sim::load_match_file(detail::lab_file(o.config_dir, "agilo"));
  if (!lab) return Result<Setup>::failure(lab.error().message());
  s.lab = std::move(*lab);
  s.limits = detail::limits_of(s.lab.type_of(sim::RobotId{0}), s.lab.ball.radius_m);
  const std::string models = (o.config_dir.empty() ? sim::default_config_dir() : o.config_dir) + "/models/";
  auto approach = load_tree(models + "agilo_goToPose.json");
  if (!approach) return Result<Setup>::failure(approach.error().message());
  auto dribble = load_tree(models + "agilo_dribbleBall.json");
  if (!dribble) return Result<Setup>::failure(dribble.error().message());
  s.approach = std::move(*approach);
  s.dribble = std::move(*dribble);
  return s;
}

}  // namespace

Result<Table51> table_5_1(const Ch5Options& o) {
  if (o.episodes < 1) return Result<Table51>::failure("ch5: --episodes must be at least 1");
  if (o.optimizer == planning::Optimizer::kAnalytic)
    return Result<Table51>::failure(
        "ch5: the analytic minimiser is not exact here: the approach's features are not affine in the heading "
        "at the ball (App. C.3.4); use the genetic algorithm or sampling");
  const Result<Setup> setup = set_up(o);
  if (!setup) return Result<Table51>::failure(setup.error().message());
  Table51 t;
  t.optimizer = o.optimizer;
  t.episodes.resize(static_cast<std::size_t>(o.episodes));
  std::atomic<int> next{0}, done{0};
  std::mutex progress_mutex;
  std::string problem;
  auto work = [&] {
    for (int k; (k = next.fetch_add(1)) < o.episodes;) {
      Ch5Episode e = draw_episode(setup->lab, o.seed, static_cast<std::uint32_t>(k));
      const planning::Sequence q = sequence_of(*setup, e);
      for (int h : {1, 2}) {
        planning::RefineOptions ro;
        ro.optimizer = o.optimizer;
        ro.ga.seed = detail::chain_seed(o.seed, static_cast<std::uint64_t>(k) * 2 + static_cast<std::uint64_t>(h));
        ro.sampling_seed = ro.ga.seed;
        const auto r = planning::refine(q, h, ro);
        SequenceRun& run = h == 1 ? e.greedy : e.refined;
        if (!r || !r->found) {
          const std::lock_guard lock(progress_mutex);
          if (problem.empty()) problem = r ? "no valid subgoal for episode " + std::to_string(k) : r.error().message();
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
    }
  };
  std::vector<std::thread> threads;
  for (int j = 1; j < std::clamp(o.jobs, 1, o.episodes); ++j) threads.emplace_back(work);
  work();
  for (std::thread& th : threads) th.join();
  if (!problem.empty()) return Result<Table51>::failure("ch5: " + problem);

  std::vector<double> improvement, difference;
  double sum1 = 0, sum2 = 0;
  for (const Ch5Episode& e : t.episodes) {
    if (!e.greedy.completed || !e.refined.completed) continue;
    sum1 += e.greedy.total_s();
    sum2 += e.refined.total_s();
    improvement.push_back(1.0 - e.refined.total_s() / e.greedy.total_s());
    difference.push_back(e.greedy.total_s() - e.refined.total_s());
  }
  t.compared = improvement.size();
  if (t.compared < 2) return t;  // nothing to compare: the episodes say why (their failures)
  t.t_h1_s = sum1 / static_cast<double>(t.compared);
  t.t_h2_s = sum2 / static_cast<double>(t.compared);
  const Interval i = interval95(improvement);
  t.improvement_eq53 = i.mean;
  t.improvement_lo = i.lo;
  t.improvement_hi = i.hi;
  // the paired (dependent) t-test of the durations, two-sided
  const Interval d = interval95(difference);
  double ss = 0;
  for (double v : difference) ss += (v - d.mean) * (v - d.mean);
  const double n = static_cast<double>(t.compared);
  const double sd = std::sqrt(ss / (n - 1));
  if (sd > 0) {
    const double stat = d.mean / (sd / std::sqrt(n));
    const boost::math::students_t dist(n - 1);
    t.p_value = 2 * boost::math::cdf(boost::math::complement(dist, std::abs(stat)));
  } else {
    t.p_value = d.mean == 0 ? 1.0 : 0.0;
  }
  return t;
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
  return std::string(line) + "results: " + o.out_dir + "/table_5_1.json (" + sim::format_number(wall_s, 1) + " s)\n";
}

}  // namespace midsize::experiments
