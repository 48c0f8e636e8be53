// The statistics of match series: Mann–Whitney U and Student's t
// intervals against values computed by hand, and a recorded match's figures.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "recorded_match.hpp"
#include "midsize/experiments/series.hpp"
#include "midsize/replay/eval.hpp"
#include "midsize/sim/match_loader.hpp"
#include "midsize/wire/log.hpp"

namespace midsize::experiments {
namespace {

TEST(Series, MannWhitneyMatchesTheNormalApproximationByHand) {
  // a = 1..5 below b = 6..10: U = 0; mu 12.5, sigma sqrt(25 * 11 / 12) = 4.7871;
  // z = (0 - 12.5 + 0.5) / 4.7871 = -2.5067, p = 2 Phi(-2.5067) = 0.01219
  const MannWhitney t = mann_whitney({1, 2, 3, 4, 5}, {6, 7, 8, 9, 10});
  EXPECT_EQ(t.u, 0);
  EXPECT_NEAR(t.z, -2.5067, 1e-4);
  EXPECT_NEAR(t.p, 0.01219, 1e-5);
  // the other way round: U of a is n_a n_b - U, the same p
  const MannWhitney back = mann_whitney({6, 7, 8, 9, 10}, {1, 2, 3, 4, 5});
  EXPECT_EQ(back.u, 25);
  EXPECT_NEAR(back.p, t.p, 1e-12);
  // ties: a = {1, 2, 2}, b = {2, 3, 3}; ranks 1, 3, 3 | 3, 5.5, 5.5: U_a = 7 - 6 = 1;
  // tie term (3^3 - 3) + (2^3 - 2) = 30; var = 9 / 12 * (7 - 30 / 30) = 4.5;
  // z = (1 - 4.5 + 0.5) / sqrt(4.5) = -1.41421, p = 0.15730
  const MannWhitney tied = mann_whitney({1, 2, 2}, {2, 3, 3});
  EXPECT_DOUBLE_EQ(tied.u, 1);
  EXPECT_NEAR(tied.z, -1.41421, 1e-5);
  EXPECT_NEAR(tied.p, 0.15730, 1e-5);
  // no difference at all, and an empty side: no evidence
  EXPECT_DOUBLE_EQ(mann_whitney({1, 1, 1}, {1, 1, 1}).p, 1.0);
  EXPECT_DOUBLE_EQ(mann_whitney({}, {1, 2}).p, 1.0);
}

TEST(Series, IntervalsAreStudentsTAndTheMedianIsTheMiddle) {
  // mean 3, s = 1.58114, t(4, 0.975) = 2.776445: half width 1.96324
  const Interval i = interval95({5, 1, 4, 2, 3});
  EXPECT_EQ(i.n, 5u);
  EXPECT_DOUBLE_EQ(i.mean, 3);
  EXPECT_NEAR(i.lo, 3 - 1.96324, 1e-5);
  EXPECT_NEAR(i.hi, 3 + 1.96324, 1e-5);
  EXPECT_DOUBLE_EQ(i.median, 3);
  EXPECT_DOUBLE_EQ(interval95({4, 1, 2, 3}).median, 2.5);
  const Interval one = interval95({7});
  EXPECT_DOUBLE_EQ(one.lo, 7);
  EXPECT_DOUBLE_EQ(one.hi, 7);
  EXPECT_EQ(interval95({}).n, 0u);
}

TEST(Series, ARecordedMatchsFiguresFollowFromItsLog) {
  const std::string path = testing::recorded_match(40);
  sim::LoadResult m = sim::load_match_file(sim::default_config_dir() + "/matches/mixed-vs-agilo.yaml");
  ASSERT_TRUE(m.ok());
  const sim::MatchModel& model = *m;
  auto log = wire::LogReader::open(path);
  ASSERT_TRUE(log.ok());
  const replay::MatchEvaluation e = replay::evaluate(*log);
  const MatchFigures f = match_figures(*log, e, 9);
  EXPECT_EQ(f.seed, 9u);
  std::size_t won = 0;
  for (int t = 0; t < 2; ++t) {
    EXPECT_EQ(f.goals[t], e.summary.score[t]);
    EXPECT_DOUBLE_EQ(f.agreement_rate[t], e.teams[t].agreement_rate);
    EXPECT_LT(f.quickest_rate[t], 0) << "no oracle report joined";
    won += f.to_possession_s[t].size();
    for (double s : f.to_possession_s[t]) {
      EXPECT_GT(s, 0);
      EXPECT_LT(s, e.summary.duration_s);
    }
    EXPECT_LE(f.to_shot_s[t].size(), f.to_possession_s[t].size()) << "a shot follows a ball won";
  }
  EXPECT_GT(won, 3u) << "80 s of play: free balls are won";
  // free-ball time is at least the stretches that ended in possession
  double stretched = 0;
  for (int t = 0; t < 2; ++t)
    for (double s : f.to_possession_s[t]) stretched += s;
  EXPECT_LE(stretched, static_cast<double>(e.teams[0].free_ball_cycles) * model.rates.control_cycle_s + 0.05 * won);
}

// "Pushed away", on frames written by hand into a log with a real match's
// header: a touch the ball leaves at walking pace counts; a long possession
// and a kick do not.
TEST(Series, ABriefTouchThatLeavesTheBallFreeIsPushedAwayAKickAndAPossessionAreNot) {
  auto recorded = wire::LogReader::open(testing::recorded_match(40));
  ASSERT_TRUE(recorded.ok());
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("midsize-pushed-" + std::to_string(::getpid()) + ".mslog")).string();
  {
    auto w = wire::LogWriter::create(path, recorded->header());
    ASSERT_TRUE(w.ok()) << w.error().message();
    double ball_speed = 0;
    for (int cycle = 0; cycle < 100; ++cycle) {
      const double t = 0.05 * cycle;
      // robot 0 (team 0) bumps the ball at 0.55 s; robot 1 (team 1) holds it from
      // 1.5 to 2.5 s; robot 0 kicks it at 3.5 s
      const bool bump = cycle == 11 || cycle == 12, held = cycle >= 30 && cycle <= 50, kick = cycle == 70;
      if (bump) ball_speed = 0.8;
      if (kick) ball_speed = 6.0;
      if (held) ball_speed = 0.5;
      v1::LogRecord r;
      v1::WorldFrame* f = r.mutable_world()->mutable_frame();
      f->set_cycle(static_cast<std::uint64_t>(cycle));
      f->set_sim_time_s(t);
      f->set_state(v1::GAME_STATE_RUNNING);
      f->mutable_referee()->set_play(v1::PLAY_STATE_RUNNING);
      f->mutable_ball()->mutable_velocity()->set_y(ball_speed);
      for (int k = 0; k < 2; ++k) {
        v1::RobotStateMsg* robot = f->add_robots();
        robot->set_team(static_cast<std::uint32_t>(k));
        robot->set_number(1);
        robot->set_touching_ball(k == 0 ? bump || kick : held);
      }
      ASSERT_TRUE((*w)->write(r));
    }
    (*w)->close();
  }
  auto log = wire::LogReader::open(path);
  ASSERT_TRUE(log.ok()) << log.error().message();
  const replay::MatchEvaluation e = replay::evaluate(*log);
  const MatchFigures f = match_figures(*log, e, 1);
  EXPECT_EQ(f.pushed_away[0], 1) << "the bump; the kick is faster than a push";
  EXPECT_EQ(f.pushed_away[1], 0) << "a second's possession is a ball won, not pushed away";
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace midsize::experiments
