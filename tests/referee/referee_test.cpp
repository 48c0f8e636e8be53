#include "midsize/referee/referee.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "match_fixtures.hpp"

namespace ms = midsize::sim;
namespace mr = midsize::referee;
using midsize::test::load_or_fail;
using midsize::test::match_yaml;
using mr::Command;

namespace {

// two robots a side, parked well away from the centre and from each other
const char* kTeamA =
    "[{number: 1, type: agilo, start: [-3, 2, 0]}, {number: 2, type: sparrow, start: [-6, -3, 0]}]";
const char* kTeamB =
    "[{number: 1, type: sparrow, start: [3, -2, 180]}, {number: 2, type: agilo, start: [6, 3, "
    "180]}]";

constexpr ms::RobotId kA1{0}, kA2{1}, kB1{2}, kB2{3};

/// One control cycle with the referee judging every physics step, as
/// match::MatchCore steps it (the referee is the unit under test here).
void advance_refereed(ms::Simulation& sim, mr::Referee& ref) {
  for (int k = 0; k < sim.model().rates.steps_per_cycle(); ++k) {
    sim.step();
    ref.after_step(sim);
  }
  sim.close_cycle();
}

/// A match stepped in-process with the referee watching every step.
struct Refereed {
  explicit Refereed(const std::string& referee_yaml, const char* team_a = kTeamA,
                    const char* team_b = kTeamB)
      : model(load_or_fail(match_yaml(
            team_a, team_b,
            std::string(midsize::test::kExactPerception) + "referee: {" + referee_yaml + "}\n"))),
        sim(model),
        ref(model) {}

  void run(double seconds) {
    const int cycles = static_cast<int>(seconds / model.rates.control_cycle_s + 0.5);
    for (int k = 0; k < cycles; ++k) {
      for (std::size_t r = 0; r < model.robots.size(); ++r) {
        sim.submit(model.robots[r].id, commands[r]);
      }
      advance_refereed(sim, ref);
      for (mr::Event& e : ref.take_events()) log.push_back(std::move(e));
    }
  }

  /// Runs until the referee's play state is `play` (or the time is up).
  bool run_until(mr::Play play, double max_s) {
    for (double t = 0.0; t < max_s; t += model.rates.control_cycle_s) {
      if (ref.state().play == play) return true;
      run(model.rates.control_cycle_s);
    }
    return ref.state().play == play;
  }

  /// Runs until the referee has given `c` (or the time is up).
  bool run_until_event(Command c, double max_s) {
    for (double t = 0.0; t < max_s && find(c) == nullptr; t += model.rates.control_cycle_s) {
      run(model.rates.control_cycle_s);
    }
    return find(c) != nullptr;
  }

  /// The first event with this command from index `from` on; nullptr if none.
  const mr::Event* find(Command c, std::size_t from = 0) const {
    for (std::size_t k = from; k < log.size(); ++k) {
      if (log[k].command == c) return &log[k];
    }
    return nullptr;
  }

  std::string log_text() const {
    std::string s;
    for (const mr::Event& e : log) {
      s += std::to_string(e.time_s) + " " + std::string(mr::command_name(e.command)) + " team " +
           std::to_string(e.team) + (e.proposal ? " (proposal)" : "") + ": " + e.reason + "\n";
    }
    return s;
  }

  /// Kick-off taken care of: the half runs (no robot moves, so play goes on
  /// after the kick time-out).
  void to_running_play() {
    ref.start(sim);
    ASSERT_TRUE(run_until(mr::Play::kRunning, 20.0)) << log_text();
    log.clear();
  }

  void place(ms::RobotId id, double x, double y, double heading_deg) {
    sim.place_robot(id, {x, y, heading_deg * std::numbers::pi / 180.0});
  }

  /// Ball resting against the front of the robot.
  void ball_at_front(ms::RobotId id) {
    const ms::RobotState& r = sim.state().robots[id.value];
    const ms::RobotTypeDef& t = model.type_of(id);
    const ms::Vec2 h = ms::heading_vector(r.pose.theta);
    sim.place_ball(r.pose.position() + (0.5 * t.length_m + model.ball.radius_m + 0.002) * h);
  }

  /// The operator stops play, puts the ball at `ball` and announces a set piece there.
  void announce(Command c, int team, ms::Vec2 ball) {
    ASSERT_FALSE(ref.manual(sim, Command::kStop, mr::kBothTeams));
    sim.place_ball(ball);
    ASSERT_FALSE(ref.manual(sim, c, team));
  }

  /// The robot at (x, y, heading) kicks the ball from its front, then stands still for 2 s.
  void kick_from(ms::RobotId id, double x, double y, double heading_deg) {
    place(id, x, y, heading_deg);
    ball_at_front(id);
    run(0.2);
    commands[id.value].kick_speed_mps = 3.0;
    run(0.2);
    commands[id.value] = {};
    run(2.0);
  }

  ms::MatchModel model;
  ms::Simulation sim;
  mr::Referee ref;
  std::vector<ms::Command> commands = std::vector<ms::Command>(4);
  std::vector<mr::Event> log;
};

const char* kQuick = "restart_delay_s: 0.5, prepare_timeout_s: 2, kick_timeout_s: 1";

double half_length(const Refereed& m) { return m.model.field.half_length(); }
double half_width(const Refereed& m) { return m.model.field.half_width(); }

}  // namespace

TEST(RefereeFlow, FirstHalfStartsWithASeededCoinTossKickoff) {
  int kicks[2] = {0, 0};
  for (int seed = 1; seed <= 8; ++seed) {
    ms::MatchModel model = load_or_fail(match_yaml(kTeamA, kTeamB));
    model.seed = static_cast<std::uint64_t>(seed);
    ms::Simulation sim(model);
    mr::Referee ref(model);
    ref.start(sim);
    for (int k = 0; k < 40; ++k) advance_refereed(sim, ref);
    const std::vector<mr::Event> ev = ref.take_events();
    ASSERT_GE(ev.size(), 3u);
    EXPECT_EQ(ev[0].command, Command::kFirstHalf);
    EXPECT_EQ(ev[1].command, Command::kKickoff);
    ASSERT_TRUE(ev[1].team == 0 || ev[1].team == 1);
    EXPECT_TRUE(ev[1].has_position);
    EXPECT_DOUBLE_EQ(ev[1].position.x, 0.0);
    EXPECT_DOUBLE_EQ(ev[1].position.y, 0.0);
    EXPECT_EQ(ev[2].command, Command::kStart) << ev[2].reason;
    EXPECT_EQ(ev[2].reason, "every robot keeps its distance");
    ++kicks[ev[1].team];
    // the same seed tosses the same way
    mr::Referee again(model);
    ms::Simulation sim2(model);
    again.start(sim2);
    for (int k = 0; k < 40; ++k) advance_refereed(sim2, again);
    EXPECT_EQ(again.take_events()[1].team, ev[1].team);
  }
  EXPECT_GT(kicks[0], 0);
  EXPECT_GT(kicks[1], 0);
}

TEST(RefereeFlow, HalfTimeThenSecondHalfKickedOffByTheOtherTeam) {
  Refereed m("half_duration_s: 4, half_time_break_s: 1, restart_delay_s: 0.5, kick_timeout_s: 1");
  m.ref.start(m.sim);
  m.run(10.5);
  const mr::Event* first_kick = m.find(Command::kKickoff);
  const mr::Event* half = m.find(Command::kHalfTime);
  const mr::Event* second = m.find(Command::kSecondHalf);
  ASSERT_TRUE(first_kick && half && second) << m.log_text();
  EXPECT_NEAR(half->time_s, 4.0, 0.011);
  EXPECT_NEAR(second->time_s, 5.0, 0.011);
  const mr::Event* second_kick =
      m.find(Command::kKickoff, static_cast<std::size_t>(second - &m.log[0]));
  ASSERT_NE(second_kick, nullptr) << m.log_text();
  EXPECT_EQ(second_kick->team, 1 - first_kick->team);
  const mr::Event* end = m.find(Command::kEndGame);
  ASSERT_NE(end, nullptr) << m.log_text();
  EXPECT_NEAR(end->time_s, 9.0, 0.011);
  ASSERT_NE(m.find(Command::kGameOver), nullptr);
  EXPECT_TRUE(m.ref.game_over());
}

TEST(RefereeGoals, BallWhollyOverTheLineBetweenThePostsScores) {
  Refereed m(kQuick);
  m.to_running_play();
  const double r = m.model.ball.radius_m;
  m.sim.place_ball({half_length(m) + r + 0.02, 0.3}, {1.0, 0.0});
  m.run(0.2);
  const mr::Event* goal = m.find(Command::kGoal);
  ASSERT_NE(goal, nullptr) << m.log_text();
  EXPECT_EQ(goal->team, 0);  // team 0 attacks the +x goal
  EXPECT_EQ(m.ref.state().score[0], 1);
  EXPECT_EQ(m.ref.state().score[1], 0);
  ASSERT_NE(m.find(Command::kStop), nullptr);
  m.run(1.0);
  const mr::Event* kick = m.find(Command::kKickoff);
  ASSERT_NE(kick, nullptr) << m.log_text();
  EXPECT_EQ(kick->team, 1);  // the team that conceded
  EXPECT_NEAR(m.sim.state().ball.position.x, 0.0, 1e-9);
  EXPECT_NEAR(m.sim.state().ball.position.y, 0.0, 1e-9);
}

TEST(RefereeGoals, BallOnTheLineIsNotOut) {
  Refereed m(kQuick);
  m.to_running_play();
  const double r = m.model.ball.radius_m;
  m.sim.place_ball({half_length(m) + r - 0.01, 0.0});  // part of it still above the goal line
  m.run(1.0);
  m.sim.place_ball({0.0, half_width(m) + r - 0.01});  // and on the touch line
  m.run(1.0);
  EXPECT_TRUE(m.log.empty()) << m.log_text();
  EXPECT_EQ(m.ref.state().play, mr::Play::kRunning);
}

TEST(RefereeOut, TouchLineGivesAThrowInToTheOtherTeamWhereTheBallLeft) {
  Refereed m(kQuick);
  m.to_running_play();
  m.kick_from(kA1, 1.0, half_width(m) - 1.0, 90.0);
  const mr::Event* stop = m.find(Command::kStop);
  const mr::Event* throwin = m.find(Command::kThrowin);
  ASSERT_TRUE(stop && throwin) << m.log_text();
  EXPECT_EQ(throwin->team, 1);
  EXPECT_NEAR(throwin->position.y, half_width(m), 1e-9);
  EXPECT_NEAR(throwin->position.x, 1.0, 0.15);
  EXPECT_NE(stop->reason.find("last touched by a 1"), std::string::npos) << stop->reason;
}

TEST(RefereeOut, GoalLineAfterAnAttackerIsAGoalKick) {
  Refereed m(kQuick);
  m.to_running_play();
  m.kick_from(kA1, half_length(m) - 1.5, 3.0, 0.0);
  const mr::Event* kick = m.find(Command::kGoalkick);
  ASSERT_NE(kick, nullptr) << m.log_text();
  EXPECT_EQ(kick->team, 1);  // the defending team
  EXPECT_GT(kick->position.x, 0.0);
  EXPECT_EQ(m.find(Command::kCorner), nullptr);
}

TEST(RefereeOut, GoalLineAfterADefenderIsACorner) {
  Refereed m(kQuick);
  m.to_running_play();
  m.kick_from(kB1, half_length(m) - 1.5, -3.0, 0.0);  // team 1 plays into its own goal line
  const mr::Event* corner = m.find(Command::kCorner);
  ASSERT_NE(corner, nullptr) << m.log_text();
  EXPECT_EQ(corner->team, 0);
  EXPECT_GT(corner->position.x, half_length(m) - 0.75);
  EXPECT_LT(corner->position.y, -(half_width(m) - 0.75));
}

TEST(RefereeOut, BothTeamsTouchingInTheExitStepGiveADroppedBallInside) {
  Refereed m(kQuick);
  m.to_running_play();
  const double r = m.model.ball.radius_m;
  const double y = half_width(m) + r - 0.004;
  const double ha = 0.5 * m.model.type_of(kA1).length_m;
  const double hb = 0.5 * m.model.type_of(kB1).length_m;
  // the ball squeezed between two opponents, rolling out over the touch line
  m.place(kA1, -(ha + r + 0.001), y, 0.0);
  m.place(kB1, hb + r + 0.001, y, 180.0);
  m.commands[0].v_mps = 0.3;
  m.commands[2].v_mps = 0.3;
  m.sim.place_ball({0.0, y}, {0.0, 0.6});
  m.run(1.0);
  const mr::Event* drop = m.find(Command::kDropBall);
  ASSERT_NE(drop, nullptr) << m.log_text();
  EXPECT_EQ(drop->team, mr::kBothTeams);
  EXPECT_NEAR(drop->position.y, half_width(m) - 1.0, 1e-9);
  EXPECT_NE(m.find(Command::kStop)->reason.find("both teams"), std::string::npos);
}

TEST(RefereeSetPieces, DirectGoalFromASetPieceIsAGoalKick) {
  Refereed m(kQuick);
  m.to_running_play();
  m.announce(Command::kFreekick, 0, {half_length(m) - 4.0, 0.0});
  // the kicker right behind the ball, facing the goal; everyone else far away
  const double ha = 0.5 * m.model.type_of(kA1).length_m;
  m.place(kA1, half_length(m) - 4.0 - ha - m.model.ball.radius_m - 0.002, 0.0, 0.0);
  m.place(kB1, -3.0, -2.0, 0.0);
  m.place(kB2, -6.0, 3.0, 0.0);
  ASSERT_TRUE(m.run_until_event(Command::kStart, 3.0)) << m.log_text();
  m.commands[0].kick_speed_mps = 6.0;
  m.run(0.2);
  m.commands[0] = {};
  m.run(2.0);
  const mr::Event* kick = m.find(Command::kGoalkick);
  ASSERT_NE(kick, nullptr) << m.log_text();
  EXPECT_EQ(kick->team, 1);
  EXPECT_EQ(m.find(Command::kGoal), nullptr);
  EXPECT_EQ(m.ref.state().score[0], 0);
  const mr::Event* stop = m.find(Command::kStop, 1);  // after the operator's own STOP
  ASSERT_NE(stop, nullptr);
  EXPECT_NE(stop->reason.find("without a touch by a second attacker"), std::string::npos)
      << m.log_text();
}

TEST(RefereeSetPieces, OneDefenderInItsOwnPenaltyAreaIsExempt) {
  Refereed m(kQuick);
  m.to_running_play();
  ASSERT_FALSE(m.ref.manual(m.sim, Command::kStop, mr::kBothTeams));
  const double hl = half_length(m);
  m.sim.place_ball({hl - 2.5, 1.5});
  ASSERT_FALSE(m.ref.manual(m.sim, Command::kFreekick, 0));
  m.place(kA1, hl - 3.2, 1.5, 0.0);  // the kicker
  m.place(kA2, -3.0, 0.0, 0.0);
  m.place(kB1, hl - 0.5, 0.5, 180.0);  // the goalie, 2.2 m away, inside its penalty area
  m.place(kB2, -6.0, 3.0, 0.0);
  EXPECT_EQ(m.ref.distance_violation(m.sim.state()), std::nullopt);
  // a second defender in the area is not exempt
  m.place(kB2, hl - 1.0, 2.5, 180.0);
  const auto v = m.ref.distance_violation(m.sim.state());
  ASSERT_TRUE(v);
  EXPECT_NE(v->find("b 2"), std::string::npos) << *v;
  EXPECT_NE(v->find("opponents need 3.00 m"), std::string::npos) << *v;
  // so START waits and an operator's START is refused with the reason
  const auto refusal = m.ref.manual(m.sim, Command::kStart, mr::kBothTeams);
  ASSERT_TRUE(refusal);
  EXPECT_NE(refusal->find("waits for the distances"), std::string::npos) << *refusal;
  EXPECT_NE(refusal->find("b 2"), std::string::npos) << *refusal;
  m.place(kB2, -6.0, 3.0, 0.0);
  m.run(0.1);
  EXPECT_EQ(m.ref.state().play, mr::Play::kReady) << m.log_text();
}

TEST(RefereeSetPieces, NoKickWithinTheTimeoutPlaysOn) {
  Refereed m("restart_delay_s: 0.5, kick_timeout_s: 7");
  m.ref.start(m.sim);
  ASSERT_TRUE(m.run_until(mr::Play::kReady, 3.0)) << m.log_text();
  const double started = m.sim.state().time_s;
  ASSERT_TRUE(m.run_until(mr::Play::kRunning, 10.0));
  EXPECT_NEAR(m.sim.state().time_s - started, 7.0, 0.06);
  EXPECT_NE(m.log.back().reason.find("play on"), std::string::npos) << m.log_text();
}

TEST(RefereeSetPieces, TimeRunningOutDuringASetPieceEndsTheHalf) {
  Refereed m("half_duration_s: 6, restart_delay_s: 0.5, prepare_timeout_s: 5, kick_timeout_s: 1");
  m.to_running_play();
  ASSERT_FALSE(m.ref.manual(m.sim, Command::kStop, mr::kBothTeams));
  ASSERT_FALSE(m.ref.manual(m.sim, Command::kThrowin, 1));
  m.place(kA1, m.ref.state().designated_position.x + 0.5, m.ref.state().designated_position.y - 0.5,
          0.0);  // an opponent too close: the throw-in waits
  m.run(6.0);
  const mr::Event* half = m.find(Command::kHalfTime);
  ASSERT_NE(half, nullptr) << m.log_text();
  EXPECT_NE(half->reason.find("the THROWIN is dropped"), std::string::npos) << half->reason;
  EXPECT_EQ(m.find(Command::kStart), nullptr);
  EXPECT_EQ(m.ref.state().phase, mr::Phase::kHalfTime);
}

TEST(RefereeStuck, NoProgressOfTheBallGivesADroppedBall) {
  Refereed m(std::string(kQuick) + ", stuck_time_s: 3");
  m.to_running_play();
  m.sim.place_ball({1.0, 1.0});
  m.run(2.5);
  EXPECT_EQ(m.find(Command::kStop), nullptr) << m.log_text();
  m.run(1.5);
  const mr::Event* drop = m.find(Command::kDropBall);
  ASSERT_NE(drop, nullptr) << m.log_text();
  EXPECT_NEAR(drop->position.x, 1.0, 1e-6);
  EXPECT_NEAR(drop->position.y, 1.0, 1e-6);
  EXPECT_NE(m.find(Command::kStop)->reason.find("game stuck"), std::string::npos);
}

TEST(RefereeHolding, DribblingBeyondThreeMetresGivesAFreeKickToTheOpponents) {
  Refereed m(kQuick);
  m.to_running_play();
  m.place(kA1, -4.0, 0.0, 0.0);
  m.place(kA2, -6.0, -4.0, 0.0);
  m.ball_at_front(kA1);  // an AGILO's rail keeps the ball while it drives
  m.commands[0].v_mps = 1.0;
  m.run(5.0);
  const mr::Event* free = m.find(Command::kFreekick);
  ASSERT_NE(free, nullptr) << m.log_text();
  EXPECT_EQ(free->team, 1);
  EXPECT_NE(m.find(Command::kStop)->reason.find("ball holding: a 1"), std::string::npos)
      << m.log_text();
}

TEST(RefereeManual, ContradictoryCommandsAreRefusedWithTheReason) {
  Refereed m(kQuick);
  m.to_running_play();
  auto refusal = m.ref.manual(m.sim, Command::kCorner, 0);
  ASSERT_TRUE(refusal);
  EXPECT_EQ(*refusal, "CORNER refused: play is running; send STOP first");
  refusal = m.ref.manual(m.sim, Command::kSubgoal, 1);
  ASSERT_TRUE(refusal);
  EXPECT_EQ(*refusal, "SUBGOAL refused: b has no goal to take back");
  refusal = m.ref.manual(m.sim, Command::kKickoff, mr::kBothTeams);
  ASSERT_TRUE(refusal);
  EXPECT_EQ(*refusal, "KICKOFF needs a target team (0 or 1)");
  refusal = m.ref.manual(m.sim, Command::kSecondHalf, mr::kBothTeams);
  ASSERT_TRUE(refusal);
  EXPECT_NE(refusal->find("only at half time"), std::string::npos);
  EXPECT_FALSE(m.ref.manual(m.sim, Command::kGoal, 1));
  EXPECT_EQ(m.ref.state().score[1], 1);
  EXPECT_FALSE(m.ref.manual(m.sim, Command::kSubgoal, 1));
  EXPECT_EQ(m.ref.state().score[1], 0);
}

TEST(RefereePassive, ProposesWithoutActing) {
  Refereed m("mode: passive");
  m.ref.start(m.sim);
  EXPECT_EQ(m.ref.state().play, mr::Play::kRunning);
  const double r = m.model.ball.radius_m;
  const ms::Vec2 out{0.0, half_width(m) + r + 0.05};
  m.sim.place_ball(out);
  m.ref.take_events();  // FIRST_HALF and START: the operator's to give from here on
  m.run(1.0);
  ASSERT_FALSE(m.log.empty());
  for (const mr::Event& e : m.log) EXPECT_TRUE(e.proposal) << e.reason;
  EXPECT_EQ(m.log.size(), 1u) << m.log_text();      // proposed once, not every step
  EXPECT_EQ(m.log[0].command, Command::kDropBall);  // nobody touched it
  EXPECT_EQ(m.ref.state().play, mr::Play::kRunning);
  EXPECT_NEAR(m.sim.state().ball.position.y, out.y, 1e-6);  // not placed
}

TEST(RefereeNames, RefBoxNamesRoundTrip) {
  for (Command c : {Command::kStart, Command::kStop, Command::kDropBall, Command::kKickoff,
                    Command::kGameOver, Command::kSubgoal, Command::kRedCard}) {
    EXPECT_EQ(mr::command_from_name(mr::command_name(c)), c);
  }
  EXPECT_EQ(mr::command_from_name("GAME_OVER"), Command::kGameOver);
  EXPECT_EQ(mr::command_from_name("KICK_OFF"), std::nullopt);
}

TEST(RefereeSetPieces, PrepareTimeoutStartsAnywayAndNamesWhoWasTooClose) {
  Refereed m("restart_delay_s: 0.5, prepare_timeout_s: 2, kick_timeout_s: 1");
  m.place(kB1, 1.0, 0.5, 180.0);  // an opponent 1.1 m from the kick-off spot, and it stays there
  m.ref.start(m.sim);
  ASSERT_TRUE(m.run_until_event(Command::kStart, 4.0)) << m.log_text();
  const mr::Event* kick = m.find(Command::kKickoff);
  const mr::Event* start = m.find(Command::kStart);
  ASSERT_TRUE(kick && start);
  EXPECT_NEAR(start->time_s - kick->time_s, 2.0, 0.011);
  EXPECT_NE(start->reason.find("prepare time over"), std::string::npos) << start->reason;
  EXPECT_NE(start->reason.find("b 1"), std::string::npos) << start->reason;
}

TEST(RefereeSetPieces, KickoffNeedsEveryRobotInItsOwnHalf) {
  Refereed m(kQuick);
  m.place(kB2, -1.0, 4.0, 0.0);  // team 1 defends +x: this robot is in the other half
  m.ref.start(m.sim);
  m.run(0.6);
  const auto v = m.ref.distance_violation(m.sim.state());
  ASSERT_TRUE(v);
  EXPECT_NE(v->find("not in its own half"), std::string::npos) << *v;
  m.place(kB2, 6.0, 3.0, 180.0);
  EXPECT_EQ(m.ref.distance_violation(m.sim.state()), std::nullopt);
}

TEST(RefereeSetPieces, TheKickerTouchingAgainBeforeHalfAMetreIsAFreeKickForTheOpponents) {
  Refereed m(kQuick);
  m.to_running_play();
  m.announce(Command::kFreekick, 0, {-2.0, 0.0});
  const double ha = 0.5 * m.model.type_of(kA1).length_m;
  m.place(kA1, -2.0 - ha - m.model.ball.radius_m - 0.05, 0.0, 0.0);  // 5 cm behind the ball
  m.place(kB1, 3.0, -2.0, 180.0);
  ASSERT_TRUE(m.run_until_event(Command::kStart, 2.0)) << m.log_text();
  // tap the ball with a soft kick (a nudge with the plate would leave it in
  // the AGILO's gripping rollers) and drive into it again within 0.5 m
  m.commands[0].kick_speed_mps = 0.4;
  m.run(0.1);
  m.commands[0].kick_speed_mps = 0;
  m.run(0.2);
  m.commands[0].v_mps = 0.8;
  m.run(1.0);
  m.commands[0] = {};
  m.run(1.0);
  const mr::Event* free = m.find(Command::kFreekick, 2);  // after the operator's own
  ASSERT_NE(free, nullptr) << m.log_text();
  EXPECT_EQ(free->team, 1);
  const mr::Event* stop = m.find(Command::kStop, 1);
  ASSERT_NE(stop, nullptr);
  EXPECT_NE(stop->reason.find("touched the ball again before it travelled 0.50 m"),
            std::string::npos)
      << m.log_text();
}

TEST(RefereeSetPieces, ADroppedBallWaitsUntilEveryRobotIsAMetreAway) {
  Refereed m(kQuick);
  m.to_running_play();
  m.announce(Command::kDropBall, mr::kBothTeams, {0.0, 0.0});
  m.place(kA1, -0.8, 0.0, 0.0);
  auto v = m.ref.distance_violation(m.sim.state());
  ASSERT_TRUE(v);
  EXPECT_NE(v->find("from the dropped ball (needs 1.00 m)"), std::string::npos) << *v;
  m.place(kA1, -1.2, 0.0, 0.0);
  EXPECT_EQ(m.ref.distance_violation(m.sim.state()), std::nullopt);
  m.run(0.1);
  EXPECT_NE(m.find(Command::kStart), nullptr) << m.log_text();
}

TEST(RefereeGoals, AGoalCountsAfterASecondAttackerTouchedTheBall) {
  Refereed m(kQuick);
  m.to_running_play();
  ASSERT_FALSE(m.ref.manual(m.sim, Command::kStop, mr::kBothTeams));
  const double hl = half_length(m);
  m.sim.place_ball({hl - 4.0, 0.0});
  ASSERT_FALSE(m.ref.manual(m.sim, Command::kFreekick, 0));
  const double ha = 0.5 * m.model.type_of(kA1).length_m;
  const double r = m.model.ball.radius_m;
  m.place(kA1, hl - 4.0 - ha - r - 0.002, 0.0, 0.0);
  m.place(kA2, hl - 1.6, 0.0, 90.0);  // a teammate 2.4 m ahead, across the ball's path
  m.place(kB1, -3.0, -2.0, 0.0);
  m.place(kB2, -6.0, 3.0, 0.0);
  ASSERT_TRUE(m.run_until_event(Command::kStart, 3.0)) << m.log_text();
  m.commands[0].kick_speed_mps = 6.0;
  m.run(0.2);
  m.commands[0] = {};
  m.run(0.6);
  ASSERT_EQ(m.sim.state().ball.last_touch_robot, kA2) << "the pass did not reach a 2";
  // the teammate touched it; then the ball goes over the line between the posts
  m.sim.place_ball({hl + r + 0.05, 0.0}, {1.0, 0.0});
  m.run(0.2);
  const mr::Event* goal = m.find(Command::kGoal);
  ASSERT_NE(goal, nullptr) << m.log_text();
  EXPECT_EQ(goal->team, 0);
  EXPECT_EQ(m.ref.state().score[0], 1);
}

TEST(RefereeModes, OffLeavesTheMatchToTheOperator) {
  Refereed m("mode: off");
  m.ref.start(m.sim);
  const double r = m.model.ball.radius_m;
  m.sim.place_ball({half_length(m) + r + 0.05, 0.0});  // in the goal: nobody decides
  m.ref.take_events();
  m.run(1.0);
  EXPECT_TRUE(m.log.empty()) << m.log_text();
  EXPECT_FALSE(m.ref.manual(m.sim, Command::kStop, mr::kBothTeams));
  EXPECT_FALSE(m.ref.manual(m.sim, Command::kGoal, 0));
  EXPECT_EQ(m.ref.state().score[0], 1);
}
