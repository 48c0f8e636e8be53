// The episode runner and Chapter 4 in small: the same episodes for any
// --jobs, chains that start where the last episode ended, features as the
// seed defines them, the collision runs, and the whole chapter's files.
#include <gtest/gtest.h>

#include "recorded_match.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <unistd.h>

#include "midsize/experiments/ch4.hpp"
#include "midsize/agents/match.hpp"
#include "midsize/experiments/episodes.hpp"
#include "midsize/experiments/import.hpp"
#include "midsize/sim/match_loader.hpp"
#include "midsize/models/model_tree.hpp"
#include "weka_crosscheck.hpp"

namespace midsize::experiments {
namespace {

GatherOptions sixty(int jobs) {
  GatherOptions o;
  o.episodes = 60;
  o.jobs = jobs;
  o.seed = 77;
  return o;
}

TEST(Episodes, TheSameForAnyNumberOfJobs) {
  auto one = gather(sixty(1)), two = gather(sixty(2));
  ASSERT_TRUE(one.ok()) << one.error().message();
  ASSERT_TRUE(two.ok());
  ASSERT_EQ(one->episodes.size(), 60u);
  EXPECT_EQ(episodes_csv(one->episodes), episodes_csv(two->episodes));
  EXPECT_EQ(one->sim_seconds, two->sim_seconds);
  // and another master seed gives other episodes
  GatherOptions other = sixty(2);
  other.seed = 78;
  EXPECT_NE(episodes_csv(gather(other)->episodes), episodes_csv(one->episodes));
}

TEST(Episodes, ChainsStartWhereTheLastEpisodeEnded) {
  auto g = gather(sixty(2));
  ASSERT_TRUE(g.ok());
  int reached = 0;
  for (std::size_t i = 1; i < g->episodes.size(); ++i) {
    const Episode& before = g->episodes[i - 1];
    const Episode& e = g->episodes[i];
    ASSERT_EQ(e.chain * 20 + e.index, i) << "episodes in chain order";
    if (e.index == 0 || !before.reached) continue;
    ++reached;
    // within the end tolerance of the last goal, and within 10 Hz samples of it
    EXPECT_LT(std::hypot(e.samples.front().x_m - before.goal.x_m, e.samples.front().y_m - before.goal.y_m), 0.1 + 1e-9);
    for (std::size_t k = 0; k < e.samples.size(); ++k) EXPECT_NEAR(e.samples[k].t_s, 0.1 * static_cast<double>(k), 1e-9);
  }
  EXPECT_GT(reached, 40);
  EXPECT_LE(g->dropped, 3);
}

TEST(Episodes, FeaturesAreTheSeedsTable41) {
  // the robot at the origin facing +x, the goal 2 m ahead and 2 m to the left, facing -x
  Sample s;
  s.vx_mps = 0.5;
  const Goal g{2, 2, std::numbers::pi, 0.3};
  const auto f = features(Action::kGoToPose, s, g);
  ASSERT_EQ(f.size(), feature_names(Action::kGoToPose).size());
  EXPECT_DOUBLE_EQ(f[0], 0.5);                                  // v
  EXPECT_NEAR(f[1], std::sqrt(8.0), 1e-12);                     // dist
  EXPECT_NEAR(f[2], std::numbers::pi / 4, 1e-12);               // angle_to, unsigned
  EXPECT_NEAR(f[3], 3 * std::numbers::pi / 4, 1e-12);           // angle_at, signed by the side (left: +)
  EXPECT_DOUBLE_EQ(f[4], 0.3);                                  // v_g
  EXPECT_NEAR(f[5], std::numbers::pi, 1e-12);                   // the heading difference
  // the mirror image (the goal to the right, facing -x) is the same situation: the same features
  const auto m = features(Action::kGoToPose, s, Goal{2, -2, -std::numbers::pi, 0.3});
  for (std::size_t k = 0; k < f.size(); ++k) EXPECT_NEAR(m[k], f[k], 1e-12) << k;
  // arriving at the same point facing +x comes round the other way: angle_at changes sign
  EXPECT_NEAR(features(Action::kGoToPose, s, Goal{2, 2, 0, 0.3})[3], -std::numbers::pi / 4, 1e-12);
}

TEST(Episodes, ExamplesTakeTheFirstNiSamplesLabelledWithTheTimeLeft) {
  auto g = gather(sixty(2));
  ASSERT_TRUE(g.ok());
  const models::Dataset first = examples(g->episodes, Action::kGoToPose, 1);
  const models::Dataset five = examples(g->episodes, Action::kGoToPose, 5);
  EXPECT_EQ(first.size(), 60u - static_cast<std::size_t>(g->dropped));
  EXPECT_GT(five.size(), 4 * first.size());
  for (std::size_t i = 0; i < first.size(); ++i) EXPECT_GT(first.y[i], 0.0);
  EXPECT_EQ(examples(g->episodes, Action::kGoToPose, 0, "direct").dimensions(), 7u);
  EXPECT_EQ(examples(g->episodes, Action::kGoToPose, 0, "invariant").dimensions(), 5u);
  EXPECT_EQ(examples(g->episodes, Action::kGoToPose, 0, "seed4").dimensions(), 4u);
}

TEST(Episodes, CollisionRunsJudgeTheBallAtTheGoal) {
  GatherOptions o = sixty(2);
  o.ball_at_goal = true;
  o.max_goal_speed_mps = 0;
  auto g = gather(o);
  ASSERT_TRUE(g.ok());
  const models::Dataset d = collision_examples(g->episodes);
  int fails = 0;
  for (double y : d.y) fails += y == 0;
  EXPECT_GT(fails, 5);
  EXPECT_LT(fails, static_cast<int>(d.size()) - 5) << "both outcomes must occur";
}

TEST(Episodes, CollisionRunsPlaceTheBallTheGapBeyondTheHandler) {
  // the AGILO of the lab: 0.45 m long, a ball of radius 0.11 m
  for (double gap : {0.0, 0.1}) {
    GatherOptions o = sixty(1);
    o.episodes = 5;
    o.ball_at_goal = true;
    o.ball_gap_m = gap;
    auto g = gather(o);
    ASSERT_TRUE(g.ok());
    for (const Episode& e : g->episodes) {
      ASSERT_FALSE(e.samples.empty());
      const Sample& s = e.samples.front();  // before the robot can have moved it
      const double ahead = (s.ball_x_m - e.goal.x_m) * std::cos(e.goal.theta_rad) +
                           (s.ball_y_m - e.goal.y_m) * std::sin(e.goal.theta_rad);
      EXPECT_NEAR(ahead, 0.225 + 0.11 + gap, 1e-3) << "gap " << gap;
      EXPECT_NEAR(std::hypot(s.ball_x_m - e.goal.x_m, s.ball_y_m - e.goal.y_m), ahead, 1e-3);
    }
  }
}

TEST(Episodes, TheSparrowsGoToPositionIsLearnedWell) {
  GatherOptions o = sixty(2);
  o.action = Action::kGoToPosition;
  o.episodes = 400;
  auto g = gather(o);
  ASSERT_TRUE(g.ok());
  const std::vector<Episode> train(g->episodes.begin(), g->episodes.begin() + 300),
      test(g->episodes.begin() + 300, g->episodes.end());
  const models::ModelTree tree = models::ModelTree::train(examples(train, o.action, 20));
  EXPECT_LT(tree.mae(examples(test, o.action, 1)), 0.15);
}

// the second dataset of the cross-check: gathered goToPose episodes
TEST(WekaCrossCheck, ModelTreeMaeWithinFivePercentOfM5POnGatheredEpisodes) {
  GatherOptions o;
  o.episodes = 400;
  o.jobs = 2;
  o.seed = 5;
  auto g = gather(o);
  ASSERT_TRUE(g.ok());
  const std::vector<Episode> train(g->episodes.begin(), g->episodes.begin() + 300),
      test(g->episodes.begin() + 300, g->episodes.end());
  const models::Dataset train_set = examples(train, Action::kGoToPose, 10);
  const models::Dataset test_set = examples(test, Action::kGoToPose, 1);
  const auto weka = midsize::test::run_weka("weka.classifiers.trees.M5P", train_set, test_set, "gotopose");
  ASSERT_TRUE(weka.ok) << weka.output;
  const double ours = models::ModelTree::train(train_set).mae(test_set);
  std::printf("goToPose episodes: M5P MAE %.4f, midsize %.4f\n", weka.mae, ours);
  EXPECT_LE(ours, weka.mae * 1.05) << weka.output;
}

TEST(Chapter4, ASmallRunWritesEveryResult) {
  Ch4Options o;
  o.seed = 3;
  o.jobs = 2;
  o.out_dir = (std::filesystem::temp_directory_path() / ("midsize-ch4-small-" + std::to_string(::getpid()))).string();
  std::filesystem::remove_all(o.out_dir);
  o.episodes = 120;
  o.collision_runs = 120;
  o.collision_model_runs = 200;  // the shipped model from more runs than Table 4.4's
  o.repeat_pairs = 30;
  o.curve_seeds = 1;
  o.curve_episodes = {40, 80};
  auto summary = reproduce_ch4(o);
  ASSERT_TRUE(summary.ok()) << summary.error().message();
  EXPECT_NE(summary->find("Table 4.3 agilo goToPose"), std::string::npos) << *summary;
  for (const char* f : {"table_4_3.json", "table_4_4.json", "run.json", "fig_4_3.csv", "fig_4_6.csv",
                        "fig_4_7.csv", "fig_4_8.csv", "fig_4_3.png", "fig_4_5_agilo_goToPose.png", "fig_4_6a.png",
                        "fig_4_6b.png", "fig_4_7_cartesian.png", "fig_4_7_polar.png", "fig_4_8.png",
                        "models/agilo_goToPose.json", "models/sparrow_goToPosition.json", "models/agilo_approachBall.json", "models/sparrow_approachBall.json", "models/agilo_dribbleBall.json",
                        "models/agilo_goToPose_collision.json"})
    EXPECT_TRUE(std::filesystem::exists(std::filesystem::path(o.out_dir) / f)) << f;
  std::ifstream t43(std::filesystem::path(o.out_dir) / "table_4_3.json");
  const auto table = nlohmann::json::parse(t43);
  ASSERT_EQ(table["rows"].size(), 5u);
  for (const auto& row : table["rows"]) {
    EXPECT_GT(row["mae_s"].get<double>(), 0.0);
    EXPECT_LT(row["relative_mae"].get<double>(), 1.0);
    EXPECT_TRUE(row["seed"].contains("mae_s") || row["seed"].contains("note"));
    EXPECT_LE(row["ball_lost_episodes"].get<int>(), row["dropped_episodes"].get<int>());
    EXPECT_LE(row["train_episodes_reached"].get<int>(), row["train_episodes"].get<int>());
    // dribbles gather four times n_e; only pairs whose both runs keep the ball count
    EXPECT_GT(row["repeatability"]["pairs"].get<int>(), row["action"] == "dribbleBall" ? 5 : 20);
    EXPECT_GE(row["repeatability"]["mae_floor_s"].get<double>(), 0.0);
  }
  const auto& dribble = table["rows"][2];
  EXPECT_EQ(dribble["action"], "dribbleBall");
  EXPECT_EQ(dribble["n_e"].get<int>(), 4 * 120);
  // the rollers keep the ball: few dribbles lose it (a passive rail lost three in four)
  EXPECT_LT(dribble["ball_lost_episodes"].get<int>(), 4 * 120 / 10);
  EXPECT_EQ(dribble["seed"]["mae_s"].get<double>(), 0.29);
  std::ifstream t44(std::filesystem::path(o.out_dir) / "table_4_4.json");
  const auto collision = nlohmann::json::parse(t44);
  for (const char* k : {"accuracy", "predicted_success_observed_fail", "observed_fail_share", "majority_baseline"}) {
    const double v = collision["test"][k].get<double>();
    EXPECT_GE(v, 0.0) << k;
    EXPECT_LE(v, 1.0) << k;
  }
  ASSERT_TRUE(collision.contains("shipped_model"));
  EXPECT_GT(collision["shipped_model"]["train_runs"].get<int>(), collision["train_runs"].get<int>());
  EXPECT_GE(collision["shipped_model"]["test"]["accuracy"].get<double>(), 0.0);
  // the model the chapter wrote loads again
  std::ifstream model(std::filesystem::path(o.out_dir) / "models/agilo_goToPose.json");
  std::stringstream text;
  text << model.rdbuf();
  EXPECT_TRUE(models::ModelTree::from_json(text.str()).ok());
}

// Chapter 4 at its smallest: what the shard tests run three times
Ch4Options tiny_ch4(const std::string& name, std::uint64_t seed = 5) {
  Ch4Options o;
  o.seed = seed;
  o.jobs = 2;
  o.out_dir = (std::filesystem::temp_directory_path() / ("midsize-ch4-" + name + "-" + std::to_string(::getpid()))).string();
  std::filesystem::remove_all(o.out_dir);
  o.episodes = 40;
  o.collision_runs = 40;
  o.collision_model_runs = 40;  // Table 4.4's tree is the shipped one
  o.repeat_pairs = 10;
  o.curve_seeds = 1;
  o.curve_episodes = {20, 40};
  o.approach_ball_min_examples = {4};
  o.plots = false;
  return o;
}

// every result file of `a` is in `b` with the same bytes (run.json and units.jsonl apart); how many
int same_results(const std::string& a, const std::string& b) {
  int n = 0;
  for (const auto& e : std::filesystem::recursive_directory_iterator(a)) {
    if (!e.is_regular_file()) continue;
    const std::string name = std::filesystem::relative(e.path(), a).string();
    if (name == "run.json" || name == "units.jsonl") continue;
    std::ifstream x(e.path(), std::ios::binary), y(std::filesystem::path(b) / name, std::ios::binary);
    std::stringstream sx, sy;
    sx << x.rdbuf();
    sy << y.rdbuf();
    EXPECT_TRUE(y.good()) << name << " is missing from " << b;
    EXPECT_EQ(sx.str(), sy.str()) << name << " differs";
    ++n;
  }
  return n;
}

TEST(Chapter4, TwoShardsMergeIntoExactlyTheWholeRunAndAFinishedShardIsNotRunAgain) {
  const Ch4Options whole = tiny_ch4("whole");
  auto w = reproduce_ch4(whole);
  ASSERT_TRUE(w.ok()) << w.error().message();
  std::vector<std::string> shards;
  for (int i : {2, 1}) {  // in any order
    Ch4Options s = tiny_ch4("shard" + std::to_string(i));
    s.shard_index = i;
    s.shard_count = 2;
    auto r = reproduce_ch4(s);
    ASSERT_TRUE(r.ok()) << r.error().message();
    EXPECT_NE(r->find("units computed"), std::string::npos) << *r;
    EXPECT_FALSE(std::filesystem::exists(std::filesystem::path(s.out_dir) / "table_4_3.json")) << "a shard writes no results";
    shards.push_back(s.out_dir);
    // again: everything of it is there already
    auto again = reproduce_ch4(s);
    ASSERT_TRUE(again.ok());
    EXPECT_NE(again->find(": 0 units computed"), std::string::npos) << *again;
  }
  const std::string merged = tiny_ch4("merged").out_dir;
  auto m = merge_ch4(shards, merged);
  ASSERT_TRUE(m.ok()) << m.error().message();
  EXPECT_GT(same_results(whole.out_dir, merged), 25);
  EXPECT_EQ(same_results(merged, whole.out_dir), same_results(whole.out_dir, merged)) << "the same set of files";
  EXPECT_EQ(w->substr(0, w->rfind("\nwrote")), m->substr(0, m->rfind("\nwrote"))) << "the same summary";
  EXPECT_EQ(shard_chapter(shards.front()), "ch4");

  // a run killed in the middle of writing a unit's line resumes from the whole ones
  const std::filesystem::path units = std::filesystem::path(whole.out_dir) / "units.jsonl";
  std::ifstream in(units, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  std::string cut = text.str();
  cut.resize(cut.size() - 40);  // the last line cut short
  std::ofstream(units, std::ios::binary | std::ios::trunc) << cut;
  const std::string before = tiny_ch4("before").out_dir;
  std::filesystem::rename(whole.out_dir, before);
  std::filesystem::create_directories(whole.out_dir);
  std::filesystem::copy_file(std::filesystem::path(before) / "units.jsonl", units);
  for (const auto& e : std::filesystem::recursive_directory_iterator(before))
    if (e.is_regular_file() && e.path().filename() != "units.jsonl") {
      const auto to = std::filesystem::path(whole.out_dir) / std::filesystem::relative(e.path(), before);
      std::filesystem::create_directories(to.parent_path());
      std::filesystem::copy_file(e.path(), to);
    }
  auto resumed = reproduce_ch4(whole);
  ASSERT_TRUE(resumed.ok()) << resumed.error().message();
  EXPECT_NE(resumed->find("(6 units resumed)"), std::string::npos) << *resumed;
  EXPECT_GT(same_results(before, whole.out_dir), 25);
}

TEST(Chapter4, ShardsThatAreNotOneWholeRunAreRefusedNamingWhy) {
  Ch4Options bad = tiny_ch4("bad");
  bad.shard_index = 3;
  bad.shard_count = 2;
  auto r = reproduce_ch4(bad);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message().find("a shard 3/2 does not exist"), std::string::npos) << r.error().message();
  // shard 1 of one run and shard 2 of another (another seed), and a missing shard
  Ch4Options one = tiny_ch4("one", 5), two = tiny_ch4("two", 6);
  one.shard_count = two.shard_count = 2;
  one.shard_index = 1;
  two.shard_index = 2;
  ASSERT_TRUE(reproduce_ch4(one).ok());
  ASSERT_TRUE(reproduce_ch4(two).ok());
  auto mixed = merge_ch4({one.out_dir, two.out_dir}, tiny_ch4("mixed").out_dir);
  ASSERT_FALSE(mixed.ok());
  EXPECT_NE(mixed.error().message().find("a shard of another run"), std::string::npos) << mixed.error().message();
  auto missing = merge_ch4({one.out_dir}, tiny_ch4("missing").out_dir);
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message().find("shard 2/2 is missing"), std::string::npos) << missing.error().message();
  auto none = merge_ch4({tiny_ch4("nothing").out_dir}, tiny_ch4("nothing_out").out_dir);
  ASSERT_FALSE(none.ok());
  EXPECT_NE(none.error().message().find("no shard.json"), std::string::npos) << none.error().message();
}

}  // namespace
}  // namespace midsize::experiments

namespace midsize::experiments {
namespace {

// a short recorded match of the real bots, in-process
std::string recorded_match() { return testing::recorded_match(60); }

TEST(Import, ApproachEpisodesAreCutOutOfARecordedMatch) {
  auto all = approach_episodes_from_log(recorded_match());
  ASSERT_TRUE(all.ok()) << all.error().message();
  ASSERT_GT(all->episodes.size(), 3u);
  for (const Episode& e : all->episodes) {
    EXPECT_TRUE(e.reached);
    ASSERT_FALSE(e.samples.empty());
    EXPECT_EQ(e.samples.front().t_s, 0.0);
    EXPECT_GE(e.duration_s, e.samples.back().t_s);
    // the first sample's ball is where the episode's goal says it started
    EXPECT_EQ(e.samples.front().ball_x_m, e.goal.x_m);
  }
  auto sparrows = approach_episodes_from_log(recorded_match(), "sparrow");
  ASSERT_TRUE(sparrows.ok());
  EXPECT_LT(sparrows->episodes.size(), all->episodes.size());
  const models::Dataset d = examples(all->episodes, Action::kApproachBall, 0);
  EXPECT_EQ(d.features, feature_names(Action::kApproachBall));
  EXPECT_GT(d.size(), all->episodes.size());
}

TEST(Import, ALogThatIsNotOneOrIsDamagedIsRefused) {
  const auto dir = std::filesystem::temp_directory_path() / ("midsize-import-bad-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string text = (dir / "notes.mslog").string();
  std::ofstream(text) << "just some notes\n";
  auto r = approach_episodes_from_log(text);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message().find("notes.mslog"), std::string::npos) << r.error().message();
  // a recording with bytes flipped in its middle
  std::ifstream in(recorded_match(), std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (std::size_t k = bytes.size() / 2; k < bytes.size() / 2 + 64; ++k) bytes[k] = static_cast<char>(0xff);
  const std::string damaged = (dir / "damaged.mslog").string();
  std::ofstream(damaged, std::ios::binary) << bytes;
  auto d = approach_episodes_from_log(damaged);
  ASSERT_FALSE(d.ok());
  EXPECT_NE(d.error().message().find("damaged"), std::string::npos) << d.error().message();
  EXPECT_FALSE(approach_episodes_from_log((dir / "missing.mslog").string()).ok());
}

}  // namespace
}  // namespace midsize::experiments

namespace midsize::experiments {
namespace {

TEST(Episodes, DribblingEndsAtTheGoalOrWhenTheBallLeavesTheRail) {
  GatherOptions o;
  o.action = Action::kDribbleBall;
  o.episodes = 40;
  o.jobs = 2;
  auto g = gather(o);
  ASSERT_TRUE(g.ok()) << g.error().message();
  int reached = 0, lost = 0;
  for (const Episode& e : g->episodes) {
    EXPECT_FALSE(e.reached && e.ball_lost);
    reached += e.reached;
    lost += e.ball_lost;
    ASSERT_FALSE(e.samples.empty());
    // it starts with the ball in the rail, a ball length ahead of the robot's centre
    const Sample& s = e.samples.front();
    EXPECT_LT(std::hypot(s.ball_x_m - s.x_m, s.ball_y_m - s.y_m), 0.45);
  }
  EXPECT_GT(reached, 0);
  EXPECT_EQ(g->dropped, 40 - reached);
  EXPECT_EQ(examples(g->episodes, Action::kDribbleBall, 1).size(), static_cast<std::size_t>(reached));
  (void)lost;
}

}  // namespace
}  // namespace midsize::experiments
