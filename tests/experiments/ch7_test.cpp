// Chapter 7 in small: Table 7.1's experiments on the real bots in-process —
// every result written, the same for any --jobs, the learned model ahead
// of raw distance in choosing the quickest, a bad set-up refused.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <algorithm>
#include <map>
#include <sstream>
#include <vector>

#include "midsize/agents/action_models.hpp"
#include "midsize/experiments/ch7.hpp"
#include "midsize/models/dataset.hpp"
#include "midsize/sim/match_loader.hpp"

namespace midsize::experiments {
namespace {

namespace fs = std::filesystem;

std::string out_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("midsize-ch7-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  return dir.string();
}

std::string read(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

Ch7Options small(int jobs, const std::string& name) {
  Ch7Options o;
  o.seed = 11;
  o.jobs = jobs;
  o.out_dir = out_dir(name);
  o.dynamic_s = 20;
  o.segment_s = 10;
  o.static_configurations = 8;
  o.ceiling_configurations = 4;
  o.ceiling_repeats = 2;
  o.noise_sigmas_m = {0.0, 0.5};
  o.qualities = {0.0, 1.0};
  o.fovs_deg = {90, 360};
  o.fig_7_12_seeds = 2;
  o.fig_7_12_cell_s = 10;
  o.plots = false;
  return o;
}

TEST(Chapter7, ASmallRunWritesTable71ForEveryTeam) {
  Ch7Options o = small(2, "small");
  o.teams = {"homogeneous", "mixed"};
  o.static_configurations = 40;
  o.plots = true;
  auto summary = reproduce_ch7(o);
  ASSERT_TRUE(summary.ok()) << summary.error().message();
  EXPECT_NE(summary->find("(seed 99.0 %)"), std::string::npos) << *summary;
  for (const char* f : {"table_7_1.json", "table_7_1.csv", "table_7_1.png", "static_decisions.csv", "run.json",
                        "fig_7_9.csv", "fig_7_9.png", "fig_7_12.csv", "fig_7_12.png", "fig_7_12_explicit.csv", "fig_7_12_implicit_shared_belief.csv",
                        "fig_7_10_tree.txt", "fig_7_10_homogeneous.json", "fig_7_10_homogeneous.arff", "failure_prediction.json",
                        "fig_7_11.csv", "fig_7_11.png"})
    EXPECT_TRUE(fs::exists(fs::path(o.out_dir) / f)) << f;
  const auto table = nlohmann::json::parse(read(fs::path(o.out_dir) / "table_7_1.json"));
  double learned_quickest = 0, distance_quickest = 0;
  for (const auto& [team, robots] : {std::pair{"homogeneous", 3}, std::pair{"mixed", 2}}) {
    ASSERT_TRUE(table.contains(team)) << team;
    const auto& t = table[team];
    // 10 Hz over the sampled time, every robot's decision in every configuration,
    // but for those in which no robot knew the ball
    EXPECT_EQ(t["n"].get<int>() + t["ball_unknown_samples"].get<int>(), 200) << team;
    EXPECT_GT(t["n"].get<int>(), 100) << team;
    EXPECT_EQ(t["n_quickest"].get<int>() +
                  robots * (t["unmeasurable_configurations"].get<int>() + t["ball_unknown_configurations"].get<int>()),
              robots * 40)
        << team;
    EXPECT_GT(t["n_quickest"].get<int>(), robots * 10) << team;
    for (const char* k : {"agree", "quickest", "agree_static", "quickest_random_ball", "quickest_ties"}) {
      EXPECT_GE(t[k].get<double>(), 0.0) << team << " " << k;
      EXPECT_LE(t[k].get<double>(), 1.0) << team << " " << k;
    }
    EXPECT_LE(t["agree_ci95"][0].get<double>(), t["agree"].get<double>());
    EXPECT_GE(t["quickest_ci95"][1].get<double>(), t["quickest"].get<double>());
    for (const char* m : {"learned", "analytic", "distance_over_speed", "distance"})
      EXPECT_TRUE(t["by_time_model"].contains(m)) << team << " " << m;
    for (const char* s : {"common_ground", "explicit", "implicit_no_comm", "implicit_shared_belief"})
      EXPECT_TRUE(t["by_strategy"].contains(s)) << team << " " << s;
    EXPECT_EQ(t["by_time_model"]["learned"]["quickest"], t["quickest"]);
    EXPECT_EQ(t["by_strategy"]["implicit_shared_belief"]["agree"], t["agree"]);
    // the learned model predicts the rolled-out approaches (Table 4.3: 0.85 s AGILO, 1.19 s Sparrow)
    EXPECT_GT(t["prediction_mae_s"].get<double>(), 0.0);
    EXPECT_LT(t["prediction_mae_s"].get<double>(), 1.5) << team;
    learned_quickest += t["quickest"].get<double>() + t["quickest_random_ball"].get<double>();
    distance_quickest += t["by_time_model"]["distance"]["quickest"].get<double>() +
                         t["by_time_model"]["distance"]["quickest_random_ball"].get<double>();
  }
  // Q3: distance alone picks the quickest less often (the seed: 15 and 24 points less)
  EXPECT_GT(learned_quickest, distance_quickest);
  // Fig. 7.12 in long form: every strategy, cell and seed
  std::istringstream grid(read(fs::path(o.out_dir) / "fig_7_12.csv"));
  std::string line;
  std::getline(grid, line);
  EXPECT_EQ(line, "strategy,quality,fov_deg,seed,success,n");
  std::map<std::string, std::pair<long, long>> by_cell;  // strategy,quality,fov → success, n
  int rows = 0;
  while (std::getline(grid, line)) {
    ++rows;
    std::vector<std::string> f;
    std::stringstream cells(line);
    for (std::string c; std::getline(cells, c, ',');) f.push_back(c);
    ASSERT_EQ(f.size(), 6u) << line;
    EXPECT_EQ(std::stol(f[5]), 100) << line;  // 10 s at 10 Hz
    EXPECT_LE(std::stol(f[4]), std::stol(f[5])) << line;
    auto& cell = by_cell[f[0] + "," + f[1] + "," + f[2]];
    cell.first += std::stol(f[4]);
    cell.second += std::stol(f[5]);
  }
  EXPECT_EQ(rows, 4 * 2 * 2 * 2);
  // without the radio the robots never hear each other: no-comm is the same at every quality
  for (const char* fov : {"90", "360"})
    EXPECT_EQ(by_cell[std::string("implicit_no_comm,0.00,") + fov], by_cell[std::string("implicit_no_comm,1.00,") + fov]);
  // explicit lives on the radio: with it every robot hears the others' times, without it none
  EXPECT_GT(by_cell["explicit,1.00,360"].first, by_cell["explicit,0.00,360"].first);
  // Fig. 7.9 at sigma 0 is the dynamic experiment's own samples (those some robot knew the ball in)
  std::istringstream bars(read(fs::path(o.out_dir) / "fig_7_9.csv"));
  std::getline(bars, line);
  EXPECT_EQ(line, "sigma_m,intending_0,intending_1,intending_2,intending_3,n,ball_unknown");
  std::vector<std::vector<double>> levels;
  while (std::getline(bars, line)) {
    std::vector<double> f;
    std::stringstream cells(line);
    for (std::string c; std::getline(cells, c, ',');) f.push_back(std::stod(c));
    ASSERT_EQ(f.size(), 7u) << line;
    EXPECT_NEAR(f[1] + f[2] + f[3] + f[4], 100.0, 0.05) << line;
    EXPECT_EQ(f[5] + f[6], 200) << line;
    levels.push_back(f);
  }
  ASSERT_EQ(levels.size(), 2u);
  const auto& h = table["homogeneous"];
  EXPECT_EQ(levels[0][5], h["n"].get<double>());
  EXPECT_NEAR(levels[0][2], 100 * h["intending"]["1"].get<double>(), 0.01);
  // Q5: a tree per team from the dynamic samples, and the fallback judged on line at sigma 0.5
  const auto q5 = nlohmann::json::parse(read(fs::path(o.out_dir) / "failure_prediction.json"));
  for (const char* team : {"homogeneous", "mixed"}) {
    ASSERT_TRUE(q5.contains(team)) << team;
    EXPECT_GT(q5[team]["examples"].get<int>(), 100) << team;
    EXPECT_GE(q5[team]["held_out_accuracy"].get<double>(), 0.0);
    EXPECT_LE(q5[team]["held_out_accuracy"].get<double>(), 1.0);
  }
  ASSERT_EQ(q5["fallback"].size(), 1u);
  const auto& fallback = q5["fallback"][0];
  EXPECT_EQ(fallback["sigma_m"].get<double>(), 0.5);
  EXPECT_EQ(fallback["validation"].size(), o.fallback_costs.size());
  for (const char* k : {"failures_without", "failures_with", "fallback_decisions"}) {
    EXPECT_GE(fallback[k].get<double>(), 0.0) << k;
    EXPECT_LE(fallback[k].get<double>(), 1.0) << k;
  }
  EXPECT_GT(fallback["n"].get<int>(), 100);
  // Fig. 7.11: a line to the one who goes, or two to a confused pair, every 5 cm from -4 m to 4 m
  std::istringstream lines(read(fs::path(o.out_dir) / "fig_7_11.csv"));
  std::getline(lines, line);
  EXPECT_EQ(line, "ball_x_m,ball_y_m,robot_x_m,robot_y_m,line");
  int drawn = 0;
  while (std::getline(lines, line)) ++drawn;
  EXPECT_GE(drawn, 161);
  EXPECT_LE(drawn, 2 * 161);
  const auto run = nlohmann::json::parse(read(fs::path(o.out_dir) / "run.json"));
  EXPECT_EQ(run["jobs"].get<int>(), 2);
  EXPECT_GT(run["sim_s"].get<double>(), 0.0);
}

TEST(Chapter7, TheSameForAnyNumberOfJobs) {
  Ch7Options one = small(1, "jobs1"), two = small(2, "jobs2");
  one.teams = two.teams = {"mixed"};
  ASSERT_TRUE(reproduce_ch7(one).ok());
  ASSERT_TRUE(reproduce_ch7(two).ok());
  for (const char* f : {"table_7_1.json", "static_decisions.csv", "table_7_1.csv", "fig_7_9.csv", "fig_7_12.csv",
                        "fig_7_10_tree.txt", "failure_prediction.json", "fig_7_11.csv"})
    EXPECT_EQ(read(fs::path(one.out_dir) / f), read(fs::path(two.out_dir) / f)) << f;
}

// The result files a run writes (run.json and units.jsonl are the run's own)
std::vector<std::string> result_files(const std::string& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name != "run.json" && name != "units.jsonl") names.push_back(name);
  }
  std::sort(names.begin(), names.end());
  return names;
}

Ch7Options tiny(const std::string& name) {
  Ch7Options o = small(2, name);
  o.teams = {"mixed"};
  o.static_configurations = 4;
  o.ceiling_configurations = 2;
  o.fig_7_12_seeds = 1;
  o.fig_7_12_cell_s = 5;
  o.fallback_costs = {1, 8};
  return o;
}

TEST(Chapter7, TwoShardsMergeIntoExactlyTheWholeRunAndAKilledRunResumes) {
  const Ch7Options whole = tiny("whole");
  ASSERT_TRUE(reproduce_ch7(whole).ok());
  std::vector<std::string> dirs;
  for (int i = 1; i <= 2; ++i) {
    Ch7Options shard = tiny("shard" + std::to_string(i));
    shard.shard_index = i;
    shard.shard_count = 2;
    auto r = reproduce_ch7(shard);
    ASSERT_TRUE(r.ok()) << r.error().message();
    EXPECT_TRUE(fs::exists(fs::path(shard.out_dir) / "shard.json"));
    EXPECT_FALSE(fs::exists(fs::path(shard.out_dir) / "table_7_1.json"));  // a shard writes no results
    dirs.push_back(shard.out_dir);
  }
  const std::string merged = out_dir("merged");
  auto m = merge_ch7(dirs, merged);
  ASSERT_TRUE(m.ok()) << m.error().message();
  const std::vector<std::string> files = result_files(whole.out_dir);
  EXPECT_EQ(result_files(merged), files);
  EXPECT_GT(files.size(), 10u);
  for (const std::string& f : files)
    EXPECT_EQ(read(fs::path(merged) / f), read(fs::path(whole.out_dir) / f)) << f;
  const auto run = nlohmann::json::parse(read(fs::path(merged) / "run.json"));
  EXPECT_EQ(run["shards"].size(), 2u);

  // killed mid-write: half the units kept, the last line cut off; the run resumes from the rest
  const Ch7Options again = tiny("resumed");
  fs::create_directories(again.out_dir);
  std::string units = read(fs::path(whole.out_dir) / "units.jsonl");
  std::size_t cut = units.size() / 2;
  units.resize(cut);  // most likely inside a line
  std::ofstream(fs::path(again.out_dir) / "units.jsonl", std::ios::binary) << units;
  ASSERT_TRUE(reproduce_ch7(again).ok());
  const auto resumed = nlohmann::json::parse(read(fs::path(again.out_dir) / "run.json"));
  EXPECT_GT(resumed["units_resumed"].get<int>(), 0);
  EXPECT_GT(resumed["units_computed"].get<int>(), 0);
  for (const std::string& f : files)
    EXPECT_EQ(read(fs::path(again.out_dir) / f), read(fs::path(whole.out_dir) / f)) << f;
}

TEST(Chapter7, AShardThatDoesNotExistOrShardsThatDoNotMakeOneRunAreRefused) {
  Ch7Options o = tiny("badshard");
  o.shard_index = 3;
  o.shard_count = 2;
  auto r = reproduce_ch7(o);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message().find("a shard 3/2 does not exist"), std::string::npos) << r.error().message();
  EXPECT_FALSE(fs::exists(fs::path(o.out_dir) / "units.jsonl"));

  auto none = merge_ch7({out_dir("nothing-here")}, out_dir("merge-none"));
  ASSERT_FALSE(none.ok());
  EXPECT_NE(none.error().message().find("no shard.json"), std::string::npos) << none.error().message();

  // shard 1 of one run, shard 2 of another (another seed)
  Ch7Options one = tiny("mix1"), two = tiny("mix2");
  one.fig_7_12 = two.fig_7_12 = false;
  one.shard_index = 1;
  two.shard_index = 2;
  one.shard_count = two.shard_count = 2;
  two.seed = 12;
  ASSERT_TRUE(reproduce_ch7(one).ok());
  ASSERT_TRUE(reproduce_ch7(two).ok());
  auto mixed = merge_ch7({one.out_dir, two.out_dir}, out_dir("merge-mixed"));
  ASSERT_FALSE(mixed.ok());
  EXPECT_NE(mixed.error().message().find("a shard of another run"), std::string::npos) << mixed.error().message();
  auto missing = merge_ch7({one.out_dir}, out_dir("merge-missing"));
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message().find("shard 2/2 is missing"), std::string::npos) << missing.error().message();
  auto twice = merge_ch7({one.out_dir, one.out_dir}, out_dir("merge-twice"));
  ASSERT_FALSE(twice.ok());
  EXPECT_NE(twice.error().message().find("given twice"), std::string::npos) << twice.error().message();
}

TEST(Chapter7, AnUnknownTeamAFieldOfViewBeyond360OrAnEmptyExperimentIsRefusedBeforeAnythingRuns) {
  Ch7Options o = small(1, "bad");
  o.teams = {"homogeneous", "five-a-side"};
  auto r = reproduce_ch7(o);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message().find("unknown team 'five-a-side'"), std::string::npos) << r.error().message();
  EXPECT_FALSE(fs::exists(fs::path(o.out_dir) / "table_7_1.json"));
  o.teams = {"mixed"};
  o.fovs_deg = {90, 400};
  r = reproduce_ch7(o);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message().find("field of view of 400.0 deg is outside 0 to 360 deg"), std::string::npos)
      << r.error().message();
  o.fovs_deg = {90};
  o.fallback_costs = {1, 0};
  r = reproduce_ch7(o);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message().find("each above 0"), std::string::npos) << r.error().message();
  o.fallback_costs = {1};
  o.fallback_sigmas_m = {-0.5};
  r = reproduce_ch7(o);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message().find("a noise of -0.50 m is outside 0 to 10 m"), std::string::npos) << r.error().message();
  o.fallback_sigmas_m = {0.5};
  o.static_configurations = 0;
  r = reproduce_ch7(o);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message().find("must be positive"), std::string::npos) << r.error().message();
}

// A config of the user's own: a team of more field players than the field
// has spots for is refused before anything runs
TEST(Chapter7, ATeamTooBigForTheFieldIsRefusedBeforeAnythingRuns) {
  const fs::path config = fs::temp_directory_path() / ("midsize-ch7-config-" + std::to_string(::getpid()));
  fs::remove_all(config);
  fs::copy(sim::default_config_dir(), config, fs::copy_options::recursive);
  // eleven AGILO field players (a team's most) on a 3.9 m x 3 m field: 3 x 3 spots 1 m apart and
  // 0.5 m inside the lines, one of them the ball's: 8
  std::ifstream in(config / "matches/ch7-homogeneous.yaml");
  std::stringstream text;
  text << in.rdbuf();
  std::string yaml = text.str();
  std::string robots;
  for (int n = 1; n <= 11; ++n) robots += "      - {number: " + std::to_string(n) + ", type: agilo}\n";
  const std::string three = "      - {number: 1, type: agilo}\n      - {number: 2, type: agilo}\n      - {number: 3, type: agilo}\n";
  ASSERT_NE(yaml.find(three), std::string::npos);
  yaml.replace(yaml.find(three), three.size(), robots);
  const std::string lab = "  preset: seed-lab\n";
  ASSERT_NE(yaml.find(lab), std::string::npos);
  yaml.replace(yaml.find(lab), lab.size(),
               "  preset: seed-lab\n  length_m: 3.9\n  width_m: 3.0\n  goal_width_m: 1.0\n  goal_area_width_m: 1.6\n"
               "  goal_area_depth_m: 0.3\n  penalty_area_width_m: 2.4\n  penalty_area_depth_m: 0.8\n"
               "  penalty_mark_distance_m: 0.7\n  centre_circle_radius_m: 0.4\n  corner_arc_radius_m: 0.25\n");
  std::ofstream(config / "matches/ch7-homogeneous.yaml") << yaml;
  Ch7Options o = small(1, "crowd");
  o.config_dir = config.string();
  o.teams = {"homogeneous"};
  auto r = reproduce_ch7(o);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message().find("11 field players, but the field has spots for only 8"), std::string::npos)
      << r.error().message();
  EXPECT_FALSE(fs::exists(fs::path(o.out_dir) / "units.jsonl")) << "nothing ran";
}

TEST(Chapter7, ALearnedModelOfAnotherRobotTypeIsRefusedNamingBoth) {
  // the Sparrow's model where the AGILO's belongs: it says whom it was learned for
  const std::string sparrow = sim::default_config_dir() + "/models/sparrow_approachBall.json";
  const auto model = agents::learned_time_model(sparrow, "agilo");
  ASSERT_FALSE(model.ok());
  EXPECT_NE(model.error().message().find("learned for robot type 'sparrow', not for 'agilo'"), std::string::npos)
      << model.error().message();
  EXPECT_NE(model.error().message().find("sparrow_approachBall.json"), std::string::npos) << model.error().message();
  EXPECT_TRUE(agents::learned_time_model(sparrow, "sparrow").ok());
  // another action's model with approachBall's features is refused too
  auto text = models::read_text_file(sparrow);
  ASSERT_TRUE(text.ok());
  std::string other = *text;
  const std::string said = "\"action\":\"approachBall\"";
  ASSERT_NE(other.find(said), std::string::npos);
  other.replace(other.find(said), said.size(), "\"action\":\"dribbleBall\"");
  const fs::path file = fs::temp_directory_path() / ("midsize-other-action-" + std::to_string(::getpid()) + ".json");
  std::ofstream(file) << other;
  const auto wrong = agents::learned_time_model(file.string(), "sparrow");
  ASSERT_FALSE(wrong.ok());
  EXPECT_NE(wrong.error().message().find("a model of dribbleBall, not of approachBall"), std::string::npos)
      << wrong.error().message();
}

}  // namespace
}  // namespace midsize::experiments
