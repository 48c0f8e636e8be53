// The radio payload, the belief state's use of it, and implicit
// coordination on common ground: unit tests on hand-made percepts.
#include <gtest/gtest.h>

#include "agent_fixtures.hpp"
#include "midsize/agents/belief.hpp"
#include "midsize/agents/radio.hpp"
#include "midsize/agents/team.hpp"

namespace ag = midsize::agents;
namespace v1 = midsize::v1;

namespace {

v1::Welcome welcome(std::uint32_t number) { return midsize::test::four_agilo_welcome(number); }

v1::Percept percept(double t, double x, double y, bool ball, double bx = 0, double by = 0) {
  v1::Percept p;
  p.set_sim_time_s(t);
  p.set_observed_time_s(t);
  p.mutable_own_pose()->set_x(x);
  p.mutable_own_pose()->set_y(y);
  p.set_ball_seen(ball);
  p.mutable_ball_position()->set_x(bx);
  p.mutable_ball_position()->set_y(by);
  return p;
}

v1::RadioMessage radio(const v1::SharedBelief& m, double sent) {
  v1::RadioMessage r;
  r.set_sender_number(m.sender());
  r.set_sequence(m.sequence());
  r.set_send_time_s(sent);
  r.set_payload(ag::encode(m));
  return r;
}

}  // namespace

TEST(Radio, AFullMessageFitsTheBudget) {
  ag::BeliefState b(welcome(2));
  v1::Percept p = percept(123.456, -4.987, 3.111, true, 4.9, -3.1);
  for (int k = 0; k < 5; ++k) {
    v1::SeenRobot* o = p.add_opponents();
    o->mutable_position()->set_x(-4.5 + 2.1 * k);
    o->mutable_position()->set_y(k % 2 ? 2.9 : -2.9);
  }
  p.set_odometry_v_mps(-1.6);
  b.update(p);
  v1::SharedBelief m = b.to_shared();
  m.set_sequence(4000000);
  m.set_intention(v1::INTENTION_APPROACH_BALL);
  m.set_session_ms(3'600'000);
  for (int k = 0; k < 4; ++k) m.add_approach_times_ms(3'600'000);  // the longest plausible times
  ASSERT_TRUE(m.has_ball());
  ASSERT_EQ(m.opponents_size(), 4);
  EXPECT_LE(ag::encode(m).size(), ag::kSharedBeliefBudgetBytes);
}

TEST(Radio, GarbageWrongSendersAndStaleMessagesAreIgnoredAndCounted) {
  ag::RadioInbox inbox({1, 3, 4}, 1.0);
  ag::BeliefState b(welcome(3));
  b.update(percept(10.0, -3, 0, false));
  v1::SharedBelief m = b.to_shared();
  m.set_sequence(7);
  v1::RadioMessage garbage = radio(m, 10.0);
  garbage.set_payload("\xff\xff\xff not a belief");
  EXPECT_FALSE(inbox.accept(garbage, 10.0));
  v1::RadioMessage impostor = radio(m, 10.0);
  impostor.set_sender_number(4);  // the payload says 3
  EXPECT_FALSE(inbox.accept(impostor, 10.0));
  v1::SharedBelief far = m;
  far.mutable_pose()->set_x_mm(9'000'000);
  EXPECT_FALSE(inbox.accept(radio(far, 10.0), 10.0));
  v1::SharedBelief slow = m;
  slow.add_approach_times_ms(3'600'001);  // over an hour to the ball
  EXPECT_FALSE(inbox.accept(radio(slow, 10.0), 10.0));
  v1::SharedBelief many = m;
  for (int k = 0; k < 5; ++k) many.add_approach_times_ms(1000);  // one more than there are models
  EXPECT_FALSE(inbox.accept(radio(many, 10.0), 10.0));
  EXPECT_EQ(inbox.counters().garbage, 5u);
  EXPECT_TRUE(inbox.accept(radio(m, 10.0), 10.0));
  EXPECT_FALSE(inbox.accept(radio(m, 10.0), 10.05));  // repeated sequence
  v1::SharedBelief old = m;
  old.set_sequence(8);
  EXPECT_FALSE(inbox.accept(radio(old, 10.0), 12.0));  // stamp 2 s old
  EXPECT_EQ(inbox.counters().stale, 2u);
  EXPECT_EQ(inbox.counters().accepted, 1u);
}

TEST(Belief, ATeammateHeardIsKnownUntilItsMessagesStop) {
  ag::BeliefState me(welcome(1)), mate(welcome(2));
  mate.update(percept(5.0, 2.0, 1.0, true, 3.0, 1.0));
  v1::SharedBelief m = mate.to_shared();
  m.set_sequence(1);
  me.update(percept(5.05, -4.0, 0.0, false));
  EXPECT_TRUE(me.teammates().empty());
  EXPECT_FALSE(me.ball_known());
  me.hear(m, 5.0);
  ASSERT_EQ(me.teammates().size(), 1u);
  EXPECT_NEAR(me.teammates()[0].point.position.x(), 2.0, 0.05);
  EXPECT_TRUE(me.ball_known());  // the teammate's fresh sight of the ball
  EXPECT_NEAR(me.ball().position.x(), 3.0, 0.1);
  me.update(percept(6.5, -4.0, 0.0, false));  // radio silent for 1.5 s
  EXPECT_TRUE(me.teammates().empty());
}

TEST(Belief, OwnSensorsAloneGiveThePoseAndTheBall) {
  ag::BeliefState me(welcome(2));
  for (int k = 0; k < 40; ++k) me.update(percept(k * 0.05, 1.0, -1.0, true, 2.0, 0.5));
  EXPECT_NEAR(me.own_pose().x(), 1.0, 0.01);
  EXPECT_NEAR(me.own_pose().y(), -1.0, 0.01);
  ASSERT_TRUE(me.ball_known());
  EXPECT_NEAR(me.ball().position.x(), 2.0, 0.02);
  EXPECT_NEAR(me.ball().position.y(), 0.5, 0.02);
}

TEST(Belief, ABallThatShouldBeInViewButIsNotSeenIsForgotten) {
  ag::BeliefState me(welcome(2));
  me.update(percept(0.0, 0.0, 0.0, true, 2.0, 0.0));  // ahead, 2 m
  EXPECT_TRUE(me.ball_known());
  for (int k = 1; k <= 4; ++k) me.update(percept(k * 0.05, 0.0, 0.0, false));
  EXPECT_FALSE(me.ball_known());
}

// A ball believed to roll on out of sight stops at the barrier; while the
// referee prepares a set piece the ball is where the referee holds it.
// The Welcome carries each robot's own camera: a match file that makes one
// robot blind must not leave its belief expecting to see the ball.
TEST(Belief, TheRobotsOwnCameraFromTheWelcomeOverridesItsTypes) {
  v1::Welcome w = welcome(2);
  w.mutable_match()->mutable_robots(1)->set_fov_deg(0);  // robot 2: blind
  ag::BeliefState me(w);
  me.update(percept(0.0, 0.0, 0.0, true, 2.0, 0.0));
  for (int k = 1; k <= 4; ++k) me.update(percept(k * 0.05, 0.0, 0.0, false));
  EXPECT_TRUE(me.ball_known()) << "a blind robot cannot tell that the ball is gone";
}

TEST(Coordination, ATeamWithoutAGoalieHasOnlyFieldPlayers) {
  v1::Welcome w = welcome(1);
  EXPECT_EQ(ag::Roster::of(w).goalie, 1u);
  EXPECT_EQ(ag::Roster::of(w).field_players().size(), 3u);
  w.mutable_match()->add_teams()->set_goalie(v1::GOALIE_RULE_NONE);
  const ag::Roster r = ag::Roster::of(w);
  EXPECT_EQ(r.goalie, 0u);
  EXPECT_EQ(r.field_players().size(), 4u);
}

TEST(Belief, TheBarrierStopsABallAndTheRefereesSpotPlacesIt) {
  ag::BeliefState me(welcome(2));
  for (int k = 0; k < 10; ++k)  // rolling towards +y at 2 m/s
    me.update(percept(k * 0.05, 0.0, 0.0, true, 1.5, 2.0 + 0.1 * k));
  for (int k = 10; k < 80; ++k) me.update(percept(k * 0.05, 0.0, 0.0, false));
  ASSERT_TRUE(me.ball_known());
  EXPECT_NEAR(me.ball().position.y(), 3.2 - 0.11, 1e-9);  // the fixture's field has no boundary
  EXPECT_EQ(me.ball().velocity.norm(), 0.0);
  v1::Percept p = percept(4.0, 0.0, 0.0, false);
  p.mutable_referee()->set_state(v1::GAME_STATE_RUNNING);
  p.mutable_referee()->set_play(v1::PLAY_STATE_PREPARING);
  p.mutable_referee()->mutable_designated_position()->set_x(-1.0);
  p.mutable_referee()->mutable_designated_position()->set_y(2.9);
  me.update(p);
  EXPECT_NEAR(me.ball().position.x(), -1.0, 1e-6);
  EXPECT_NEAR(me.ball().position.y(), 2.9, 1e-6);
  EXPECT_LT(me.ball().covariance.trace(), 0.01);
}

// Two robots of a team hear the same messages: they name the same interceptor.
TEST(Coordination, TeammatesOnCommonGroundAgreeAndTheFastestGoes) {
  const v1::Welcome w2 = welcome(2), w3 = welcome(3);
  const ag::Roster r2 = ag::Roster::of(w2), r3 = ag::Roster::of(w3);
  EXPECT_EQ(r2.goalie, 1u);
  ag::BeliefState b2(w2), b3(w3);
  ag::Coordinator c2(r2), c3(r3);
  b2.update(percept(1.0, 1.0, 0.0, true, 2.0, 0.0));  // 1 m from the ball
  b3.update(percept(1.0, -2.0, 1.0, true, 2.0, 0.0));
  std::vector<v1::SharedBelief> sent;
  for (ag::BeliefState* b : {&b2, &b3}) {
    v1::SharedBelief m = b->to_shared();
    m.set_sequence(1);
    sent.push_back(m);
  }
  c2.sent(sent[0], 1.0);
  c2.heard(sent[1], 1.0);
  c3.heard(sent[0], 1.0);
  c3.sent(sent[1], 1.0);
  b2.update(percept(1.05, 1.0, 0.0, true, 2.0, 0.0));
  b3.update(percept(1.05, -2.0, 1.0, false));  // robot 3 has lost sight of the ball
  const ag::Coordination k2 = c2.decide(b2), k3 = c3.decide(b3);
  EXPECT_FALSE(k2.common_ground);  // robot 4 is neither heard nor seen: not counted
  EXPECT_EQ(k2.interceptor, 2u);
  EXPECT_EQ(k3.interceptor, 2u);
  ASSERT_EQ(k2.times.size(), 2u);
  ASSERT_EQ(k3.times.size(), 2u);
  EXPECT_DOUBLE_EQ(k2.times[0].time_s, k3.times[0].time_s);
}

// The four strategies decide from what each is given (the seed's Fig. 7.12
// models): robot 2 is 4 m from the ball, teammate 3 half a metre.
TEST(Coordination, EachStrategyDecidesFromWhatItIsGiven) {
  const v1::Welcome w2 = welcome(2), w3 = welcome(3);
  const ag::Roster r2 = ag::Roster::of(w2), r3 = ag::Roster::of(w3);
  std::vector<std::shared_ptr<const ag::TeamTimeModels>> all;
  for (const std::string& name : ag::time_model_names()) {
    auto m = ag::TeamTimeModels::named(name, {"agilo"});
    ASSERT_TRUE(m) << m.error().message();
    all.push_back(std::make_shared<const ag::TeamTimeModels>(std::move(*m)));
  }
  const int analytic = 1;
  auto goes = [&](const ag::WouldGo& w, ag::Strategy s) {
    EXPECT_TRUE(w.judged & (1u << ag::WouldGo::bit(s, analytic)));
    return (w.go & (1u << ag::WouldGo::bit(s, analytic))) != 0;
  };
  auto seeing_three = [](v1::Percept p) {
    v1::SeenRobot* t = p.add_teammates();
    t->set_number(3);
    t->mutable_position()->set_x(1.5);
    t->mutable_position()->set_y(0.0);
    return p;
  };
  // heard, not seen: only the strategy without the radio thinks robot 2 the quickest
  {
    ag::BeliefState b2(w2), p2(w2), b3(w3);
    ag::Coordinator c2(r2), c3(r3);
    c2.set_all_time_models(all);
    c3.set_all_time_models(all);
    b3.update(percept(1.0, 1.5, 0.0, true, 2.0, 0.0));
    v1::SharedBelief m3 = b3.to_shared();
    m3.set_sequence(1);
    for (std::uint32_t ms : c3.own_times_ms(b3)) m3.add_approach_times_ms(ms);
    ASSERT_EQ(m3.approach_times_ms_size(), 4);
    for (double t : {1.0, 1.05}) {
      b2.update(percept(t, -2.0, 0.0, true, 2.0, 0.0));
      p2.update(percept(t, -2.0, 0.0, true, 2.0, 0.0));
      if (t == 1.0) {
        b2.hear(m3, 1.0);
        c2.heard(m3, 1.0);
      }
    }
    const ag::WouldGo w = c2.would_go({b2, p2}, {}, std::nullopt);
    EXPECT_FALSE(goes(w, ag::Strategy::kCommonGround));
    EXPECT_FALSE(goes(w, ag::Strategy::kExplicit));
    EXPECT_FALSE(goes(w, ag::Strategy::kImplicitSharedBelief));
    EXPECT_TRUE(goes(w, ag::Strategy::kImplicitNoComm));
    EXPECT_EQ(w.judged, 0xffffu);  // four strategies by four models, the learned one included
    c2.set_strategy(ag::Strategy::kImplicitNoComm);
    ag::Coordination acting = c2.assess(ag::Knowledge{b2, p2}, std::nullopt);
    c2.choose(acting);
    EXPECT_EQ(acting.interceptor, 2u);
  }
  // seen, never heard (past the radio timeout): the implicit strategies see
  // that robot 3 is nearer; explicit and common ground count on messages only
  {
    ag::BeliefState b2(w2), p2(w2);
    ag::Coordinator c2(r2);
    c2.set_all_time_models(all);
    for (double t : {2.0, 2.05}) {
      b2.update(seeing_three(percept(t, -2.0, 0.0, true, 2.0, 0.0)));
      p2.update(seeing_three(percept(t, -2.0, 0.0, true, 2.0, 0.0)));
    }
    const ag::WouldGo w = c2.would_go({b2, p2}, {}, std::nullopt);
    EXPECT_TRUE(goes(w, ag::Strategy::kCommonGround));
    EXPECT_TRUE(goes(w, ag::Strategy::kExplicit));
    EXPECT_FALSE(goes(w, ag::Strategy::kImplicitSharedBelief));
    EXPECT_FALSE(goes(w, ag::Strategy::kImplicitNoComm));
  }
  EXPECT_EQ(ag::strategy_named("implicit-shared-belief"), ag::Strategy::kImplicitSharedBelief);
  EXPECT_FALSE(ag::strategy_named("telepathy"));
}

TEST(Coordination, TheTieBreakKeepsTheCurrentInterceptorThenPrefersTheHigherNumber) {
  EXPECT_EQ(ag::choose_interceptor({{2, 1.00}, {3, 1.10}, {4, 2.0}}, 0.15), 3u);
  EXPECT_EQ(ag::choose_interceptor({{2, 1.00}, {3, 1.20}}, 0.15), 2u);
  EXPECT_EQ(ag::choose_interceptor({}, 0.15), 0u);
}

// A set piece's kicker may not go again at once: the next fastest goes, the
// kicker's time is still reported, and once it is free again the current
// interceptor keeps the ball while it is within the margin.
TEST(Coordination, AnExcludedPlayerIsJudgedButNotChosen) {
  const v1::Welcome w2 = welcome(2);
  const ag::Roster r2 = ag::Roster::of(w2);
  ag::Coordinator coordinator(r2);
  ag::Coordination c;
  c.ball_known = true;
  c.times = {{2, 1.0}, {3, 1.5}, {4, 3.0}};
  coordinator.choose(c, {2});
  EXPECT_EQ(c.interceptor, 3u);
  EXPECT_EQ(c.times.size(), 3u);
  c.times = {{2, 1.40}, {3, 1.50}, {4, 3.0}};  // 3 is within 0.15 s of 2: it keeps the ball
  coordinator.choose(c);
  EXPECT_EQ(c.interceptor, 3u);
  // on common ground 3 gives way once it has been beaten for ten decisions in a row
  c.times = {{2, 1.0}, {3, 1.5}, {4, 3.0}};
  for (int k = 1; k < 10; ++k) {
    coordinator.choose(c);
    EXPECT_EQ(c.interceptor, 3u) << k;
  }
  coordinator.choose(c);
  EXPECT_EQ(c.interceptor, 2u);
  c.times = {{2, 1.0}};
  coordinator.choose(c, {2});  // nobody may go
  EXPECT_EQ(c.interceptor, 0u);
}

// A learned model's prediction jumps; on common ground the team keeps its
// interceptor through a short jump, and the count starts again when the
// current one is the choice again. The implicit strategies choose afresh.
TEST(Coordination, OnCommonGroundTheInterceptorGivesWayOnlyOnceBeatenForHalfASecond) {
  const v1::Welcome w2 = welcome(2);
  const ag::Roster r2 = ag::Roster::of(w2);
  ag::Coordinator coordinator(r2);
  ag::Coordination c;
  c.ball_known = true;
  c.times = {{2, 1.0}, {3, 2.0}};
  coordinator.choose(c);
  EXPECT_EQ(c.interceptor, 2u);
  const std::vector<ag::Candidate> jumped = {{2, 3.0}, {3, 2.0}}, back = {{2, 1.0}, {3, 2.0}};
  for (int k = 0; k < 9; ++k) {
    c.times = jumped;
    coordinator.choose(c);
    EXPECT_EQ(c.interceptor, 2u) << k;
  }
  c.times = back;
  coordinator.choose(c);
  EXPECT_EQ(c.interceptor, 2u);
  c.times = jumped;  // a new count: one decision is not ten
  coordinator.choose(c);
  EXPECT_EQ(c.interceptor, 2u);
  coordinator.choose(c, {2});  // the current one may not go: the next at once
  EXPECT_EQ(c.interceptor, 3u);

  ag::Coordinator implicit(r2);
  implicit.set_strategy(ag::Strategy::kImplicitSharedBelief);
  c.times = back;
  implicit.choose(c);
  EXPECT_EQ(c.interceptor, 2u);
  c.times = jumped;
  implicit.choose(c);
  EXPECT_EQ(c.interceptor, 3u);
}

TEST(TeamPlay, RobotsKeepTheRefereesDistancesAndStandStillOnStop) {
  const v1::Welcome w = welcome(3);
  const ag::Roster roster = ag::Roster::of(w);
  ag::TeamPlay play(roster);
  v1::RefereeState ref;
  ref.set_state(v1::GAME_STATE_RUNNING);
  ref.set_phase(v1::MATCH_PHASE_FIRST_HALF);
  ref.set_play(v1::PLAY_STATE_PREPARING);
  ref.set_command(v1::REFEREE_COMMAND_FREEKICK);
  ref.set_target_team(1);  // the opponents' free kick
  ref.mutable_designated_position()->set_x(-2.0);
  ref.mutable_designated_position()->set_y(0.5);
  const ag::RefereeRules rules = ag::RefereeRules::of(ref, roster);
  EXPECT_FALSE(rules.may_kick);
  for (double x : {-2.0, -1.0, 0.5, -4.9}) {
    const Eigen::Vector2d p = play.legal({x, 0.5}, rules, false);
    EXPECT_GE((p - rules.spot).norm(), 3.0) << x;
    EXPECT_LE(std::abs(p.x()), 5.2);
    EXPECT_LE(std::abs(p.y()), 3.2);
  }
  ref.set_play(v1::PLAY_STATE_STOPPED);
  ag::BeliefState b(w);
  b.update(percept(3.0, -1.0, 0.0, true, 0.0, 0.0));
  ag::Coordination c;
  const ag::Plan plan = play.plan(b, ref, c);
  EXPECT_TRUE(plan.rules.stand_still);
  EXPECT_EQ(plan.intention, v1::INTENTION_IDLE);
}

TEST(Radio, ARestartedSendersNewSessionIsHeardAtOnce) {
  ag::RadioInbox inbox({3}, 1.0);
  ag::BeliefState b(welcome(3));
  b.update(percept(30.0, -3, 0, false));
  v1::SharedBelief m = b.to_shared();
  m.set_sequence(600);  // the killed bot had sent 600 messages
  EXPECT_TRUE(inbox.accept(radio(m, 30.0), 30.0));
  // its successor joined at 31.5 s and counts from 1 again
  b.update(percept(31.6, -3, 0, false));
  v1::SharedBelief fresh = b.to_shared();
  fresh.set_sequence(1);
  fresh.set_session_ms(31500);
  EXPECT_TRUE(inbox.accept(radio(fresh, 31.6), 31.6)) << "not stale: a new session";
  fresh.set_sequence(2);
  EXPECT_TRUE(inbox.accept(radio(fresh, 31.7), 31.7));
  m.set_sequence(601);  // a late message of the old session
  m.set_stamp_ms(31700);
  EXPECT_FALSE(inbox.accept(radio(m, 31.7), 31.7));
  EXPECT_EQ(inbox.counters().stale, 1u);
  EXPECT_EQ(inbox.counters().accepted, 3u);
}

// A dead teammate standing next to the ball is seen by the camera but says
// nothing: with the radio it is no candidate (it would be named and never go);
// without the radio, sight is all a robot has.
TEST(Coordination, ATeammateSilentOnTheRadioIsNotChosenEvenWhenSeen) {
  const v1::Welcome w2 = welcome(2);
  const ag::Roster r2 = ag::Roster::of(w2);
  for (const bool radio : {true, false}) {
    SCOPED_TRACE(radio ? "with the radio" : "without the radio");
    ag::BeliefState b2(w2);
    ag::Coordinator c2(r2);
    c2.set_radio(radio);
    for (int k = 0; k <= 40; ++k) {  // 2 s: longer than the radio timeout
      v1::Percept p = percept(k * 0.05, -3.0, 0.0, true, 2.0, 0.0);
      v1::SeenRobot* dead = p.add_teammates();
      dead->set_number(3);
      dead->mutable_position()->set_x(2.3);  // beside the ball
      b2.update(p);
      v1::SharedBelief own = b2.to_shared();
      own.set_sequence(static_cast<std::uint32_t>(k + 1));
      c2.sent(own, k * 0.05);
    }
    b2.update(percept(2.05, -3.0, 0.0, true, 2.0, 0.0));
    const ag::Coordination c = c2.decide(b2);
    EXPECT_EQ(c.interceptor, radio ? 2u : 3u);
  }
}
