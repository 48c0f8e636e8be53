#include "midsize/experiments/ch4.hpp"

#include <unistd.h>

#include <algorithm>
#include <array>
#include <optional>
#include <atomic>
#include <thread>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <utility>
#include <nlohmann/json.hpp>
#include <numbers>

#include "detail/draws.hpp"
#include "detail/lab.hpp"
#include "detail/plot.hpp"
#include "detail/shards.hpp"
#include "midsize/experiments/episodes.hpp"
#include "midsize/models/decision_tree.hpp"
#include "midsize/models/model_tree.hpp"

namespace midsize::experiments {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

// n_i, the examples taken per episode (0 = all), as the seed's Fig. 4.5 sweeps them
const std::vector<int> kExamplesPerEpisode = {1, 2, 5, 10, 20, 30, 40, 60, 80, 100, 0};

std::string ni_name(int ni) { return ni == 0 ? "all" : std::to_string(ni); }

struct Split {
  std::vector<Episode> train, validation, test;  // ½, ¼, ¼ of the episodes
};

// the episodes in an order drawn from the seed, cut into ½, ¼ and ¼ (Fig. 4.9)
Split split(std::vector<Episode> episodes, std::uint64_t seed) {
  detail::Draws draws(seed, 0x5eed);
  for (std::size_t i = episodes.size(); i > 1; --i)
    std::swap(episodes[i - 1], episodes[static_cast<std::size_t>(draws.uniform() * static_cast<double>(i))]);
  Split s;
  const std::size_t half = episodes.size() / 2, three_quarters = episodes.size() * 3 / 4;
  s.train.assign(episodes.begin(), episodes.begin() + static_cast<std::ptrdiff_t>(half));
  s.validation.assign(episodes.begin() + static_cast<std::ptrdiff_t>(half),
                      episodes.begin() + static_cast<std::ptrdiff_t>(three_quarters));
  s.test.assign(episodes.begin() + static_cast<std::ptrdiff_t>(three_quarters), episodes.end());
  return s;
}

std::vector<Episode> joined(const std::vector<Episode>& a, const std::vector<Episode>& b) {
  std::vector<Episode> out = a;
  out.insert(out.end(), b.begin(), b.end());
  return out;
}

int reached_in(const std::vector<Episode>& episodes) {
  return static_cast<int>(std::count_if(episodes.begin(), episodes.end(), [](const Episode& e) { return e.reached; }));
}

double mean_duration(const std::vector<Episode>& episodes) {
  double sum = 0;
  int n = 0;
  for (const Episode& e : episodes)
    if (e.reached) {
      sum += e.duration_s;
      ++n;
    }
  return n ? sum / n : 0.0;
}

struct Errors {
  double mae = 0, rmse = 0;
};
template <typename Predict>
Errors errors_of(const models::Dataset& test, Predict predict) {
  Errors e;
  for (std::size_t i = 0; i < test.size(); ++i) {
    const double d = predict(i) - test.y[i];
    e.mae += std::abs(d);
    e.rmse += d * d;
  }
  const double n = static_cast<double>(std::max<std::size_t>(test.size(), 1));
  e.mae /= n;
  e.rmse = std::sqrt(e.rmse / n);
  return e;
}

struct SeedRow {
  const char* robot;
  const char* action;
  int train_episodes;  // ¾ n_e
  double mean_s, mae_s;
  const char* sim_time;  // t̄ · ¾ n_e, h:mm
};
// Table 4.3 (p. 52): the simulated PIONEER's goToPose, the real Sparrow's goToPosition
const SeedRow kSeedGoToPose{"PIONEER I (simulated)", "goToPose", 750, 6.2, 0.22, "1:18"};
const SeedRow kSeedGoToPosition{"ULM Sparrow (real)", "goToPosition", 517, 4.6, 0.33, "0:40"};
const SeedRow kSeedDribbleBall{"PIONEER I (simulated)", "dribbleBall", 750, 7.4, 0.29, "1:32"};

std::string hmm(double seconds) {
  const int minutes = static_cast<int>(std::lround(seconds / 60));
  char buf[32];
  std::snprintf(buf, sizeof buf, "%d:%02d", minutes / 60, minutes % 60);
  return buf;
}

std::string fixed(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

// The options a unit's result depends on (not --jobs, not the output, not
// the shard): what a run's fingerprint and a merge's set-up are made of.
json options_json(const Ch4Options& o) {
  return {{"seed", o.seed},
          {"episodes", o.episodes},
          {"go_to_pose_episodes", o.go_to_pose_episodes},
          {"other_episodes", o.other_episodes},
          {"approach_ball_episodes", o.approach_ball_episodes},
          {"approach_ball_min_examples", o.approach_ball_min_examples},
          {"dribble_gather_factor", o.dribble_gather_factor},
          {"collision_runs", o.collision_runs},
          {"collision_model_runs", o.collision_model_runs},
          {"repeat_pairs", o.repeat_pairs},
          {"curve_seeds", o.curve_seeds},
          {"curve_episodes", o.curve_episodes},
          {"plots", o.plots}};
}

Ch4Options options_of(const json& j) {
  Ch4Options o;
  o.seed = j.at("seed");
  o.episodes = j.at("episodes");
  o.go_to_pose_episodes = j.at("go_to_pose_episodes");
  o.other_episodes = j.at("other_episodes");
  o.approach_ball_episodes = j.at("approach_ball_episodes");
  o.approach_ball_min_examples = j.at("approach_ball_min_examples").get<std::vector<int>>();
  o.dribble_gather_factor = j.at("dribble_gather_factor");
  o.collision_runs = j.at("collision_runs");
  o.collision_model_runs = j.value("collision_model_runs", o.collision_runs);
  o.repeat_pairs = j.at("repeat_pairs");
  o.curve_seeds = j.at("curve_seeds");
  o.curve_episodes = j.at("curve_episodes").get<std::vector<int>>();
  o.plots = j.at("plots");
  return o;
}

class Chapter4 {
 public:
  explicit Chapter4(const Ch4Options& o) : o_(o) {}

  /// `store`: finished units (a merge's, from the shards); `runs`: the shards' run.json.
  Chapter4(const Ch4Options& o, std::map<std::string, json> store, json runs)
      : o_(o), store_(std::move(store)), merged_runs_(std::move(runs)), merging_(true) {}

  Result<std::string> run() {
    std::error_code ec;
    fs::create_directories(fs::path(o_.out_dir) / "models", ec);
    if (ec) return Error{"cannot create the output directory: " + ec.message(), o_.out_dir};
    if (o_.shard_count < 1 || o_.shard_index < 1 || o_.shard_index > o_.shard_count)
      return Error{"a shard " + std::to_string(o_.shard_index) + "/" + std::to_string(o_.shard_count) +
                   " does not exist: shard i/n needs 1 <= i <= n"};
    const auto started = std::chrono::steady_clock::now();
    if (!merging_)
      if (auto ok = open_store(); !ok) return ok.error();
    int computed = 0, resumed = 0;
    for (const auto& [key, work] : units()) {
      if (store_.contains(key)) {
        resumed += !merging_;
        continue;
      }
      if (merging_) return Error{"the shards hold no unit '" + key + "': a shard's units.jsonl is incomplete"};
      if (shard() && detail::owner_of(key, o_.shard_count) != o_.shard_index) continue;
      unit_ = {{"key", key}, {"sections", json::object()}, {"row", nullptr}, {"plots", json::array()},
               {"files", json::array()}};
      summary_.clear();
      if (auto ok = work(); !ok) return ok.error();
      if (auto ok = keep(unit_); !ok) return ok.error();
      ++computed;
    }
    const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    char host[256] = "unknown";
    ::gethostname(host, sizeof host - 1);
    const json run = {{"wall_s", wall_s}, {"host", host}, {"jobs", o_.jobs}, {"seed", o_.seed}};
    if (shard()) {
      const json manifest = {{"format", "midsize-ch4-shard"}, {"complete", true}, {"fingerprint", fingerprint_},
                             {"shard", o_.shard_index}, {"of", o_.shard_count}, {"options", options_json(o_)},
                             {"run", run}};
      if (auto ok = save_file("shard.json", manifest.dump(1) + "\n"); !ok) return ok.error();
      return "shard " + std::to_string(o_.shard_index) + "/" + std::to_string(o_.shard_count) + ": " +
             std::to_string(computed) + " units computed, " + std::to_string(resumed) + " resumed, in " +
             fixed(wall_s, 1) + " s; join the shards with `midsize-learn merge`\n";
    }
    // the results, from the units in their order: pictures, tables, the summary
    json rows = json::array();
    std::string summary;
    for (const auto& [key, work] : units()) {
      const json& u = store_.at(key);
      if (o_.plots)
        for (const json& p : u["plots"])
          if (auto ok = detail::plot(o_.out_dir, p[0].get<std::string>(), p[1].get<std::string>()); !ok) return ok.error();
      if (!u["row"].is_null()) rows.push_back(u["row"]);
    }
    for (const char* section : {"row", "fig_4_3", "fig_4_6", "table_4_4"})
      for (const auto& [key, work] : units())
        summary += store_.at(key)["sections"].value(section, "");
    if (auto ok = save_file("table_4_3.json", json{{"rows", rows}}.dump(1) + "\n"); !ok) return ok.error();
    const json run_file = merging_ ? json{{"merged", merged_runs_}, {"merge", run}} : run;
    if (auto ok = save_file("run.json", run_file.dump(1) + "\n"); !ok) return ok.error();
    summary += "\nwrote " + o_.out_dir + "/ in " + fixed(wall_s, 1) + " s" +
               (resumed ? " (" + std::to_string(resumed) + " units resumed)" : std::string()) + "\n";
    return summary;
  }

 private:
  // runs work(0 … n−1) on the jobs' threads; each index writes only its own results
  template <typename Work>
  void parallel(std::size_t n, Work work) {
    std::atomic<std::size_t> next{0};
    auto worker = [&] {
      for (std::size_t k; (k = next.fetch_add(1)) < n;) work(k);
    };
    std::vector<std::thread> threads;
    for (int j = 1; j < std::min<int>(o_.jobs, static_cast<int>(n)); ++j) threads.emplace_back(worker);
    worker();
    for (std::thread& t : threads) t.join();
  }

  void say(const std::string& line) {
    if (o_.progress) o_.progress(line);
  }

  // a gathering's progress: a line at every tenth of its episodes, with the rate and the time left
  std::function<void(int, int)> gathering_progress() {
    if (o_.count) {
      return [this](int done, int total) {
        o_.count(static_cast<std::uint64_t>(done), static_cast<std::uint64_t>(total));
      };
    }
    if (!o_.progress) return {};
    const auto started = std::chrono::steady_clock::now();
    auto next_tenth = std::make_shared<int>(1);
    return [this, started, next_tenth](int done, int total) {
      if (done * 10 < *next_tenth * total && done < total) return;
      *next_tenth = done * 10 / std::max(total, 1) + 1;
      const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
      say("  " + std::to_string(done) + " / " + std::to_string(total) + " episodes, " +
          fixed(done / std::max(wall_s, 1e-9), 0) + " a second, ETA " +
          fixed(wall_s / std::max(done, 1) * (total - done), 0) + " s");
    };
  }

  bool shard() const { return o_.shard_count > 1; }

  // The chapter's units, in the order their results are assembled; each
  // writes its files and fills unit_ (its summary sections, its Table 4.3
  // row, its pictures to draw).
  std::vector<std::pair<std::string, std::function<Result<bool>()>>> units() {
    std::vector<std::pair<std::string, std::function<Result<bool>()>>> out;
    for (auto [action, robot] : {std::pair{Action::kGoToPose, "agilo"}, std::pair{Action::kGoToPosition, "sparrow"},
                                 std::pair{Action::kDribbleBall, "agilo"}, std::pair{Action::kApproachBall, "agilo"},
                                 std::pair{Action::kApproachBall, "sparrow"}}) {
      out.emplace_back(std::string("row/") + robot + "/" + name(action), [this, action, robot]() -> Result<bool> {
        auto row = table_row(action, robot);
        if (!row) return row.error();
        unit_["row"] = std::move(*row);
        unit_["sections"]["row"] = std::exchange(summary_, {});
        if (action != Action::kGoToPose) return true;
        // Fig. 4.3 learns from the goToPose row's episodes: the same unit
        if (auto ok = feature_spaces(); !ok) return ok.error();
        unit_["sections"]["fig_4_3"] = std::exchange(summary_, {});
        return true;
      });
    }
    out.emplace_back("fig_4_6", [this]() -> Result<bool> {
      if (auto ok = learning_curves(); !ok) return ok.error();
      unit_["sections"]["fig_4_6"] = std::exchange(summary_, {});
      return true;
    });
    out.emplace_back("table_4_4", [this]() -> Result<bool> {
      if (auto ok = collision(); !ok) return ok.error();
      unit_["sections"]["table_4_4"] = std::exchange(summary_, {});
      return true;
    });
    return out;
  }

  // out_dir/units.jsonl: a header naming the run, then one finished unit a
  // line (its files written before it). Killed, a run resumes from the whole
  // lines whose files are all there; a file of another set-up or build is
  // started afresh.
  Result<bool> open_store() {
    const fs::path path = fs::path(o_.out_dir) / "units.jsonl";
    fingerprint_ = detail::run_fingerprint(options_json(o_).dump(), "");
    const json header = {{"format", "midsize-ch4-units"}, {"fingerprint", fingerprint_},
                         {"shard", o_.shard_index}, {"of", o_.shard_count}};
    auto opened = store_file_.open(path, header, [this](const json& u) {
      for (const json& f : u["files"])
        if (!fs::exists(fs::path(o_.out_dir) / f.get<std::string>())) return false;  // computed again
      return true;
    });
    if (!opened) return opened.error();
    if (opened->other_run) say("ch4: " + path.string() + " holds the units of another set-up or build: starting afresh");
    for (json& u : opened->lines) {
      const std::string key = u["key"];  // (before u is moved: json's assignment takes its value first)
      store_[key] = std::move(u);
    }
    return true;
  }

  Result<bool> keep(const json& unit) {
    if (auto ok = store_file_.append(unit); !ok) return ok.error();
    store_[unit["key"].get<std::string>()] = unit;
    return true;
  }

  // a file of the chapter's results, outside any unit
  Result<bool> save_file(const std::string& name, const std::string& text) {
    return models::write_text_file((fs::path(o_.out_dir) / name).string(), text);
  }

  // a file of the unit being computed
  Result<bool> save(const std::string& name, const std::string& text) {
    unit_["files"].push_back(name);
    return save_file(name, text);
  }

  // a picture of the unit, drawn when the results are assembled (after every unit's files)
  Result<bool> plot(const std::string& name, const std::string& script) {
    unit_["plots"].push_back(json::array({name, script}));
    return true;
  }

  Result<Gathered> gather_set(Action action, int episodes, std::uint64_t set, bool ball = false,
                              const std::string& robot = {}) {
    GatherOptions g;
    g.action = action;
    g.robot = robot;
    g.episodes = episodes;
    g.jobs = o_.jobs;
    g.progress = gathering_progress();
    g.seed = detail::chain_seed(o_.seed, set);  // one master seed, a stream per set
    g.ball_at_goal = ball;
    if (ball) g.ball_gap_m = g.position_tolerance_m;
    return gather(g);
  }

  // The floor under any model's error: `repeat_pairs` starts (robot at
  // rest), each run twice under other command and sensor noise. For any
  // prediction f of a start, |t1 − t2| ≤ |t1 − f| + |f − t2|, so no model's
  // MAE on such starts is below mean |t1 − t2| / 2.
  Result<json> repeatability(Action action, const std::string& robot, std::uint64_t set) {
    GatherOptions g;
    g.action = action;
    g.robot = robot;
    g.episodes = o_.repeat_pairs * (action == Action::kDribbleBall ? std::max(1, o_.dribble_gather_factor) : 1);
    g.chain_length = 1;  // every episode from a drawn start
    g.jobs = o_.jobs;
    g.seed = detail::chain_seed(o_.seed, set + 200);
    auto first = gather(g);
    if (!first) return first.error();
    g.noise_seed = 1;
    auto second = gather(g);
    if (!second) return second.error();
    std::vector<double> gaps;
    for (std::size_t i = 0; i < first->episodes.size() && i < second->episodes.size(); ++i) {
      const Episode &a = first->episodes[i], &b = second->episodes[i];
      if (a.reached && b.reached) gaps.push_back(std::abs(a.duration_s - b.duration_s));
    }
    double mean = 0;
    for (double x : gaps) mean += x;
    mean = gaps.empty() ? 0 : mean / static_cast<double>(gaps.size());
    std::sort(gaps.begin(), gaps.end());
    const double median = gaps.empty() ? 0 : gaps[gaps.size() / 2];
    summary_ += "  floor          one start run twice under other noise: durations differ by " + fixed(mean, 3) +
                " s on average (median " + fixed(median, 3) + " s, " + std::to_string(gaps.size()) +
                " pairs): no model's MAE there is below " + fixed(mean / 2, 3) + " s\n";
    return json{{"pairs", gaps.size()},
                {"mean_abs_difference_s", mean},
                {"median_abs_difference_s", median},
                {"mae_floor_s", mean / 2}};
  }

  // WEKA's M5P defaults but -M: approachBall (no seed row) chooses it with
  // n_i — its times are noisy (a start run twice differs by 0.4–0.6 s, the
  // floor) and leaves of a few examples fit that noise
  static models::ModelTreeOptions tree_options(int min_examples) {
    models::ModelTreeOptions options;
    options.min_examples = min_examples;
    return options;
  }

  // the robot type a row's model is for: the action's own, or approachBall's robot
  static std::string robot_for_row(Action action, const std::string& robot) {
    const std::string own = robot_of(action);
    return own.empty() ? robot : own;
  }

  Result<json> table_row(Action action, const std::string& robot) {
    const std::string stem = robot + "_" + name(action);
    const int factor = action == Action::kDribbleBall ? std::max(1, o_.dribble_gather_factor) : 1;
    const int n_e = factor * (o_.episodes > 0                     ? o_.episodes
                              : action == Action::kGoToPose     ? o_.go_to_pose_episodes
                              : action == Action::kApproachBall ? o_.approach_ball_episodes
                                                                : o_.other_episodes);
    say("Table 4.3: gathering " + std::to_string(n_e) + " " + stem + " episodes");
    const std::uint64_t set = action == Action::kGoToPose       ? 1
                              : action == Action::kGoToPosition ? 2
                              : action == Action::kDribbleBall  ? 5
                              : robot == "agilo"                ? 3
                                                                : 4;
    auto gathered = gather_set(action, n_e, set, false, robot);
    if (!gathered) return gathered.error();
    if (auto ok = save("episodes_" + stem + ".csv", episodes_csv(gathered->episodes)); !ok)
      return ok.error();
    const Split s = split(gathered->episodes, detail::chain_seed(o_.seed, set + 100));
    const models::Dataset validation = examples(s.validation, action, 1);
    // n_i chosen on the first quarter without peeking at the last (§4.3)
    say("Table 4.3: " + stem + ": choosing n_i");
    // approachBall chooses WEKA's -M on the same quarter, with n_i (tree_options)
    const std::vector<int> leaf_sizes = action == Action::kApproachBall ? o_.approach_ball_min_examples : std::vector<int>{4};
    std::string sweep_csv = "n_i,train_examples,validation_mae_s" + std::string(leaf_sizes.size() > 1 ? ",min_examples" : "") + "\n";
    int best_ni = 1, best_leaf = 4;
    double best_mae = 1e300;
    json sweep = json::array();
    // the sweep's trainings are independent: they share the jobs
    const std::size_t cells = kExamplesPerEpisode.size() * leaf_sizes.size();
    std::vector<double> sweep_mae(cells);
    std::vector<std::size_t> sweep_examples(cells);
    parallel(cells, [&](std::size_t c) {
      const models::Dataset train = examples(s.train, action, kExamplesPerEpisode[c / leaf_sizes.size()]);
      sweep_examples[c] = train.size();
      sweep_mae[c] = models::ModelTree::train(train, tree_options(leaf_sizes[c % leaf_sizes.size()])).mae(validation);
    });
    for (std::size_t c = 0; c < cells; ++c) {
      const int ni = kExamplesPerEpisode[c / leaf_sizes.size()], leaf = leaf_sizes[c % leaf_sizes.size()];
      const double mae = sweep_mae[c];
      sweep_csv += ni_name(ni) + "," + std::to_string(sweep_examples[c]) + "," + fixed(mae, 4) +
                   (leaf_sizes.size() > 1 ? "," + std::to_string(leaf) : std::string()) + "\n";
      sweep.push_back({{"n_i", ni_name(ni)}, {"train_examples", sweep_examples[c]}, {"validation_mae_s", mae}});
      if (leaf_sizes.size() > 1) sweep.back()["min_examples"] = leaf;
      if (mae < best_mae - 1e-12) {
        best_mae = mae;
        best_ni = ni;
        best_leaf = leaf;
      }
    }
    if (auto ok = save("ni_sweep_" + stem + ".csv", sweep_csv); !ok) return ok.error();
    const std::vector<Episode> three_quarters = joined(s.train, s.validation);
    const models::Dataset train = examples(three_quarters, action, best_ni);
    const models::Dataset test = examples(s.test, action, 1);
    const models::ModelTree tree = models::ModelTree::train(train, tree_options(best_leaf));
    if (action == Action::kGoToPose) goto_pose_tree_ = tree;
    const Errors ours = errors_of(test, [&](std::size_t i) { return tree.predict(test.row(i)); });
    // the model shipped to the bots is trained on all n_e episodes (the seed's step 3)
    models::ModelTree final_tree =
        models::ModelTree::train(examples(gathered->episodes, action, best_ni), tree_options(best_leaf));
    final_tree.set_about({{"robot", robot_for_row(action, robot)}, {"action", name(action)}});  // the bots check it
    if (auto ok = save("models/" + stem + ".json", final_tree.to_json()); !ok) return ok.error();
    // baselines on the same test episodes
    sim::LoadResult lab = sim::load_match_file(detail::lab_file({}, robot));
    if (!lab) return lab.error();
    agents::MotionLimits limits = detail::limits_of(lab->type_of(sim::RobotId{0}), lab->ball.radius_m);
    if (action != Action::kApproachBall) limits.reach_m = 0;  // to a point, not to a ball
    const double ball_decel = lab->ball.rolling_resistance * 9.81;
    auto analytic_time = [&](const Episode& e) {
      const Sample& st = e.samples.front();
      const agents::RobotMotion m{st.x_m, st.y_m, st.theta_rad, st.vx_mps, st.vy_mps};
      if (action != Action::kApproachBall) return agents::time_to_point(limits, m, e.goal.x_m, e.goal.y_m);
      return agents::time_to_ball(limits, m, {st.ball_x_m, st.ball_y_m, st.ball_vx_mps, st.ball_vy_mps, ball_decel});
    };
    std::vector<const Episode*> tested;
    for (const Episode& e : s.test)
      if (e.reached && !e.samples.empty()) tested.push_back(&e);
    const Errors naive = errors_of(test, [&](std::size_t i) { return test.at(i, 1) / limits.max_speed_mps; });
    std::vector<double> analytic_s(tested.size());
    for (std::size_t i = 0; i < tested.size(); ++i) analytic_s[i] = analytic_time(*tested[i]);
    const Errors analytic = errors_of(test, [&](std::size_t i) { return analytic_s[i]; });
    std::vector<std::size_t> all_rows(train.size());
    for (std::size_t i = 0; i < all_rows.size(); ++i) all_rows[i] = i;
    std::vector<int> all_features(train.dimensions());
    for (std::size_t j = 0; j < all_features.size(); ++j) all_features[j] = static_cast<int>(j);
    const models::LinearModel linear = models::fit_linear(train, all_rows, all_features);
    const Errors regression = errors_of(test, [&](std::size_t i) { return linear.predict(test.row(i)); });
    models::ModelTreeOptions constant;
    constant.constant_leaves = true;
    const models::ModelTree regression_tree = models::ModelTree::train(train, constant);
    const Errors rtree = errors_of(test, [&](std::size_t i) { return regression_tree.predict(test.row(i)); });
    // predictions of the test episodes
    std::string predictions = "episode,measured_s,model_tree_s,analytic_s,distance_over_top_speed_s\n";
    for (std::size_t i = 0; i < test.size(); ++i) {
      predictions += std::to_string(tested[i]->chain * 1000 + tested[i]->index) + "," +
                     fixed(test.y[i], 3) + "," + fixed(tree.predict(test.row(i)), 3) + "," +
                     fixed(analytic_s[i], 3) + "," + fixed(test.at(i, 1) / limits.max_speed_mps, 3) + "\n";
    }
    if (auto ok = save("predictions_" + stem + ".csv", predictions); !ok) return ok.error();
    const double t_bar = mean_duration(gathered->episodes);
    const int train_episodes = static_cast<int>(three_quarters.size());
    // the seed's t̄ · ¾ n_e: the sim time of the training episodes that were used
    const int reached_train = reached_in(three_quarters);
    const SeedRow* seed = action == Action::kGoToPose       ? &kSeedGoToPose
                          : action == Action::kGoToPosition ? &kSeedGoToPosition
                          : action == Action::kDribbleBall  ? &kSeedDribbleBall
                                                            : nullptr;  // the seed has no approachBall row
    json seed_json = seed ? json{{"robot", seed->robot}, {"train_episodes", seed->train_episodes},
                                 {"mean_duration_s", seed->mean_s}, {"gather_h_mm", seed->sim_time}, {"mae_s", seed->mae_s}}
                          : json{{"note", "not in the seed's Table 4.3; the analytic model is today's time model"}};
    json row = {{"robot", robot},
                {"action", name(action)},
                {"n_e", gathered->episodes.size()},
                {"train_episodes", train_episodes},
                {"dropped_episodes", gathered->dropped},
                {"ball_lost_episodes", gathered->ball_lost},
                {"train_episodes_reached", reached_train},
                {"mean_duration_s", t_bar},
                {"gather_sim_s", t_bar * reached_train},
                {"chosen_n_i", ni_name(best_ni)},
                {"min_examples", best_leaf},
                {"train_examples", train.size()},
                {"test_episodes", test.size()},
                {"mae_s", ours.mae},
                {"rmse_s", ours.rmse},
                {"relative_mae", ours.mae / t_bar},
                {"leaves", tree.leaves()},
                {"n_i_sweep", sweep},
                {"baselines",
                 {{"distance_over_top_speed", {{"mae_s", naive.mae}, {"rmse_s", naive.rmse}}},
                  {"analytic", {{"mae_s", analytic.mae}, {"rmse_s", analytic.rmse}}},
                  {"linear_regression", {{"mae_s", regression.mae}, {"rmse_s", regression.rmse}}},
                  {"regression_tree", {{"mae_s", rtree.mae}, {"rmse_s", rtree.rmse}, {"leaves", regression_tree.leaves()}}}}},
                {"seed", seed_json}};
    const SeedRow none{"-", "-", 0, 0, 0, "-"};
    const SeedRow& shown = seed ? *seed : none;
    summary_ += "Table 4.3 " + robot + " " + name(action) + (seed ? "" : " (no seed row: figures '-')") + "\n";
    summary_ += "  3/4 n_e        seed " + std::to_string(shown.train_episodes) + "    ours " +
                std::to_string(train_episodes) + " (" + std::to_string(reached_train) +
                " reached; " + std::to_string(gathered->dropped) + " of " + std::to_string(gathered->episodes.size()) +
                " dropped: " + std::to_string(gathered->dropped - gathered->ball_lost) + " after 20 s, " +
                std::to_string(gathered->ball_lost) + " lost the ball)\n";
    summary_ += "  t mean         seed " + fixed(shown.mean_s, 1) + " s  ours " + fixed(t_bar, 2) + " s\n";
    summary_ += "  t * 3/4 n_e    seed " + std::string(shown.sim_time) + "   ours " +
                hmm(t_bar * reached_train) + " (h:mm of sim time)\n";
    summary_ += "  MAE            seed " + fixed(shown.mae_s, 2) + " s ours " + fixed(ours.mae, 3) +
                " s (" + fixed(100 * ours.mae / t_bar, 1) + " % of t; n_i " + ni_name(best_ni) +
                (leaf_sizes.size() > 1 ? ", -M " + std::to_string(best_leaf) : std::string()) + ", " +
                std::to_string(tree.leaves()) + " leaves)\n";
    summary_ += "  baselines      distance/top speed " + fixed(naive.mae, 3) + " s, analytic " +
                fixed(analytic.mae, 3) + " s, linear " + fixed(regression.mae, 3) +
                " s, regression tree " + fixed(rtree.mae, 3) + " s\n";
    if (o_.repeat_pairs > 0) {
      auto floor = repeatability(action, robot, set);
      if (!floor) return floor.error();
      row["repeatability"] = *floor;
    }
    if (o_.plots) {
      if (auto ok = plot("fig_4_5_" + stem, detail::ni_sweep_script("ni_sweep_" + stem + ".csv", stem)); !ok)
        return ok.error();
      if (auto ok = plot("predicted_vs_measured_" + stem, detail::scatter_script("predictions_" + stem + ".csv", stem)); !ok)
        return ok.error();
    }
    if (action == Action::kGoToPose) {
      goto_pose_split_ = s;
      goto_pose_ni_ = best_ni;
      if (auto ok = figure_4_7(); !ok) return ok.error();
    }
    return row;
  }

  // Fig. 4.7: predicted time against angle_at at dist 1.5 m, angle_to 0, v 0
  Result<bool> figure_4_7() {
    std::string csv = "angle_at_deg,predicted_s,rule\n";
    for (int deg = -180; deg <= 180; ++deg) {
      const double at = deg * std::numbers::pi / 180;
      const std::vector<double> x = {0.0, 1.5, 0.0, at, 0.0, std::abs(at)};
      csv += std::to_string(deg) + "," + fixed(goto_pose_tree_.predict(x), 4) + "," +
             std::to_string(goto_pose_tree_.rule_for(x) + 1) + "\n";
    }
    if (auto ok = save("fig_4_7.csv", csv); !ok) return ok.error();
    const std::vector<double> ahead = {0.0, 1.5, 0.0, 0.0, 0.0, 0.0};
    const std::vector<double> behind = {0.0, 1.5, 0.0, std::numbers::pi, 0.0, std::numbers::pi};
    std::size_t segments = 1;
    for (int deg = -179; deg <= 180; ++deg) {
      const double a0 = (deg - 1) * std::numbers::pi / 180, a1 = deg * std::numbers::pi / 180;
      segments += goto_pose_tree_.rule_for(std::vector<double>{0, 1.5, 0, a0, 0, std::abs(a0)}) !=
                  goto_pose_tree_.rule_for(std::vector<double>{0, 1.5, 0, a1, 0, std::abs(a1)});
    }
    const std::size_t r = goto_pose_tree_.rule_for(ahead);
    std::string rule_text = goto_pose_tree_.to_rules_string();
    std::string the_rule;
    {
      std::size_t line = 0, start = 0;
      for (std::size_t k = 0; k < rule_text.size(); ++k)
        if (rule_text[k] == '\n') {
          if (line++ == r) the_rule = rule_text.substr(start, k - start);
          start = k + 1;
        }
    }
    if (auto ok = save("fig_4_7_rule.txt", the_rule + "\n"); !ok) return ok.error();
    summary_ += "Fig. 4.7 (dist 1.5 m, angle_to 0, v 0): at 0 deg seed 2.5 s ours " +
                fixed(goto_pose_tree_.predict(ahead), 2) + " s; at 180 deg seed 4.1 s ours " +
                fixed(goto_pose_tree_.predict(behind), 2) + " s; segments seed 5 ours " +
                std::to_string(segments) + "\n  the rule at 0 deg: " + the_rule + "\n";
    if (o_.plots) {
      if (auto ok = plot("fig_4_7_cartesian", detail::angle_script("fig_4_7.csv", false)); !ok) return ok.error();
      if (auto ok = plot("fig_4_7_polar", detail::angle_script("fig_4_7.csv", true)); !ok) return ok.error();
    }
    return true;
  }

  // Fig. 4.3: the same goToPose episodes in three feature spaces
  Result<bool> feature_spaces() {
    say("Fig. 4.3: feature spaces");
    const std::vector<Episode> train_episodes = joined(goto_pose_split_.train, goto_pose_split_.validation);
    std::string csv = "space,dimensions,mae_s\n";
    json spaces = json::array();
    summary_ += "Fig. 4.3 feature spaces (goToPose, MAE; seed: error falls with the transformation)\n";
    for (const char* space : {"direct", "invariant", "seed4", "seed"}) {
      const models::Dataset train = examples(train_episodes, Action::kGoToPose, goto_pose_ni_, space);
      const models::Dataset test = examples(goto_pose_split_.test, Action::kGoToPose, 1, space);
      const double mae = models::ModelTree::train(train).mae(test);
      csv += std::string(space) + "," + std::to_string(train.dimensions()) + "," + fixed(mae, 4) + "\n";
      summary_ += "  " + std::string(space) + " (" + std::to_string(train.dimensions()) + "-D): " + fixed(mae, 3) + " s\n";
    }
    if (auto ok = save("fig_4_3.csv", csv); !ok) return ok.error();
    if (o_.plots)
      if (auto ok = plot("fig_4_3", detail::bars_script("fig_4_3.csv")); !ok) return ok.error();
    return true;
  }

  // Fig. 4.6 a/b: MAE over n_e and n_i, mean of several seeds on a fixed test set each
  Result<bool> learning_curves() {
    const int largest = *std::max_element(o_.curve_episodes.begin(), o_.curve_episodes.end());
    std::vector<std::vector<std::vector<double>>> mae(
        o_.curve_episodes.size(), std::vector<std::vector<double>>(kExamplesPerEpisode.size()));
    for (int seed = 0; seed < o_.curve_seeds; ++seed) {
      say("Fig. 4.6: learning curves, seed " + std::to_string(seed + 1) + " of " + std::to_string(o_.curve_seeds));
      auto pool = gather_set(Action::kGoToPose, largest, 10 + static_cast<std::uint64_t>(seed));
      if (!pool) return pool.error();
      auto held = gather_set(Action::kGoToPose, 500, 20 + static_cast<std::uint64_t>(seed));
      if (!held) return held.error();
      const models::Dataset test = examples(held->episodes, Action::kGoToPose, 1);
      const std::size_t cells = o_.curve_episodes.size() * kExamplesPerEpisode.size();
      std::vector<double> cell_mae(cells);
      parallel(cells, [&](std::size_t cell) {
        const std::size_t e = cell / kExamplesPerEpisode.size(), k = cell % kExamplesPerEpisode.size();
        const std::vector<Episode> first(pool->episodes.begin(), pool->episodes.begin() + o_.curve_episodes[e]);
        cell_mae[cell] = models::ModelTree::train(examples(first, Action::kGoToPose, kExamplesPerEpisode[k])).mae(test);
      });
      for (std::size_t cell = 0; cell < cells; ++cell)
        mae[cell / kExamplesPerEpisode.size()][cell % kExamplesPerEpisode.size()].push_back(cell_mae[cell]);
    }
    std::string csv = "n_e";
    for (int ni : kExamplesPerEpisode) csv += ",ni_" + ni_name(ni);
    csv += "\n";
    for (std::size_t e = 0; e < o_.curve_episodes.size(); ++e) {
      csv += std::to_string(o_.curve_episodes[e]);
      for (std::size_t k = 0; k < kExamplesPerEpisode.size(); ++k) {
        double sum = 0;
        for (double v : mae[e][k]) sum += v;
        csv += "," + fixed(sum / static_cast<double>(mae[e][k].size()), 4);
      }
      csv += "\n";
    }
    if (auto ok = save("fig_4_6.csv", csv); !ok) return ok.error();
    summary_ += "Fig. 4.6 learning curves: fig_4_6.csv (mean MAE of " + std::to_string(o_.curve_seeds) +
                " seeds per n_e and n_i)\n";
    if (o_.plots) {
      if (auto ok = plot("fig_4_6a", detail::curve_script("fig_4_6.csv", false)); !ok) return ok.error();
      if (auto ok = plot("fig_4_6b", detail::curve_script("fig_4_6.csv", true)); !ok) return ok.error();
    }
    return true;
  }

  /// A collision tree learned on `runs` runs of set `train_set` and judged
  /// on as many of `test_set`: the cost of a missed Fail chosen on a
  /// validation quarter of the training runs, the smallest of {1, 2, 3, 5, 10}
  /// that misses at most 1 % there.
  struct CollisionTree {
    models::DecisionTree tree;
    double cost = 10;
    json sweep = json::array();
    std::size_t train_runs = 0, test_runs = 0;
    std::array<std::array<std::size_t, 2>, 2> confusion{};  // [actual][predicted]; class 0 = Fail
  };
  Result<CollisionTree> learn_collision(int runs, std::uint64_t train_set, std::uint64_t test_set) {
    auto train_runs = gather_set(Action::kGoToPose, runs, train_set, true);
    if (!train_runs) return train_runs.error();
    auto test_runs = gather_set(Action::kGoToPose, runs, test_set, true);
    if (!test_runs) return test_runs.error();
    const models::Dataset all_train = collision_examples(train_runs->episodes);
    const models::Dataset test = collision_examples(test_runs->episodes);
    std::vector<std::size_t> fit_rows, validation_rows;
    for (std::size_t i = 0; i < all_train.size(); ++i) (i % 4 == 3 ? validation_rows : fit_rows).push_back(i);
    const models::Dataset fit = all_train.subset(fit_rows), validation = all_train.subset(validation_rows);
    CollisionTree out;
    bool chosen = false;
    for (double cost : {1.0, 2.0, 3.0, 5.0, 10.0}) {
      models::DecisionTreeOptions options;
      options.costs = {{0, cost}, {1, 0}};  // [actual][predicted]; class 0 = Fail
      const auto c = models::DecisionTree::train(fit, options).confusion(validation);
      const double missed = static_cast<double>(c[0][1]) / static_cast<double>(validation.size());
      out.sweep.push_back({{"missed_fail_cost", cost}, {"validation_predicted_success_observed_fail", missed}});
      if (missed <= 0.01 && !chosen) {
        out.cost = cost;
        chosen = true;
      }
    }
    models::DecisionTreeOptions options;
    options.costs = {{0, out.cost}, {1, 0}};
    out.tree = models::DecisionTree::train(all_train, options);
    const auto c = out.tree.confusion(test);
    for (int a = 0; a < 2; ++a)
      for (int b = 0; b < 2; ++b) out.confusion[a][b] = c[a][b];
    out.train_runs = all_train.size();
    out.test_runs = test.size();
    return out;
  }

  static json confusion_json(const CollisionTree& t) {
    const auto& c = t.confusion;
    const double n = static_cast<double>(t.test_runs);
    return {{"counts", {{"predicted_fail_observed_fail", c[0][0]}, {"predicted_fail_observed_success", c[1][0]},
                        {"predicted_success_observed_fail", c[0][1]}, {"predicted_success_observed_success", c[1][1]}}},
            {"shares", {{"predicted_fail_observed_fail", c[0][0] / n}, {"predicted_fail_observed_success", c[1][0] / n},
                        {"predicted_success_observed_fail", c[0][1] / n},
                        {"predicted_success_observed_success", c[1][1] / n}}}};
  }

  // Table 4.4 / Fig. 4.8: will the ball-unaware goToPose bump the ball at its goal?
  Result<bool> collision() {
    say("Table 4.4: collision runs");
    auto learned = learn_collision(o_.collision_runs, 30, 31);
    if (!learned) return learned.error();
    const models::DecisionTree& tree = learned->tree;
    const double chosen = learned->cost;
    const json& sweep = learned->sweep;
    const auto& c = learned->confusion;
    // the shipped model (Chapter 6 asserts subgoals with it): the same
    // protocol on more runs where asked — 1000 cannot draw the ragged
    // boundary of fast arrivals (docs/learning.md)
    std::optional<CollisionTree> shipped;
    if (o_.collision_model_runs > o_.collision_runs) {
      say("Table 4.4: collision runs for the shipped model");
      auto more = learn_collision(o_.collision_model_runs, 32, 33);
      if (!more) return more.error();
      shipped = std::move(*more);
    }
    if (auto ok = save("models/agilo_goToPose_collision.json", (shipped ? shipped->tree : tree).to_json()); !ok)
      return ok.error();
    const double n = static_cast<double>(learned->test_runs);
    const double observed_fail = static_cast<double>(c[0][0] + c[0][1]) / n;
    const double accuracy = static_cast<double>(c[0][0] + c[1][1]) / n;
    const json confusion = confusion_json(*learned);
    json table = {{"cost_matrix", {{"rows_actual_columns_predicted", {"Fail", "Success"}},
                                   {"costs", {{0.0, chosen}, {1.0, 0.0}}}}},
                  {"cost_sweep", sweep},
                  {"train_runs", learned->train_runs},
                  {"leaves", tree.leaves()},
                  {"test",
                   {{"runs", learned->test_runs},
                    {"accuracy", accuracy},
                    {"predicted_success_observed_fail", c[0][1] / n},
                    {"observed_fail_share", observed_fail},
                    {"majority_baseline", std::max(observed_fail, 1 - observed_fail)},
                    {"confusion", confusion}}},
                  {"seed", {{"accuracy", 0.89}, {"predicted_success_observed_fail", 0.01}, {"observed_fail_share", 0.52},
                            {"predicted_fail_observed_fail", 0.51}, {"predicted_fail_observed_success", 0.10},
                            {"predicted_success_observed_success", 0.38}}}};
    if (shipped) {
      const auto& k = shipped->confusion;
      const double m = static_cast<double>(shipped->test_runs);
      table["shipped_model"] = {{"train_runs", shipped->train_runs},
                                {"missed_fail_cost", shipped->cost},
                                {"cost_sweep", shipped->sweep},
                                {"leaves", shipped->tree.leaves()},
                                {"test",
                                 {{"runs", shipped->test_runs},
                                  {"accuracy", static_cast<double>(k[0][0] + k[1][1]) / m},
                                  {"predicted_success_observed_fail", k[0][1] / m},
                                  {"observed_fail_share", static_cast<double>(k[0][0] + k[0][1]) / m},
                                  {"confusion", confusion_json(*shipped)}}}};
    }
    if (auto ok = save("table_4_4.json", table.dump(1) + "\n"); !ok) return ok.error();
    auto pct = [&](std::size_t k) { return fixed(100.0 * static_cast<double>(k) / n, 0) + " %"; };
    summary_ += "Table 4.4 collision prediction (" + std::to_string(learned->test_runs) + " test runs; missed-Fail cost " +
                fixed(chosen, 0) + "; seed beside ours)\n";
    summary_ += "                      observed Fail     observed Success\n";
    summary_ += "  predicted Fail      seed 51 % ours " + pct(c[0][0]) + "   seed 10 % ours " + pct(c[1][0]) + "\n";
    summary_ += "  predicted Success   seed  1 % ours " + pct(c[0][1]) + "   seed 38 % ours " + pct(c[1][1]) + "\n";
    summary_ += "  accuracy seed 89 % ours " + fixed(100 * accuracy, 1) + " %; observed Fail seed 52 % ours " +
                fixed(100 * observed_fail, 1) + " %; majority baseline " +
                fixed(100 * std::max(observed_fail, 1 - observed_fail), 1) + " %\n";
    if (shipped) {
      const auto& k = shipped->confusion;
      const double m = static_cast<double>(shipped->test_runs);
      summary_ += "  the shipped model (" + std::to_string(shipped->train_runs) + " training runs, missed-Fail cost " +
                  fixed(shipped->cost, 0) + "): accuracy " + fixed(100.0 * static_cast<double>(k[0][0] + k[1][1]) / m, 1) +
                  " %, predicted Success but Fail " + fixed(100.0 * static_cast<double>(k[0][1]) / m, 1) + " % of " +
                  std::to_string(shipped->test_runs) + " test runs\n";
    }
    // Fig. 4.8: the decision regions round a goal pose at the origin facing +x
    std::string regions = "x_m,y_m,predicted_fail\n";
    for (int ix = -30; ix <= 30; ++ix)
      for (int iy = -30; iy <= 30; ++iy) {
        const double x = ix * 0.1, y = iy * 0.1;
        Sample s;
        s.x_m = x;
        s.y_m = y;
        s.theta_rad = std::atan2(-y, -x);  // facing the goal, at rest
        const Goal g{0, 0, 0, 0};
        if (std::hypot(x, y) < 0.3) continue;
        regions += fixed(x, 1) + "," + fixed(y, 1) + "," +
                   std::to_string(tree.predict(features(Action::kGoToPose, s, g)) == 0 ? 1 : 0) + "\n";
      }
    if (auto ok = save("fig_4_8.csv", regions); !ok) return ok.error();
    if (o_.plots)
      if (auto ok = plot("fig_4_8", detail::regions_script("fig_4_8.csv")); !ok) return ok.error();
    return true;
  }

  Ch4Options o_;
  std::string summary_;  // the unit's summary section being written
  json unit_;            // the unit being computed
  std::map<std::string, json> store_;  // finished units by key (units.jsonl, or the shards')
  json merged_runs_;
  bool merging_ = false;
  detail::UnitStore store_file_;
  std::string fingerprint_;
  models::ModelTree goto_pose_tree_;
  Split goto_pose_split_;
  int goto_pose_ni_ = 1;
};

}  // namespace

Result<std::string> reproduce_ch4(const Ch4Options& options) { return Chapter4(options).run(); }

std::string shard_chapter(const std::string& dir) { return detail::chapter_of_shard(dir); }

Result<std::string> merge_ch4(const std::vector<std::string>& shard_dirs, const std::string& out_dir,
                              const std::function<void(const std::string&)>& progress) {
  std::vector<std::string> dirs;
  auto read = detail::read_shards(shard_dirs, "ch4", dirs);
  if (!read) return read.error();
  const std::vector<json>& manifests = *read;
  Ch4Options o = options_of(manifests.front()["options"]);
  o.out_dir = out_dir;
  o.progress = progress;
  if (detail::run_fingerprint(options_json(o).dump(), "") != manifests.front()["fingerprint"].get<std::string>())
    return Error{"the shards were run by another build of midsize-learn or with another config: merge with the same one"};
  std::error_code ec;
  fs::create_directories(fs::path(out_dir) / "models", ec);
  if (ec) return Error{"cannot create the output directory: " + ec.message(), out_dir};
  // every shard's own units, their files copied beside each other
  const int n = manifests.front()["of"];
  std::map<std::string, json> units;
  json runs = json::array();
  for (std::size_t k = 0; k < manifests.size(); ++k) {
    runs.push_back(manifests[k]["run"]);
    auto lines = detail::read_units(dirs[k]);
    if (!lines) return lines.error();
    for (const json& u : *lines) {
      if (detail::owner_of(u["key"].get<std::string>(), n) != static_cast<int>(k) + 1)
        continue;  // (a unit is taken from its own shard only)
      for (const json& f : u["files"]) {
        const std::string name = f.get<std::string>();
        fs::copy_file(fs::path(dirs[k]) / name, fs::path(out_dir) / name, fs::copy_options::overwrite_existing, ec);
        if (ec) return Error{"cannot copy " + name + ": " + ec.message(), dirs[k]};
      }
      units[u["key"].get<std::string>()] = u;
    }
  }
  return Chapter4(o, std::move(units), std::move(runs)).run();
}

}  // namespace midsize::experiments
