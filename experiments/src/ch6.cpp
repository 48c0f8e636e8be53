#include "midsize/experiments/ch6.hpp"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <mutex>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>

#include "detail/draws.hpp"
#include "detail/jobs.hpp"
#include "detail/lab.hpp"
#include "detail/plot.hpp"
#include "midsize/agents/action_models.hpp"
#include "midsize/agents/agilo.hpp"
#include "midsize/agents/assertion.hpp"
#include "midsize/models/dataset.hpp"
#include "midsize/models/decision_tree.hpp"
#include "midsize/models/model_tree.hpp"

namespace midsize::experiments {
namespace {

using json = nlohmann::json;
constexpr double kPi = std::numbers::pi;
constexpr double kPositionTolerance_m = 0.10;  // a pose reached: as Chapter 4's goToPose episodes end
constexpr double kHeadingTolerance_rad = 0.25;
constexpr double kBallMoved_m = 0.02;          // the ball disturbed: touched, or moved this far
constexpr double kGoalInset_m = 0.5;           // goal poses this far inside the field lines, as Table 4.4's
constexpr double kMaxGoalSpeed_mps = 1.0;      // the goToPose model's v_g range
constexpr std::array<double, 4> kTolerance = agents::kLegTolerance;  // where a leg ends round its goal

// the seed's Table 6.1 (n = 100): shares of all episodes
constexpr int kSeedN = 100;
constexpr double kSeedWithout = 0.47, kSeedWith = 0.97;
constexpr double kSeedFailFail = 0.02, kSeedFailSuccess = 0.60, kSeedSuccessFail = 0.01, kSeedSuccessSuccess = 0.37;
constexpr double kSeedUnnecessaryShare = 0.10, kSeedUnnecessarySlowdown = 0.08;

/// The lab, its robot's limits, the goToPose duration model and the collision tree.
struct Setup {
  sim::MatchModel lab;
  agents::MotionLimits limits;
  agents::CollisionModels models;
  planning::LegModels legs;  // over `models`
};

Result<Setup> set_up(const Ch6Options& o) {
  if (o.episodes < 1) return Result<Setup>::failure("ch6: --episodes must be at least 1");
  if (o.optimizer == planning::Optimizer::kAnalytic)
    return Result<Setup>::failure(
        "ch6: the analytic minimiser is not exact with the subgoal's x and y free (App. C.3.4); use sampling "
        "(the seed's) or the genetic algorithm");
  Setup s;
  auto lab = sim::load_match_file(detail::lab_file(o.config_dir, "agilo"));
  if (!lab) return Result<Setup>::failure(lab.error().message());
  s.lab = std::move(*lab);
  s.limits = detail::limits_of(s.lab.type_of(sim::RobotId{0}), s.lab.ball.radius_m);
  auto models =
      agents::CollisionModels::load((o.config_dir.empty() ? sim::default_config_dir() : o.config_dir) + "/models", "agilo");
  if (!models) return Result<Setup>::failure(models.error().message());
  s.models = std::move(*models);
  return s;
}

/// Where the ball lies: as in Table 4.4's runs, one position tolerance
/// beyond the handler of the robot standing at the goal pose (docs/learning.md).
sim::Vec2 ball_at(const Setup& s, const planning::Pose& goal) {
  const double ahead = s.limits.reach_m + kPositionTolerance_m;
  return {goal[0] + ahead * std::cos(goal[2]), goal[1] + ahead * std::sin(goal[2])};
}

/// The first leg's clearance: the straight line to the subgoal passes the
/// ball by at least half the robot's diagonal, the ball's radius and 5 cm
/// (goToPose's path bends towards its lead point, about that much).
std::function<bool(const planning::Pose&, const planning::Pose&)> clear_of_ball(const Setup& s, const planning::Pose& goal) {
  const sim::Vec2 ball = ball_at(s, goal);
  const sim::RobotTypeDef& type = s.lab.type_of(sim::RobotId{0});
  return agents::clear_of({ball.x, ball.y}, 0.5 * std::hypot(type.length_m, type.width_m) + s.lab.ball.radius_m + 0.05);
}

/// A random start at rest and goal pose of episode `index`, from the master seed alone.
Ch6Episode draw_episode(const Setup& s, std::uint64_t seed, std::uint32_t index) {
  detail::Draws draws(seed ^ 0xc6ULL, index);
  const double hx = s.lab.field.half_length() - kGoalInset_m, hy = s.lab.field.half_width() - kGoalInset_m;
  Ch6Episode e;
  e.index = index;
  for (;;) {
    e.start = {draws.uniform(-hx, hx), draws.uniform(-hy, hy), draws.uniform(-kPi, kPi), 0};
    e.goal = {draws.uniform(-hx, hx), draws.uniform(-hy, hy), draws.uniform(-kPi, kPi),
              draws.uniform(0, kMaxGoalSpeed_mps)};
    const sim::Vec2 b = ball_at(s, e.goal);
    if (std::abs(b.x) < s.lab.field.half_length() && std::abs(b.y) < s.lab.field.half_width() &&
        std::hypot(b.x - e.start[0], b.y - e.start[1]) > 0.6)
      return e;
  }
}

/// A path point for the pictures.
struct PathPoint {
  double t_s, x_m, y_m;
};

/// Drives the approach in the lab — through `subgoal` if given — from the
/// episode's start under noise from the episode alone (so both runs of an
/// episode meet the same noise), watching the ball.
void execute(const Setup& s, const Ch6Options& o, const Ch6Episode& e, const std::optional<planning::Pose>& subgoal,
             ApproachRun& run, std::vector<PathPoint>* path = nullptr) {
  sim::MatchModel model = s.lab;
  model.seed = detail::chain_seed(o.seed ^ 0xc6ULL, e.index);
  sim::Simulation sim(model);
  const sim::RobotId robot{0};
  sim.place_robot(robot, {e.start[0], e.start[1], e.start[2]});
  const sim::Vec2 ball = ball_at(s, e.goal);
  sim.place_ball(ball);
  const std::uint64_t touches = sim.state().counters.ball_touches;
  const double t0 = sim.state().time_s;
  std::vector<planning::Pose> legs;
  if (subgoal) legs.push_back(*subgoal);
  legs.push_back(e.goal);
  for (std::size_t leg = 0; leg < legs.size(); ++leg) {
    const planning::Pose& to = legs[leg];
    const agents::agilo::PoseGoal goal{{to[0], to[1]}, to[2], to[3]};
    const double leg_t0 = sim.state().time_s;
    for (;;) {
      const sim::WorldState& w = sim.state();
      if (path) path->push_back({w.time_s - t0, w.robots[0].pose.x, w.robots[0].pose.y});
      if (w.counters.ball_touches != touches ||
          std::hypot(w.ball.position.x - ball.x, w.ball.position.y - ball.y) > kBallMoved_m) {
        run.collided = true;
        run.collided_leg = static_cast<int>(leg);
        return;
      }
      const sim::Pose2& p = w.robots[0].pose;
      if (std::hypot(p.x - to[0], p.y - to[1]) <= kPositionTolerance_m &&
          std::abs(std::remainder(p.theta - to[2], 2 * kPi)) <= kHeadingTolerance_rad)
        break;
      if (w.time_s - leg_t0 >= o.timeout_s) {
        run.timed_out = true;
        return;
      }
      detail::drive_to_pose(sim, robot, s.limits, goal);
    }
  }
  run.reached = true;
  run.duration_s = sim.state().time_s - t0;
}

planning::AssertionOptions assertion_options(const Setup& s, const Ch6Options& o, std::uint32_t index) {
  planning::AssertionOptions a;
  a.optimizer = o.optimizer;
  a.seed = detail::chain_seed(o.seed ^ 0xa55e7ULL, index);
  a.ga.seed = a.seed;
  const double hx = s.lab.field.half_length() - 0.3, hy = s.lab.field.half_width() - 0.3;
  a.ranges = {planning::Range{-hx, hx}, planning::Range{-hy, hy}, planning::Range{-kPi, kPi, true},
              planning::Range{0, kMaxGoalSpeed_mps}};
  a.margin = o.margin;
  return a;
}

/// One episode both ways.
Result<bool> run_episode(const Setup& s, const Ch6Options& o, Ch6Episode& e) {
  planning::LegModels legs = s.legs;
  if (o.clear_first_leg) legs.first_leg_clear = clear_of_ball(s, e.goal);
  const auto a = planning::assert_subgoal(legs, e.start, e.goal, assertion_options(s, o, e.index));
  if (!a) return Result<bool>::failure(a.error().message());
  e.predicted_fail = a->needed;
  e.direct.predicted_s = a->direct_predicted_s;
  execute(s, o, e, std::nullopt, e.direct);
  if (!a->needed) {  // no assertion: the same run, from the same state under the same noise
    e.with = e.direct;
    return true;
  }
  if (!a->found) {  // nothing predicted to succeed: approach directly, and say so
    e.no_subgoal = true;
    e.with = e.direct;
    return true;
  }
  e.with.asserted = true;
  e.with.subgoal = a->subgoal;
  e.with.predicted_s = a->predicted_s;
  execute(s, o, e, a->subgoal, e.with);
  return true;
}

/// The set-up where it stays (the legs' models refer to it).
Result<std::unique_ptr<Setup>> set_up_with_legs(const Ch6Options& o) {
  Result<Setup> setup = set_up(o);
  if (!setup) return setup.error();
  auto s = std::make_unique<Setup>(std::move(*setup));
  s->legs = s->models.legs();
  return s;
}

void count(Confusion& c, bool predicted_fail, const ApproachRun& r) {
  if (predicted_fail) ++(r.reached ? c.fail_success : c.fail_fail);
  else ++(r.reached ? c.success_success : c.success_fail);
}

json confusion_json(const Confusion& c, std::size_t n) {
  const double d = std::max<double>(1.0, static_cast<double>(n));
  return {{"counts",
           {{"predicted_fail_observed_fail", c.fail_fail},
            {"predicted_fail_observed_success", c.fail_success},
            {"predicted_success_observed_fail", c.success_fail},
            {"predicted_success_observed_success", c.success_success}}},
          {"shares",
           {{"predicted_fail_observed_fail", c.fail_fail / d},
            {"predicted_fail_observed_success", c.fail_success / d},
            {"predicted_success_observed_fail", c.success_fail / d},
            {"predicted_success_observed_success", c.success_success / d}}}};
}

double success_rate(const Confusion& c, std::size_t n) {
  return n ? static_cast<double>(c.fail_success + c.success_success) / static_cast<double>(n) : 0.0;
}

}  // namespace

Result<Table61> table_6_1(const Ch6Options& o) {
  Result<std::unique_ptr<Setup>> setup = set_up_with_legs(o);
  if (!setup) return Result<Table61>::failure(setup.error().message());
  const Setup& s = **setup;
  Table61 t;
  t.optimizer = o.optimizer;
  t.episodes.resize(static_cast<std::size_t>(o.episodes));
  std::atomic<int> done{0};
  std::mutex failure_mutex;
  std::optional<std::string> failure;
  detail::for_each_index(o.episodes, o.jobs, [&](int k) {
    Ch6Episode& e = t.episodes[static_cast<std::size_t>(k)];
    e = draw_episode(s, o.seed, static_cast<std::uint32_t>(k));
    if (auto ok = run_episode(s, o, e); !ok) {
      const std::lock_guard<std::mutex> lock(failure_mutex);
      if (!failure) failure = ok.error().message();
    }
    const int now = ++done;
    if (o.count) o.count(now, o.episodes);
  });
  if (failure) return Result<Table61>::failure(*failure);
  std::vector<double> direct_s, asserted_s;
  for (const Ch6Episode& e : t.episodes) {
    if (!e.judged()) continue;
    ++t.n;
    count(t.without, e.predicted_fail, e.direct);
    count(t.with, e.predicted_fail, e.with);
    if (e.no_subgoal) ++t.no_subgoal;
    if (e.with.asserted && e.direct.reached) {
      ++t.unnecessary;
      if (e.with.reached) {
        direct_s.push_back(e.direct.duration_s);
        asserted_s.push_back(e.with.duration_s);
      }
    }
  }
  t.unnecessary_times = compare_paired(direct_s, asserted_s);
  return t;
}

Result<Ch6Episode> ch6_episode(const Ch6Options& o, const planning::Pose& start, const planning::Pose& goal,
                               std::uint32_t index) {
  Result<std::unique_ptr<Setup>> setup = set_up_with_legs(o);
  if (!setup) return setup.error();
  Ch6Episode e;
  e.index = index;
  e.start = start;
  e.goal = goal;
  if (auto ok = run_episode(**setup, o, e); !ok) return ok.error();
  return e;
}

namespace {

std::string path_csv(const std::vector<PathPoint>& path) {
  std::ostringstream out;
  out << "t_s,x_m,y_m\n";
  for (const PathPoint& p : path) out << p.t_s << ',' << p.x_m << ',' << p.y_m << '\n';
  return out.str();
}

/// Fig. 6.5: for one asserted episode, the two legs' predicted time over the
/// subgoal's position (its heading and speed as chosen), blank where the
/// second leg is predicted to fail. Fig. 6.6: three approaches — one
/// predicted to succeed, driven directly, and two asserted — and where all
/// subgoals land in the goal pose's frame.
Result<bool> figures(const Ch6Options& o, const Setup& s, const Table61& t) {
  std::vector<const Ch6Episode*> direct, asserted;
  for (const Ch6Episode& e : t.episodes) {
    if (!e.predicted_fail && e.direct.reached && direct.empty()) direct.push_back(&e);
    if (e.with.asserted && e.with.reached && asserted.size() < 2) asserted.push_back(&e);
  }
  if (asserted.empty()) return true;  // nothing asserted: nothing to draw
  const Ch6Episode& a = *asserted.front();
  std::ostringstream grid;
  grid << "x_m,y_m,first_s,second_s,total_s\n";
  const planning::Pose& via = a.with.subgoal;
  for (int ix = -40; ix <= 40; ++ix) {
    for (int iy = -40; iy <= 40; ++iy) {
      const planning::Pose at{a.goal[0] + 0.05 * ix, a.goal[1] + 0.05 * iy, via[2], via[3]};
      grid << at[0] << ',' << at[1];
      const auto first = s.legs.duration(a.start, at), second = s.legs.duration(at, a.goal);
      if (s.legs.succeeds(at, a.goal) && first && second)
        grid << ',' << *first << ',' << *second << ',' << *first + *second << '\n';
      else
        grid << ",NaN,NaN,NaN\n";
    }
    grid << '\n';
  }
  if (auto ok = models::write_text_file(o.out_dir + "/fig_6_5.csv", grid.str()); !ok) return ok.error();
  char marks[512];
  std::snprintf(marks, sizeof marks,
                "set object 1 circle at %.4f,%.4f size 0.08 fc rgb 'black' fs solid front\n"
                "set object 2 circle at %.4f,%.4f size 0.11 fc rgb 'orange' fs solid front\n"
                "set label 1 'subgoal' at %.4f,%.4f front point pt 7 ps 1.5 lc rgb 'white' offset 0.8,0\n",
                a.goal[0], a.goal[1], ball_at(s, a.goal).x, ball_at(s, a.goal).y, via[0], via[1]);
  if (o.plots) {
    if (auto ok = detail::plot(o.out_dir, "fig_6_5",
                               "set title \"Fig. 6.5: predicted time of both legs over the subgoal's position\\n(heading " +
                                   std::to_string(std::lround(via[2] * 180 / kPi)) +
                                   " deg and speed as chosen; blank: the second leg predicted to fail)\"\n"
                                   "set xlabel 'x (m)'\nset ylabel 'y (m)'\nset size ratio -1\nset view map\n"
                                   "set cblabel 'predicted time (s)'\n" +
                                   std::string(marks) +
                                   "splot 'fig_6_5.csv' using 1:2:5 with pm3d notitle\n");
        !ok)
      return ok.error();
  }
  // Fig. 6.6: the three approaches, driven again with their paths recorded
  std::vector<const Ch6Episode*> shown = direct;
  shown.insert(shown.end(), asserted.begin(), asserted.end());
  std::string plot_lines, objects;
  int k = 0;
  for (const Ch6Episode* e : shown) {
    std::vector<PathPoint> path;
    ApproachRun again;
    execute(s, o, *e, e->with.asserted ? std::optional<planning::Pose>(e->with.subgoal) : std::nullopt, again, &path);
    const std::string name = "fig_6_6_path" + std::to_string(++k) + ".csv";
    if (auto ok = models::write_text_file(o.out_dir + "/" + name, path_csv(path)); !ok) return ok.error();
    plot_lines += std::string(plot_lines.empty() ? "plot " : ", ") + "'" + name + "' using 2:3 with lines lw 2 title '" +
                  (e->with.asserted ? "asserted, episode " : "direct, episode ") + std::to_string(e->index) + "'";
    const sim::Vec2 b = ball_at(s, e->goal);
    char obj[256];
    std::snprintf(obj, sizeof obj, "set object %d circle at %.4f,%.4f size 0.11 fc rgb 'orange' fs solid front\n",
                  10 + k, b.x, b.y);
    objects += obj;
  }
  std::ostringstream framed;
  framed << "forward_m,left_m\n";
  for (const Ch6Episode& e : t.episodes) {
    if (!e.with.asserted) continue;
    const double dx = e.with.subgoal[0] - e.goal[0], dy = e.with.subgoal[1] - e.goal[1];
    const double c = std::cos(e.goal[2]), sn = std::sin(e.goal[2]);
    framed << dx * c + dy * sn << ',' << -dx * sn + dy * c << '\n';
  }
  if (auto ok = models::write_text_file(o.out_dir + "/fig_6_6_subgoals.csv", framed.str()); !ok) return ok.error();
  std::ostringstream shown_subgoals;
  shown_subgoals << "x_m,y_m\n";
  for (const Ch6Episode* e : shown)
    if (e->with.asserted) shown_subgoals << e->with.subgoal[0] << ',' << e->with.subgoal[1] << '\n';
  if (auto ok = models::write_text_file(o.out_dir + "/fig_6_6_shown_subgoals.csv", shown_subgoals.str()); !ok)
    return ok.error();
  if (o.plots) {
    if (auto ok = detail::plot(o.out_dir, "fig_6_6",
                               "set title \"Fig. 6.6: approaches to a lying ball (orange): direct where no collision\\nis "
                               "predicted, else through the asserted subgoal (black)\"\n"
                               "set xlabel 'x (m)'\nset ylabel 'y (m)'\nset size ratio -1\nset key outside below\n" +
                                   objects + plot_lines +
                                   ", 'fig_6_6_shown_subgoals.csv' using 1:2 with points pt 7 ps 1.8 lc rgb 'black' "
                                   "title 'subgoal'\n");
        !ok)
      return ok.error();
    if (auto ok = detail::plot(o.out_dir, "fig_6_6_subgoals",
                               "set title \"Where the asserted subgoals land, in the frame of the goal pose\\n(at 0, "
                               "facing +x; the ball ahead)\"\nset xlabel 'forward (m)'\nset ylabel 'left (m)'\n"
                               "set size ratio -1\n"
                               "set object 1 circle at " + std::to_string(s.limits.reach_m + kPositionTolerance_m) +
                                   ",0 size 0.11 fc rgb 'orange' fs solid front\n"
                               "set object 2 rectangle center 0,0 size 0.2,0.2 fc rgb 'black' fs solid front\n"
                               "plot 'fig_6_6_subgoals.csv' using 1:2 with points pt 7 ps 0.6 title 'subgoal (goal "
                               "pose: the black square)'\n");
        !ok)
      return ok.error();
  }
  return true;
}

}  // namespace

Result<std::string> reproduce_ch6(const Ch6Options& o) {
  const auto started = std::chrono::steady_clock::now();
  if (o.progress)
    o.progress("Table 6.1: " + std::to_string(o.episodes) + " approaches to a lying ball, without and with assertion");
  const Result<Table61> t = table_6_1(o);
  if (!t) return Result<std::string>::failure(t.error().message());
  std::error_code ec;
  std::filesystem::create_directories(o.out_dir, ec);
  if (ec) return Result<std::string>::failure("cannot create " + o.out_dir + ": " + ec.message());
  const double n = std::max<double>(1.0, static_cast<double>(t->n));
  const double with_rate = success_rate(t->with, t->n), without_rate = success_rate(t->without, t->n);
  const double residual = static_cast<double>(t->with.fail_fail + t->with.success_fail) / n;
  const PairedTimes& u = t->unnecessary_times;
  json table = {
      {"n", t->n},
      {"margin", o.margin},
      {"first_leg_clear_of_ball", o.clear_first_leg},
      {"episodes", t->episodes.size()},
      {"left_out_timed_out", t->episodes.size() - t->n},
      {"optimizer", planning::name(t->optimizer)},
      {"without", {{"success_rate", without_rate}, {"confusion", confusion_json(t->without, t->n)}}},
      {"with",
       {{"success_rate", with_rate},
        {"residual_collision_rate", residual},
        {"no_subgoal_found", t->no_subgoal},
        {"confusion", confusion_json(t->with, t->n)}}},
      {"unnecessary_share", static_cast<double>(t->unnecessary) / n},
      // Eq. 5.3 turned round: the mean of t_asserted / t_direct − 1 over those both reached
      {"unnecessary_slowdown", -u.improvement_eq53},
      {"unnecessary_slowdown_ci95", {-u.improvement_hi, -u.improvement_lo}},
      {"unnecessary_compared", u.n},
      {"unnecessary_t_direct_s", u.t_base_s},
      {"unnecessary_t_asserted_s", u.t_new_s},
      {"unnecessary_p_value", u.p_value},
      {"seed",
       {{"n", kSeedN},
        {"without_success_rate", kSeedWithout},
        {"with_success_rate", kSeedWith},
        {"with_shares",
         {{"predicted_fail_observed_fail", kSeedFailFail},
          {"predicted_fail_observed_success", kSeedFailSuccess},
          {"predicted_success_observed_fail", kSeedSuccessFail},
          {"predicted_success_observed_success", kSeedSuccessSuccess}}},
        {"unnecessary_share", kSeedUnnecessaryShare},
        {"unnecessary_slowdown", kSeedUnnecessarySlowdown}}}};
  // the margin's trade-off: fewer collisions from the second leg, longer detours
  std::string sweep_text;
  if (o.margin_sweep) {
    json sweep = json::array();
    for (double scale : {0.0, 1.0, 1.5, 2.0}) {
      Ch6Options m = o;
      for (std::size_t k = 0; k < 4; ++k) m.margin[k] = scale * kTolerance[k];
      const Result<Table61> r = m.margin == o.margin ? t : table_6_1(m);
      if (!r) return Result<std::string>::failure(r.error().message());
      const double rn = std::max<double>(1.0, static_cast<double>(r->n));
      const double rw = success_rate(r->with, r->n);
      sweep.push_back({{"margin", m.margin},
                       {"tolerances", scale},
                       {"with_success_rate", rw},
                       {"residual_collision_rate", static_cast<double>(r->with.fail_fail + r->with.success_fail) / rn},
                       {"unnecessary_slowdown", -r->unnecessary_times.improvement_eq53},
                       {"no_subgoal_found", r->no_subgoal}});
      char line[200];
      std::snprintf(line, sizeof line, "  margin %.1f x the tolerance: success %.1f %%, slower where unnecessary %.1f %%\n",
                    scale, 100 * rw, -100 * r->unnecessary_times.improvement_eq53);
      sweep_text += line;
    }
    table["margin_sweep"] = sweep;
  }
  if (auto ok = models::write_text_file(o.out_dir + "/table_6_1.json", table.dump(1) + "\n"); !ok)
    return Result<std::string>::failure(ok.error().message());
  std::ostringstream csv;
  csv.precision(17);
  csv << "episode,start_x_m,start_y_m,start_theta_rad,start_v_mps,goal_x_m,goal_y_m,goal_theta_rad,goal_v_mps,predicted_fail,"
         "no_subgoal,direct_predicted_s,direct_reached,direct_collided,direct_timed_out,direct_s,asserted,subgoal_x_m,"
         "subgoal_y_m,subgoal_theta_rad,subgoal_v_mps,with_predicted_s,with_reached,with_collided,with_collided_leg,"
         "with_timed_out,with_s\n";
  for (const Ch6Episode& e : t->episodes) {
    csv << e.index;
    for (double v : e.start) csv << ',' << v;
    for (double v : e.goal) csv << ',' << v;
    csv << ',' << e.predicted_fail << ',' << e.no_subgoal << ',' << e.direct.predicted_s << ',' << e.direct.reached << ','
        << e.direct.collided << ',' << e.direct.timed_out << ',' << e.direct.duration_s << ',' << e.with.asserted;
    for (double v : e.with.subgoal) csv << ',' << v;
    csv << ',' << e.with.predicted_s << ',' << e.with.reached << ',' << e.with.collided << ',' << e.with.collided_leg
        << ',' << e.with.timed_out << ',' << e.with.duration_s << '\n';
  }
  if (auto ok = models::write_text_file(o.out_dir + "/episodes_6_1.csv", csv.str()); !ok)
    return Result<std::string>::failure(ok.error().message());
  if (o.progress) o.progress("Figs. 6.5 and 6.6");
  {
    Result<std::unique_ptr<Setup>> setup = set_up_with_legs(o);
    if (!setup) return Result<std::string>::failure(setup.error().message());
    if (auto ok = figures(o, **setup, *t); !ok) return Result<std::string>::failure(ok.error().message());
  }

  char host[256] = {};
  ::gethostname(host, sizeof host - 1);
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  const json run = {{"wall_s", wall_s}, {"host", host}, {"jobs", o.jobs}, {"seed", o.seed}};
  if (auto ok = models::write_text_file(o.out_dir + "/run.json", run.dump(1) + "\n"); !ok)
    return Result<std::string>::failure(ok.error().message());

  auto pct = [&](std::size_t k) { return 100.0 * static_cast<double>(k) / n; };
  char text[1400];
  std::snprintf(
      text, sizeof text,
      "Table 6.1 (soccer, simulation; %s): n %zu of %zu (the seed's %d), shares of all episodes\n"
      "                    without assertion          with assertion\n"
      "                    obs. Fail   obs. Success   obs. Fail          obs. Success\n"
      "  predicted Fail    %5.1f %%     %5.1f %%        %5.1f %% (seed %2.0f %%)  %5.1f %% (seed %2.0f %%)\n"
      "  predicted Success %5.1f %%     %5.1f %%        %5.1f %% (seed %2.0f %%)  %5.1f %% (seed %2.0f %%)\n"
      "  success without %.1f %% (seed %.0f %%), with %.1f %% (seed %.0f %%); residual collisions %.1f %%; no "
      "subgoal found %zu\n"
      "  unnecessary assertions %.1f %% of episodes (seed %.0f %%), slower by %.1f %% [%.1f, %.1f] (seed %.0f %%), "
      "n %zu\n",
      planning::name(t->optimizer), t->n, t->episodes.size(), kSeedN, pct(t->without.fail_fail),
      pct(t->without.fail_success), pct(t->with.fail_fail), 100 * kSeedFailFail, pct(t->with.fail_success),
      100 * kSeedFailSuccess, pct(t->without.success_fail), pct(t->without.success_success), pct(t->with.success_fail),
      100 * kSeedSuccessFail, pct(t->with.success_success), 100 * kSeedSuccessSuccess, 100 * without_rate,
      100 * kSeedWithout, 100 * with_rate, 100 * kSeedWith, 100 * residual, t->no_subgoal,
      pct(t->unnecessary), 100 * kSeedUnnecessaryShare, -100 * u.improvement_eq53, -100 * u.improvement_hi,
      -100 * u.improvement_lo, 100 * kSeedUnnecessarySlowdown, u.n);
  return std::string(text) + sweep_text + "results: " + o.out_dir + "/table_6_1.json (" + std::to_string(std::lround(wall_s)) +
         " s)\n";
}

}  // namespace midsize::experiments
