// midsize-learn: gather episodes of an action, learn and evaluate action
// models (M5′ model trees, C4.5 decision trees), show them, import data from
// elsewhere, and reproduce the dissertation's Chapters 4 and 7.
//   midsize-learn gather --action goToPose --episodes 1000 --out DIR
//   midsize-learn train --data DIR/examples.json --out model.json
//   midsize-learn eval --model model.json --data test.json
//   midsize-learn show --model model.json [--rules]
//   midsize-learn import --csv FILE | --arff FILE  --out data.json
//   midsize-learn reproduce ch4 [--out results/ch4]
//   midsize-learn reproduce ch7 [--out results/ch7]
#include <cstdio>
#include <mutex>
#include <optional>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "midsize/cli/cli.hpp"
#include "midsize/cli/progress.hpp"
#include "midsize/experiments/ch4.hpp"
#include "midsize/experiments/ch5.hpp"
#include "midsize/experiments/ch6.hpp"
#include "midsize/experiments/ch7.hpp"
#include "midsize/experiments/episodes.hpp"
#include "midsize/experiments/import.hpp"
#include "midsize/models/dataset.hpp"
#include "midsize/models/decision_tree.hpp"
#include "midsize/models/model_tree.hpp"

namespace {

using namespace midsize;

int fail(const Error& e) {
  std::fprintf(stderr, "midsize-learn: %s\n", e.message().c_str());
  return 1;
}

// a dataset file by its extension: .json, .arff or .csv
Result<models::Dataset> load_dataset(const std::string& path, const std::string& target) {
  auto text = models::read_text_file(path);
  if (!text) return text.error();
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext == ".arff") return models::dataset_from_arff(*text, target, path);
  if (ext == ".csv") return models::dataset_from_csv(*text, target, path);
  return models::dataset_from_json(*text, path);
}

bool is_decision_tree(const std::string& text) {
  return text.find("\"midsize-decision-tree\"") != std::string::npos;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"midsize-learn: action models learned from experience (docs/learning.md)"};
  midsize::cli::follow_convention(app, "midsize-learn");
  app.require_subcommand(1);
  std::uint64_t seed = 2007;
  int jobs = 1;
  std::string out;

  auto* gather = app.add_subcommand("gather", "run episodes of one action in-process");
  std::string action_name = "goToPose", drive = "true";
  int episodes = 1000, per_episode = 0;
  bool ball = false;
  double max_goal_speed = 1.0;
  std::string robot;
  gather->add_option("--action", action_name, "goToPose (AGILO), goToPosition (Sparrow) or approachBall");
  gather->add_option("--robot", robot, "approachBall: agilo or sparrow")->check(CLI::IsMember({"agilo", "sparrow"}));
  gather->add_option("--episodes", episodes, "episodes in all (chains of 20)")->check(CLI::PositiveNumber);
  gather->add_option("--seed", seed, "master seed");
  gather->add_option("--jobs", jobs, "threads (the results do not depend on it)")->check(CLI::PositiveNumber);
  gather->add_option("--drive", drive, "true: from the true state; belief: from the robot's belief")
      ->check(CLI::IsMember({"true", "belief"}));
  gather->add_option("--per-episode", per_episode, "examples per episode in the dataset (0 = all)");
  gather->add_option("--max-goal-speed", max_goal_speed, "goal speeds v_g uniform in [0, this] (m/s)");
  gather->add_flag("--ball-at-goal", ball, "the collision runs: a ball lies at the goal pose");
  double ball_gap = 0;
  gather->add_option("--ball-gap", ball_gap, "the collision runs: the ball this far beyond the handler (m; Chapter 4: 0.10)")
      ->check(CLI::Range(0.0, 1.0));
  gather->add_option("--out", out, "output directory")->required();

  auto* train = app.add_subcommand("train", "learn a model tree (numeric target) or decision tree (nominal)");
  std::string data, model_path, target;
  bool no_prune = false, no_smooth = false;
  double missed_fail_cost = 1;
  train->add_option("--data", data, "dataset: .json, .arff or .csv")->required();
  train->add_option("--target", target, "the target column of an ARFF or CSV (default: the last)");
  train->add_option("--out", out, "the model file (JSON)")->required();
  train->add_flag("--no-prune", no_prune, "keep the grown tree");
  train->add_flag("--no-smooth", no_smooth, "model trees: no smoothing");
  train->add_option("--missed-fail-cost", missed_fail_cost,
                    "decision trees: cost of predicting the second class for the first (re-weighting)");

  auto* eval = app.add_subcommand("eval", "a model's error on a dataset");
  eval->add_option("--model", model_path, "model file")->required();
  eval->add_option("--data", data, "dataset: .json, .arff or .csv")->required();
  eval->add_option("--target", target, "the target column of an ARFF or CSV");

  auto* show = app.add_subcommand("show", "print a model as WEKA prints it, or as rules");
  bool rules = false;
  show->add_option("--model", model_path, "model file")->required();
  show->add_flag("--rules", rules, "the rule list of App. C.3 (model trees)");

  auto* import = app.add_subcommand("import", "a dataset from a real robot's CSV or ARFF, as JSON");
  std::string csv_in, arff_in, log_in, log_robot;
  import->add_option("--log", log_in, "a match recording (.mslog): its approachBall episodes");
  import->add_option("--robot", log_robot, "--log: only this robot type's episodes")->check(CLI::IsMember({"agilo", "sparrow"}));
  import->add_option("--per-episode", per_episode, "--log: examples per episode (0 = all)");
  import->add_option("--csv", csv_in, "CSV with a header row");
  import->add_option("--arff", arff_in, "ARFF with numeric attributes");
  import->add_option("--target", target, "the target column (default: the last)");
  import->add_option("--out", out, "the dataset file (JSON)")->required();

  auto* reproduce = app.add_subcommand("reproduce", "reproduce a chapter of the dissertation");
  std::string chapter;
  bool no_plots = false, quiet = false;
  reproduce->add_option("chapter", chapter, "ch4, ch5, ch6 or ch7")->required()->check(CLI::IsMember({"ch4", "ch5", "ch6", "ch7"}));
  reproduce->add_option("--seed", seed, "master seed");
  reproduce->add_option("--jobs", jobs, "threads (the results do not depend on it)")->check(CLI::PositiveNumber);
  reproduce->add_option("--out", out, "output directory (default results/CHAPTER)");
  reproduce->add_flag("--no-plots", no_plots, "CSV and JSON only");
  midsize::cli::add_quiet_flag(*reproduce, quiet);
  std::string shard;
  reproduce->add_option("--shard", shard,
                        "run only shard i of n (1 <= i <= n) into --out; join them with `midsize-learn merge`");

  auto* merge = app.add_subcommand("merge", "join the shards of one sharded run into the results of the whole run");
  std::vector<std::string> shard_dirs;
  merge->add_option("shards", shard_dirs, "the shards' output directories (each with shard.json)")->required();
  merge->add_option("--out", out, "output directory (default results/CHAPTER, the shards' chapter)");
  merge->add_option("--jobs", jobs, "threads")->check(CLI::PositiveNumber);
  int reproduce_episodes = 0, collision_runs = 1000, curve_seeds = 5, repeat_pairs = 300;
  reproduce->add_option("--episodes", reproduce_episodes, "ch4: n_e of every Table 4.3 row (default: 20000 goToPose, 2000 the others); ch5: Table 5.1's episodes (default 1000); ch6: Table 6.1's approaches (default 1000)")->check(CLI::PositiveNumber);
  reproduce->add_option("--collision-runs", collision_runs, "Table 4.4 training (and test) runs")->check(CLI::PositiveNumber);
  int collision_model_runs = 5000;
  reproduce->add_option("--collision-model-runs", collision_model_runs,
                        "ch4: training (and test) runs of the shipped collision model (at most --collision-runs: "
                        "Table 4.4's tree)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  reproduce->add_option("--repeat-pairs", repeat_pairs,
                        "per Table 4.3 row, starts run twice under other noise (the error's floor; 0: none)")
      ->check(CLI::NonNegativeNumber);
  reproduce->add_option("--curve-seeds", curve_seeds, "Fig. 4.6 seeds per point")->check(CLI::PositiveNumber);
  std::vector<int> curve_episodes;
  reproduce->add_option("--curve-episodes", curve_episodes, "Fig. 4.6 values of n_e");
  std::vector<int> approach_min_examples;
  reproduce->add_option("--approach-min-examples", approach_min_examples,
                        "ch4: the values of WEKA's -M the approachBall row chooses among with n_i (default 4 20 100)")
      ->check(CLI::Range(2, 100000));
  int ch5_waypoint_episodes = 0;
  bool ch5_full = false;
  reproduce->add_option("--waypoint-episodes", ch5_waypoint_episodes,
                        "ch5: Tables 5.2(b)/5.3's drives through four way-points (default 100, --full 1000)")
      ->check(CLI::PositiveNumber);
  reproduce->add_flag("--full", ch5_full, "ch5: the 1000-episode version of Tables 5.2(b)/5.3");
  std::string ch5_optimizer = "genetic";
  CLI::Option* optimizer_option =
      reproduce->add_option("--optimizer", ch5_optimizer,
                            "ch5: the optimiser of Tables 5.1-5.6 and 5.3 (genetic, the seed's; sampling); ch6: of "
                            "the asserted subgoal (sampling, the seed's; genetic); analytic is refused, not exact")
          ->check(CLI::IsMember({"genetic", "sampling", "analytic"}));
  int ch5_optimizer_problems = 0;
  reproduce->add_option("--optimizer-problems", ch5_optimizer_problems,
                        "ch5: problems of each kind the optimisers are compared on (default 200)")
      ->check(CLI::PositiveNumber);
  std::vector<double> ch6_margin;
  reproduce->add_option("--subgoal-margin", ch6_margin,
                        "ch6: X Y PHI V — where the first leg may end round the subgoal (m, m, rad, m/s); the second "
                        "leg must be predicted to succeed from every corner (default 0.1 0.1 0.25 0.1; 0 0 0 0: the "
                        "seed's, the subgoal alone)")
      ->expected(4)
      ->check(CLI::NonNegativeNumber);
  bool ch6_unclear_first_leg = false;
  reproduce->add_flag("--any-first-leg", ch6_unclear_first_leg,
                      "ch6: let the leg to the subgoal pass the ball (the seed's); by default it keeps clear of it");
  int ch7_configurations = 1000;
  double ch7_dynamic_s = 1800;
  std::vector<std::string> ch7_teams;
  reproduce->add_option("--configurations", ch7_configurations,
                        "ch7: static configurations per team and ball (default 1000)")->check(CLI::PositiveNumber);
  reproduce->add_option("--dynamic-s", ch7_dynamic_s, "ch7: simulated seconds of the dynamic experiment per team (default 1800)")
      ->check(CLI::PositiveNumber);
  bool no_fig_7_12 = false, no_fig_7_9 = false, no_failure_prediction = false;
  reproduce->add_flag("--no-fig-7-9", no_fig_7_9, "ch7: leave out the estimation-noise sweep");
  reproduce->add_flag("--no-failure-prediction", no_failure_prediction,
                      "ch7: leave out Q5 (Figs. 7.10, 7.11 and the locker-room fallback)");
  std::vector<double> fallback_sigmas_m;
  reproduce->add_option("--fallback-sigmas", fallback_sigmas_m,
                        "ch7: the Fig. 7.9 noises (m) the fallback is measured at (default 0.5)")
      ->check(CLI::Range(0.0, 10.0));
  double fig_7_12_cell_s = 300;
  int fig_7_12_seeds = 3;
  reproduce->add_flag("--no-fig-7-12", no_fig_7_12, "ch7: leave out the radio quality x field of view grid");
  reproduce->add_option("--fig-7-12-cell-s", fig_7_12_cell_s, "ch7: simulated seconds per run of a Fig. 7.12 cell (default 300)")
      ->check(CLI::PositiveNumber);
  reproduce->add_option("--fig-7-12-seeds", fig_7_12_seeds, "ch7: runs per Fig. 7.12 cell (default 3)")->check(CLI::PositiveNumber);
  reproduce->add_option("--teams", ch7_teams, "ch7: teams (homogeneous, mixed, mixed_2_1; default all)")
      ->check(CLI::IsMember({"homogeneous", "mixed", "mixed_2_1"}));

  if (auto exit_code = midsize::cli::parse(app, argc, argv)) return *exit_code;

  if (*gather) {
    auto action = experiments::parse_action(action_name);
    if (!action) return fail(action.error());
    experiments::GatherOptions o;
    o.action = *action;
    o.robot = robot;
    o.episodes = episodes;
    o.seed = seed;
    o.jobs = jobs;
    o.drive = drive == "belief" ? experiments::Drive::kBelief : experiments::Drive::kTrueState;
    o.ball_at_goal = ball;
    o.ball_gap_m = ball_gap;
    o.max_goal_speed_mps = max_goal_speed;
    auto g = experiments::gather(o);
    if (!g) return fail(g.error());
    std::filesystem::create_directories(out);
    const models::Dataset d = ball ? experiments::collision_examples(g->episodes)
                                   : experiments::examples(g->episodes, *action, per_episode);
    for (auto [name, text] : {std::pair{"episodes.csv", experiments::episodes_csv(g->episodes)},
                              std::pair{"examples.json", models::to_json(d)},
                              std::pair{"examples.arff", models::to_arff(d)}}) {
      if (auto ok = models::write_text_file(out + "/" + name, text); !ok) return fail(ok.error());
    }
    std::printf("%zu episodes of %s (%d dropped: %d after %.0f s, %d lost the ball), %.0f s of sim time; "
                "%zu examples in %s/\n",
                g->episodes.size(), experiments::name(*action), g->dropped, g->dropped - g->ball_lost,
                o.timeout_s, g->ball_lost, g->sim_seconds, d.size(), out.c_str());
    return 0;
  }
  if (*train) {
    auto d = load_dataset(data, target);
    if (!d) return fail(d.error());
    std::string text;
    if (d->nominal()) {
      models::DecisionTreeOptions o;
      o.prune = !no_prune;
      if (missed_fail_cost != 1) {
        o.costs.assign(d->classes.size(), std::vector<double>(d->classes.size(), 1.0));
        for (std::size_t c = 0; c < d->classes.size(); ++c) o.costs[c][c] = 0;
        if (d->classes.size() >= 2) o.costs[0][1] = missed_fail_cost;
      }
      const auto tree = models::DecisionTree::train(*d, o);
      text = tree.to_json();
      std::printf("%s", tree.to_weka_string().c_str());
    } else {
      models::ModelTreeOptions o;
      o.prune = !no_prune;
      o.smooth = !no_smooth;
      const auto tree = models::ModelTree::train(*d, o);
      text = tree.to_json();
      std::printf("%zu examples, %zu leaves, training MAE %.4f\n", d->size(), tree.leaves(), tree.mae(*d));
    }
    if (auto ok = models::write_text_file(out, text); !ok) return fail(ok.error());
    return 0;
  }
  if (*eval || *show) {
    auto text = models::read_text_file(model_path);
    if (!text) return fail(text.error());
    if (is_decision_tree(*text)) {
      auto tree = models::DecisionTree::from_json(*text, model_path);
      if (!tree) return fail(tree.error());
      if (*show) {
        std::printf("%s", tree->to_weka_string().c_str());
        return 0;
      }
      auto d = load_dataset(data, target);
      if (!d) return fail(d.error());
      if (d->features != tree->features())
        return fail(Error{"the dataset's features do not match the model's", data});
      const auto c = tree->confusion(*d);
      std::printf("accuracy %.4f on %zu examples\nconfusion [actual][predicted]:\n", tree->accuracy(*d), d->size());
      for (std::size_t a = 0; a < c.size(); ++a) {
        std::printf("  %-10s", tree->classes()[a].c_str());
        for (std::size_t p = 0; p < c[a].size(); ++p) std::printf(" %6zu", c[a][p]);
        std::printf("\n");
      }
      return 0;
    }
    auto tree = models::ModelTree::from_json(*text, model_path);
    if (!tree) return fail(tree.error());
    if (*show) {
      std::printf("%s", rules ? tree->to_rules_string().c_str() : tree->to_weka_string().c_str());
      return 0;
    }
    auto d = load_dataset(data, target);
    if (!d) return fail(d.error());
    if (d->features != tree->features())
      return fail(Error{"the dataset's features do not match the model's", data});
    std::printf("MAE %.4f s, RMSE %.4f s on %zu examples\n", tree->mae(*d), tree->rmse(*d), d->size());
    return 0;
  }
  if (*import) {
    if (static_cast<int>(!csv_in.empty()) + static_cast<int>(!arff_in.empty()) + static_cast<int>(!log_in.empty()) != 1) {
      std::fprintf(stderr, "midsize-learn import: give one of --log, --csv or --arff\n");
      return 2;
    }
    if (!log_in.empty()) {
      auto cut = experiments::approach_episodes_from_log(log_in, log_robot);
      if (!cut) return fail(cut.error());
      const models::Dataset d = experiments::examples(cut->episodes, experiments::Action::kApproachBall, per_episode);
      if (d.size() == 0)
        return fail(Error{"no approachBall episode ended in this log", log_in});
      if (auto ok = models::write_text_file(out, models::to_json(d)); !ok) return fail(ok.error());
      std::printf("%zu approachBall episodes (%d interrupted, %d unfinished), %zu examples in %s\n",
                  cut->episodes.size(), cut->interrupted, cut->unfinished, d.size(), out.c_str());
      return 0;
    }
    auto d = load_dataset(csv_in.empty() ? arff_in : csv_in, target);
    if (!d) return fail(d.error());
    if (auto ok = models::write_text_file(out, models::to_json(*d)); !ok) return fail(ok.error());
    std::printf("%zu examples of %zu features, target '%s'%s\n", d->size(), d->dimensions(),
                d->target.c_str(), d->nominal() ? " (nominal)" : "");
    return 0;
  }
  std::mutex progress_mutex;
  std::optional<midsize::cli::Progress> step_progress;
  // what every chapter takes alike, and how its summary is printed
  auto chapter_options = [&](auto& o) {
    o.seed = seed;
    o.jobs = jobs;
    if (!out.empty()) o.out_dir = out;
    o.plots = !no_plots;
    // a step's line, then its episodes or units counted on one line (in place on a terminal)
    o.progress = [&](const std::string& line) {
      const std::lock_guard lock(progress_mutex);
      step_progress.reset();
      if (!quiet) std::fprintf(stderr, "midsize-learn: %s\n", line.c_str());
    };
    o.count = [&](std::uint64_t done, std::uint64_t total) {
      const std::lock_guard lock(progress_mutex);
      if (!step_progress) step_progress.emplace("midsize-learn", total, "done", quiet);
      step_progress->update(done);
    };
  };
  auto print_summary = [](const Result<std::string>& summary) {
    if (!summary) return fail(summary.error());
    std::printf("%s", summary->c_str());
    return 0;
  };
  if (*merge) {
    auto progress = [](const std::string& line) { std::fprintf(stderr, "midsize-learn: %s\n", line.c_str()); };
    // the chapter is the first shard's; read_shards refuses any other
    const std::string of = experiments::shard_chapter(shard_dirs.front());
    if (of == "ch4")
      return print_summary(experiments::merge_ch4(shard_dirs, out.empty() ? "results/ch4" : out, progress));
    return print_summary(experiments::merge_ch7(shard_dirs, out.empty() ? "results/ch7" : out, jobs, progress));
  }
  // --shard i/n, the same for every chapter
  int shard_index = 1, shard_count = 1;
  if (*reproduce && !shard.empty()) {
    char rest = 0;
    if (std::sscanf(shard.c_str(), "%d/%d%c", &shard_index, &shard_count, &rest) != 2) {
      std::fprintf(stderr, "midsize-learn: --shard must be i/n (shard i of n, 1 <= i <= n), not '%s'\n", shard.c_str());
      return 2;
    }
    if (shard_count < 1 || shard_index < 1 || shard_index > shard_count) {
      std::fprintf(stderr, "midsize-learn: --shard %s does not exist: shard i/n needs 1 <= i <= n\n", shard.c_str());
      return 2;
    }
  }
  if (*reproduce && chapter == "ch5") {
    experiments::Ch5Options o;
    chapter_options(o);
    if (reproduce_episodes > 0) o.episodes = reproduce_episodes;
    if (ch5_full) o.waypoint_episodes = 1000;
    if (ch5_waypoint_episodes > 0) o.waypoint_episodes = ch5_waypoint_episodes;
    if (ch5_optimizer_problems > 0) o.optimizer_problems = ch5_optimizer_problems;
    if (ch5_optimizer == "analytic") {
      std::fprintf(stderr,
                   "midsize-learn: --optimizer analytic: not exact for Tables 5.1 and 5.3 (their features are not "
                   "affine in the heading, App. C.3.4); optimizers.json compares it where it is\n");
      return 2;
    }
    o.optimizer = ch5_optimizer == "sampling"   ? planning::Optimizer::kSampling
                  : ch5_optimizer == "analytic" ? planning::Optimizer::kAnalytic
                                                : planning::Optimizer::kGenetic;
    return print_summary(experiments::reproduce_ch5(o));
  }
  if (*reproduce && chapter == "ch6") {
    experiments::Ch6Options o;
    chapter_options(o);
    if (reproduce_episodes > 0) o.episodes = reproduce_episodes;
    if (ch5_optimizer == "analytic") {
      std::fprintf(stderr,
                   "midsize-learn: --optimizer analytic: not exact for Table 6.1 (the subgoal's x and y are free: "
                   "dist and the angles are not affine in them, App. C.3.4)\n");
      return 2;
    }
    o.optimizer = optimizer_option->count() > 0 && ch5_optimizer == "genetic" ? planning::Optimizer::kGenetic
                                                                      : planning::Optimizer::kSampling;
    if (!ch6_margin.empty()) std::copy(ch6_margin.begin(), ch6_margin.end(), o.margin.begin());
    o.clear_first_leg = !ch6_unclear_first_leg;
    return print_summary(experiments::reproduce_ch6(o));
  }
  if (*reproduce && chapter == "ch7") {
    experiments::Ch7Options o;
    chapter_options(o);
    o.shard_index = shard_index;
    o.shard_count = shard_count;
    o.static_configurations = ch7_configurations;
    o.dynamic_s = ch7_dynamic_s;
    if (!ch7_teams.empty()) o.teams = ch7_teams;
    o.fig_7_9 = !no_fig_7_9;
    o.failure_prediction = !no_failure_prediction;
    if (!fallback_sigmas_m.empty()) o.fallback_sigmas_m = fallback_sigmas_m;
    o.fig_7_12 = !no_fig_7_12;
    o.fig_7_12_cell_s = fig_7_12_cell_s;
    o.fig_7_12_seeds = fig_7_12_seeds;
    return print_summary(experiments::reproduce_ch7(o));
  }
  if (*reproduce) {
    experiments::Ch4Options o;
    chapter_options(o);
    o.episodes = reproduce_episodes;
    o.collision_runs = collision_runs;
    o.collision_model_runs = collision_model_runs;
    o.repeat_pairs = repeat_pairs;
    o.curve_seeds = curve_seeds;
    if (!approach_min_examples.empty()) o.approach_ball_min_examples = approach_min_examples;
    if (!curve_episodes.empty()) o.curve_episodes = curve_episodes;
    o.shard_index = shard_index;
    o.shard_count = shard_count;
    return print_summary(experiments::reproduce_ch4(o));
  }
  return 2;
}
