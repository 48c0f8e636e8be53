#include "midsize/agents/team.hpp"

#include <algorithm>
#include <limits>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "detail/geometry.hpp"

namespace midsize::agents {
namespace {

using detail::bearing;
using detail::unit;

constexpr double kBallTimeoutS = 8.0;      // as SensorModel::ball_timeout_s
constexpr double kLostBallS = 10.0;        // a lost ball is looked for where it was, this long
constexpr double kDistanceMarginM = 0.35;  // kept beyond the referee's distances
constexpr double kKickerStandoffM = 0.8;   // our set-piece kicker waits this far behind the ball
constexpr double kSetPiecePassMps = 1.6;   // rolls about 3.8 m
constexpr double kKickerLockoutTravelM = 0.6;  // the referee's double touch: 0.5 m
constexpr double kKickerLockoutS = 3.0;

}  // namespace

Roster Roster::of(const v1::Welcome& welcome) {
  Roster r;
  r.team = welcome.team();
  r.number = welcome.number();
  r.field = welcome.match().field();
  r.ball_radius_m = welcome.match().ball_radius_m();
  r.cycle_s = welcome.match().cycle_s() > 0 ? welcome.match().cycle_s() : 0.05;
  for (const v1::RobotInfo& info : welcome.match().robots()) {
    if (info.team() != r.team) continue;
    Teammate t;
    t.number = info.number();
    const auto& types = welcome.match().robot_types();
    const auto type = std::find_if(types.begin(), types.end(), [&](const v1::RobotTypeParams& p) {
      return p.name() == info.type();
    });
    if (type == types.end())
      throw std::invalid_argument("the Welcome names robot type '" + info.type() + "' of player " +
                                  std::to_string(info.number()) + " but does not describe it");
    t.type = *type;
    t.limits = MotionLimits::of(*type, r.ball_radius_m);
    r.members[t.number] = t;
  }
  if (!r.members.contains(r.number))
    throw std::invalid_argument("the Welcome's match has no robot " + std::to_string(r.number) +
                                " in team " + std::to_string(r.team));
  const auto& teams = welcome.match().teams();
  const bool keeps_goal = r.team >= static_cast<std::uint32_t>(teams.size()) ||
                          teams[static_cast<int>(r.team)].goalie() != v1::GOALIE_RULE_NONE;
  r.goalie = keeps_goal && r.members.size() >= 2 ? r.members.begin()->first : 0;
  return r;
}

std::set<std::uint32_t> Roster::others() const {
  std::set<std::uint32_t> s;
  for (const auto& [n, m] : members)
    if (n != number) s.insert(n);
  return s;
}

std::vector<std::uint32_t> Roster::field_players() const {
  std::vector<std::uint32_t> v;
  for (const auto& [n, m] : members)
    if (n != goalie) v.push_back(n);
  return v;
}

bool Roster::in_own_penalty_area(const Eigen::Vector2d& p) const {
  const double goal_line = -attack_sign() * field.length_m() / 2;
  return std::abs(p.x() - goal_line) <= field.penalty_area_depth_m() &&
         std::abs(p.y()) <= field.penalty_area_width_m() / 2 &&
         std::abs(p.x()) <= field.length_m() / 2;
}

Eigen::Vector2d Roster::inside(const Eigen::Vector2d& p, double margin_m) const {
  const double hx = field.length_m() / 2 - margin_m, hy = field.width_m() / 2 - margin_m;
  return {std::clamp(p.x(), -hx, hx), std::clamp(p.y(), -hy, hy)};
}

// ---- coordination ----------------------------------------------------------

void Coordinator::remember(const v1::SharedBelief& message, double sent_s) {
  auto& list = heard_[message.sender()];
  list.push_back({message, sent_s});
  if (list.size() > 4) list.erase(list.begin());
}

const std::vector<std::string>& strategy_names() {
  static const std::vector<std::string> names = {"common-ground", "explicit", "implicit-no-comm",
                                                 "implicit-shared-belief"};
  return names;
}

std::optional<Strategy> strategy_named(std::string_view name) {
  const auto& names = strategy_names();
  for (std::size_t k = 0; k < names.size(); ++k)
    if (names[k] == name) return static_cast<Strategy>(k);
  return std::nullopt;
}

std::map<std::uint32_t, const v1::SharedBelief*> Coordinator::latest_heard(double now) const {
  std::map<std::uint32_t, const v1::SharedBelief*> latest;
  for (std::uint32_t n : roster_.field_players()) {
    const auto it = heard_.find(n);
    if (it == heard_.end()) continue;
    const v1::SharedBelief* best = nullptr;
    double best_sent = -1e9;
    for (const Heard& h : it->second) {
      if (h.sent_s < now - 1e-6 && now - h.sent_s <= timeout_s_ && h.sent_s > best_sent) {
        best = &h.message;
        best_sent = h.sent_s;
      }
    }
    if (best) latest[n] = best;
  }
  return latest;
}

Coordination Coordinator::assess(const BeliefState& belief,
                                 const std::optional<Eigen::Vector2d>& ball_at) {
  return common_ground(*time_models_, belief, ball_at);
}

Coordination Coordinator::assess(const Knowledge& knowledge,
                                 const std::optional<Eigen::Vector2d>& ball_at) {
  return assess(strategy_, *time_models_, knowledge, ball_at);
}

namespace {

RobotMotion own_motion(const BeliefState& belief) {
  const Eigen::Vector3d pose = belief.own_pose();
  return {pose.x(), pose.y(), pose.z(), belief.own_velocity().x(), belief.own_velocity().y()};
}

// A teammate as `belief` has it: its fused estimate (the radio's heading
// when it spoke, else facing the ball, as a robot coming for it would).
RobotMotion teammate_motion(const TeammateEstimate& t, const Eigen::Vector2d& ball) {
  return {t.point.position.x(), t.point.position.y(),
          t.heading_known ? t.theta_rad : bearing(t.point.position, ball), t.point.velocity.x(),
          t.point.velocity.y()};
}

}  // namespace

Coordinator::Subjects Coordinator::subjects(Strategy strategy, const Knowledge& knowledge,
                                            const std::optional<Eigen::Vector2d>& ball_at) const {
  // the implicit strategies take the ball and the teammates from one belief;
  // explicit judges its own time from its belief and takes the others' word
  const BeliefState& b =
      strategy == Strategy::kImplicitNoComm ? knowledge.perception_only : knowledge.belief;
  Subjects out;
  Coordination& c = out.base;
  if (ball_at) {
    c.ball_known = true;
    c.ball = *ball_at;
  } else if (b.ball_known()) {
    const PointEstimate e = b.ball();
    c.ball_known = true;
    c.ball = e.position;
    c.ball_velocity = e.velocity;
  } else {
    return out;  // no ball: nobody to choose
  }
  const auto seen = strategy == Strategy::kExplicit ? std::vector<TeammateEstimate>{} : b.teammates();
  const auto heard = strategy == Strategy::kImplicitNoComm ? std::map<std::uint32_t, const v1::SharedBelief*>{}
                                                           : latest_heard(b.now_s());
  for (std::uint32_t n : roster_.field_players()) {
    if (n == roster_.number) {
      out.judged.push_back({n, own_motion(b)});
    } else if (const auto h = heard.find(n);
               strategy == Strategy::kImplicitSharedBelief && h != heard.end() && !h->second->has_ball()) {
      // its shared belief says it knows no ball: it cannot go for it, however near it is
      continue;
    } else if (strategy == Strategy::kExplicit) {
      // its own word for its own time, or nothing
      if (const auto h = heard.find(n); h != heard.end()) out.told.push_back({n, h->second});
    } else if (const auto t = std::find_if(seen.begin(), seen.end(),
                                           [&](const TeammateEstimate& e) { return e.number == n; });
               t != seen.end()) {
      RobotMotion m = teammate_motion(*t, c.ball);
      if (noise_sigma_m_ > 0) {
        // the experiment's error on this robot's estimate of a teammate (Fig. 7.9): x, y in m, the heading in rad
        m.x_m += noise_sigma_m_ * noise_.normal();
        m.y_m += noise_sigma_m_ * noise_.normal();
        m.theta_rad += noise_sigma_m_ * noise_.normal();
      }
      out.judged.push_back({n, m});
    }  // not known: it cannot be counted on
  }
  return out;
}

Coordination Coordinator::judge(const Subjects& subjects, const TeamTimeModels& models) const {
  Coordination c = subjects.base;
  if (!c.ball_known) return c;
  const BallMotion ball{c.ball.x(), c.ball.y(), c.ball_velocity.x(), c.ball_velocity.y(),
                        detail::kBallDecelMps2};
  const Eigen::Vector2d target = roster_.opponent_goal();
  const auto& names = time_model_names();
  const auto model_index = static_cast<int>(
      std::find(names.begin(), names.end(), std::string(models.name())) - names.begin());
  // in player-number order, as every robot lists them: the told up to `before`, then the judged
  auto told = subjects.told.begin();
  auto add_told_before = [&](std::uint32_t before) {
    for (; told != subjects.told.end() && told->first < before; ++told)
      if (model_index < told->second->approach_times_ms_size() && told->second->approach_times_ms(model_index) > 0)
        c.times.push_back({told->first, told->second->approach_times_ms(model_index) / 1000.0});
  };
  for (const auto& [n, motion] : subjects.judged) {
    add_told_before(n);
    const Teammate& mate = roster_.members.at(n);
    c.times.push_back({n, models.time_to_ball(mate.type.name(), mate.limits, motion, ball, target)});
  }
  add_told_before(std::numeric_limits<std::uint32_t>::max());
  return c;
}

Coordination Coordinator::assess(Strategy strategy, const TeamTimeModels& models,
                                 const Knowledge& knowledge,
                                 const std::optional<Eigen::Vector2d>& ball_at) {
  if (strategy == Strategy::kCommonGround) return common_ground(models, knowledge.belief, ball_at);
  return judge(subjects(strategy, knowledge, ball_at), models);
}

WouldGo Coordinator::would_go(const Knowledge& knowledge, const std::set<std::uint32_t>& excluded,
                              const std::optional<Eigen::Vector2d>& ball_at) {
  WouldGo w;
  for (int s = 0; s < kStrategyCount; ++s) {
    const auto strategy = static_cast<Strategy>(s);
    // what the strategy judges from, gathered once for every model
    const Subjects given = strategy == Strategy::kCommonGround ? Subjects{} : subjects(strategy, knowledge, ball_at);
    for (std::size_t m = 0; m < all_models_.size() && m < 4; ++m) {
      if (!all_models_[m]) continue;
      const int bit = WouldGo::bit(strategy, static_cast<int>(m));
      Coordination c = strategy == Strategy::kCommonGround
                           ? common_ground(*all_models_[m], knowledge.belief, ball_at)
                           : judge(given, *all_models_[m]);
      choose(c, excluded, previous_by_pair_[static_cast<std::size_t>(bit)], strategy == Strategy::kCommonGround);
      w.judged |= 1u << bit;
      w.named[static_cast<std::size_t>(bit)] = c.interceptor;
      if (c.interceptor == roster_.number) w.go |= 1u << bit;
    }
  }
  return w;
}

std::vector<std::uint32_t> Coordinator::own_times_ms(const BeliefState& belief) const {
  if (!belief.ball_known()) return {};
  const PointEstimate e = belief.ball();
  const BallMotion ball{e.position.x(), e.position.y(), e.velocity.x(), e.velocity.y(),
                        detail::kBallDecelMps2};
  const Teammate& me = roster_.me();
  std::vector<std::uint32_t> out;
  for (const auto& models : all_models_) {
    if (!models) {
      out.push_back(0);
      continue;
    }
    const double t = models->time_to_ball(me.type.name(), me.limits, own_motion(belief), ball,
                                          roster_.opponent_goal());
    out.push_back(static_cast<std::uint32_t>(std::clamp(std::llround(t * 1000.0), 1LL, 3'600'000LL)));
  }
  return out;
}

Coordination Coordinator::common_ground(const TeamTimeModels& models, const BeliefState& belief,
                                        const std::optional<Eigen::Vector2d>& ball_at) {
  const double now = belief.now_s();
  Coordination c;
  // the common ground: each field player's latest message sent before this cycle
  const std::map<std::uint32_t, const v1::SharedBelief*> ground = latest_heard(now);
  // the team ball: every fresh ball in the ground, rolled to now, weighted by
  // its certainty, in player-number order (so every robot sums alike)
  double weight = 0;
  Eigen::Vector2d sum_p = Eigen::Vector2d::Zero(), sum_v = Eigen::Vector2d::Zero();
  for (const auto& [n, m] : ground) {
    if (!m->has_ball()) continue;
    const double stamp = m->stamp_ms() / 1000.0;
    const double age = m->ball().age_ms() / 1000.0 + (now - stamp);
    if (age > kBallTimeoutS) continue;
    const Eigen::Vector2d p(m->ball().x_mm() / 1000.0, m->ball().y_mm() / 1000.0);
    const Eigen::Vector2d v(m->ball().vx_mmps() / 1000.0, m->ball().vy_mmps() / 1000.0);
    const double sx = m->ball().sigma_x_mm() / 1000.0, sy = m->ball().sigma_y_mm() / 1000.0;
    const double var = sx * sx + sy * sy + 0.1 * age * age + 1e-4;
    sum_p += detail::roll_ball(p, v, now - stamp) / var;
    sum_v += v / var;
    weight += 1.0 / var;
  }
  if (ball_at) {
    c.ball_known = true;
    c.ball = *ball_at;
    c.ball_velocity.setZero();
  } else if (weight > 0) {
    c.ball_known = true;
    c.ball = sum_p / weight;
    c.ball_velocity = sum_v / weight;
  } else if (belief.ball_known()) {
    const PointEstimate b = belief.ball();
    c.ball_known = true;
    c.ball = b.position;
    c.ball_velocity = b.velocity;
  }
  if (c.ball_known) {
    last_ball_ = c.ball;
    last_ball_s_ = now;
  } else if (last_ball_ && now - last_ball_s_ < kLostBallS) {
    // nobody sees it: the interceptor goes where the team last knew it and looks there
    c.ball_known = c.ball_lost = true;
    c.ball = *last_ball_;
  } else {
    return c;  // no ball: nobody to choose
  }
  const BallMotion ball{c.ball.x(), c.ball.y(), c.ball_velocity.x(), c.ball_velocity.y(),
                        detail::kBallDecelMps2};
  const auto seen = belief.teammates();
  c.common_ground = true;
  for (std::uint32_t n : roster_.field_players()) {
    RobotMotion r;
    if (const auto g = ground.find(n); g != ground.end()) {
      const v1::SharedBelief& m = *g->second;
      const double dt = std::max(0.0, now - m.stamp_ms() / 1000.0);
      r.vx_mps = m.pose().vx_mmps() / 1000.0;
      r.vy_mps = m.pose().vy_mmps() / 1000.0;
      r.x_m = m.pose().x_mm() / 1000.0 + r.vx_mps * dt;
      r.y_m = m.pose().y_mm() / 1000.0 + r.vy_mps * dt;
      r.theta_rad = m.pose().theta_mrad() / 1000.0;
    } else if (n == roster_.number) {
      c.common_ground = false;
      const Eigen::Vector3d pose = belief.own_pose();
      r = {pose.x(), pose.y(), pose.z(), belief.own_velocity().x(), belief.own_velocity().y()};
    } else {
      c.common_ground = false;
      // silent this long although everyone has had time to speak: not counted on
      if (radio_ && now > timeout_s_) continue;
      const auto s = std::find_if(seen.begin(), seen.end(),
                                  [&](const TeammateEstimate& t) { return t.number == n; });
      if (s == seen.end()) continue;  // neither heard nor seen: it cannot be counted on
      r.x_m = s->point.position.x();
      r.y_m = s->point.position.y();
      r.theta_rad = s->heading_known ? s->theta_rad : bearing(s->point.position, c.ball);
    }
    const Teammate& mate = roster_.members.at(n);
    c.times.push_back({n, models.time_to_ball(mate.type.name(), mate.limits, r, ball, roster_.opponent_goal())});
  }
  return c;
}

void Coordinator::choose(Coordination& c, const std::set<std::uint32_t>& excluded) {
  choose(c, excluded, previous_, strategy_ == Strategy::kCommonGround);
  if (!failure_prediction_) return;
  std::vector<Candidate> eligible;
  for (const Candidate& t : c.times)
    if (!excluded.contains(t.number)) eligible.push_back(t);
  c.failure_predicted = failure_prediction_->predicts_failure(eligible, roster_.number);
  if (c.failure_predicted) {
    c.interceptor = FailurePredictor::locker_room_choice(eligible);
    previous_ = {c.interceptor, 0, 0};
  }
}

void Coordinator::choose(Coordination& c, const std::set<std::uint32_t>& excluded, Memory& memory,
                         bool dwell) const {
  std::vector<Candidate> eligible;
  for (const Candidate& t : c.times)
    if (!excluded.contains(t.number)) eligible.push_back(t);
  if (eligible.empty()) {
    c.interceptor = 0;
    memory = {};
    return;
  }
  double best = eligible.front().time_s;
  for (const Candidate& t : eligible) best = std::min(best, t.time_s);
  const bool current_eligible = std::any_of(eligible.begin(), eligible.end(),
                                            [&](const Candidate& t) { return t.number == memory.interceptor; });
  const auto keep = std::find_if(eligible.begin(), eligible.end(), [&](const Candidate& t) {
    return t.number == memory.interceptor && t.time_s <= best + margin_s_;
  });
  const std::uint32_t wanted = keep != eligible.end() ? memory.interceptor : choose_interceptor(eligible, margin_s_);
  if (!dwell || wanted == memory.interceptor || !current_eligible || memory.interceptor == 0) {
    memory = {wanted, 0, 0};  // no current one (or it is out): the choice at once
  } else {
    // beaten for long enough, by whichever challenger: the choice of now
    memory.challenger = wanted;
    if (++memory.challenger_cycles >= dwell_cycles_) memory = {wanted, 0, 0};
  }
  c.interceptor = memory.interceptor;
}

Eigen::Vector2d way_point(const Eigen::Vector2d& from, const Eigen::Vector2d& to,
                          const std::vector<Eigen::Vector2d>& robots, double clearance_m) {
  const Eigen::Vector2d d = to - from;
  const double length = d.norm();
  if (length < 1e-6) return to;
  const Eigen::Vector2d u = d / length;
  const Eigen::Vector2d n(-u.y(), u.x());
  const Eigen::Vector2d* block = nullptr;
  double block_at = length;
  for (const Eigen::Vector2d& r : robots) {
    const double along = (r - from).dot(u);
    // only what lies between here and there (not the target's own surroundings)
    if (along <= 0.05 || along >= length - 0.25) continue;
    if (std::abs((r - from).dot(n)) < clearance_m && along < block_at) {
      block_at = along;
      block = &r;
    }
  }
  if (!block) return to;
  const double side = (*block - from).dot(n) > 0 ? -1.0 : 1.0;  // pass on the side it leaves free
  return *block + side * (clearance_m + 0.1) * n;
}

std::vector<Eigen::Vector2d> obstacles(const BeliefState& belief) {
  std::vector<Eigen::Vector2d> v;
  for (const TeammateEstimate& t : belief.teammates()) v.push_back(t.point.position);
  for (const PointEstimate& o : belief.opponents()) v.push_back(o.position);
  return v;
}

double aim_tolerance_rad(double range_m, bool pass) {
  if (pass) return 0.2;
  // the ball must pass within 0.3 m of the target point (0.35 m inside a post)
  return std::clamp(std::atan2(0.3, std::max(range_m, 0.1)), 0.06, 0.3);
}

// ---- roles and the referee ---------------------------------------------------

const char* role_name(Role role) {
  switch (role) {
    case Role::kGoalie:
      return "goalie";
    case Role::kInterceptor:
      return "interceptor";
    case Role::kDefender:
      return "defender";
    case Role::kSupporter:
      return "supporter";
  }
  return "?";
}

RefereeRules RefereeRules::of(const v1::RefereeState& referee, const Roster& roster) {
  RefereeRules r;
  r.command = referee.command();
  const bool in_half = referee.phase() == v1::MATCH_PHASE_FIRST_HALF ||
                       referee.phase() == v1::MATCH_PHASE_SECOND_HALF;
  if (referee.state() == v1::GAME_STATE_RUNNING && referee.phase() == v1::MATCH_PHASE_HALF_TIME) {
    // the break: take kick-off positions, whoever kicks off
    r.set_piece = r.own_half_only = true;
    r.may_kick = false;
    r.keep_away_m = 3.0 + kDistanceMarginM;
    return r;
  }
  if (referee.state() != v1::GAME_STATE_RUNNING || !in_half ||
      referee.play() == v1::PLAY_STATE_STOPPED || referee.play() == v1::PLAY_STATE_UNSPECIFIED) {
    r.stand_still = true;
    r.may_kick = false;
    return r;
  }
  if (referee.play() == v1::PLAY_STATE_RUNNING) return r;
  r.set_piece = true;
  r.ours = referee.for_both_teams() || referee.target_team() == roster.team;
  r.spot = {referee.designated_position().x(), referee.designated_position().y()};
  r.may_kick = referee.play() == v1::PLAY_STATE_READY && r.ours;
  if (referee.command() == v1::REFEREE_COMMAND_DROP_BALL)
    r.keep_away_m = 1.0 + kDistanceMarginM;
  else
    r.keep_away_m = (r.ours ? 2.0 : 3.0) + kDistanceMarginM;
  r.own_half_only = referee.command() == v1::REFEREE_COMMAND_KICKOFF;
  return r;
}

Eigen::Vector2d TeamPlay::legal(const Eigen::Vector2d& p, const RefereeRules& rules,
                                bool goalie) const {
  const double s = roster_.attack_sign();
  auto allowed = [&](Eigen::Vector2d q) {
    q = roster_.inside(q);
    if (rules.own_half_only && s * q.x() > -0.25) q.x() = -s * 0.25;
    return q;
  };
  Eigen::Vector2d q = allowed(p);
  if (rules.keep_away_m <= 0 || (q - rules.spot).norm() >= rules.keep_away_m) return q;
  if (goalie && !rules.ours && roster_.in_own_penalty_area(q)) return q;
  // out of the disc: radially if that is allowed, else around it, from the own goal's side
  const double away = (q - rules.spot).norm() > 1e-3 ? bearing(rules.spot, q)
                                                     : bearing(rules.spot, roster_.own_goal());
  for (int k = 0; k <= 18; ++k) {
    const double a = away + (k % 2 ? 1 : -1) * ((k + 1) / 2) * std::numbers::pi / 9;
    const Eigen::Vector2d c = allowed(rules.spot + (rules.keep_away_m + 0.05) * unit(a));
    if ((c - rules.spot).norm() >= rules.keep_away_m) return c;
  }
  return allowed(rules.spot +
                 (rules.keep_away_m + 0.05) * unit(bearing(rules.spot, roster_.own_goal())));
}

Plan TeamPlay::plan(const Knowledge& knowledge, const v1::RefereeState& referee, Coordination& c,
                    WouldGo* would_go) {
  const BeliefState& belief = knowledge.belief;
  const double now = belief.now_s();
  const double s = roster_.attack_sign();
  Plan plan;
  plan.rules = RefereeRules::of(referee, roster_);
  // START replaces the set piece's command in the referee's state: the set
  // piece being taken is the one announced while preparing
  if (referee.play() == v1::PLAY_STATE_PREPARING) announced_ = referee.command();
  if (referee.play() == v1::PLAY_STATE_READY && referee.command() == v1::REFEREE_COMMAND_START) {
    v1::RefereeState as_announced = referee;
    as_announced.set_command(announced_);
    plan.rules = RefereeRules::of(as_announced, roster_);
  }
  const RefereeRules& rules = plan.rules;
  const Eigen::Vector3d pose = belief.own_pose();

  // a set-piece kicker may not touch the ball again until it has travelled
  std::set<std::uint32_t> excluded;
  const bool ready = referee.play() == v1::PLAY_STATE_READY && rules.ours;
  if (!ready && was_ready_ && referee.play() == v1::PLAY_STATE_RUNNING) set_piece_started_s_ = now;
  was_ready_ = ready;
  // at a set piece the referee holds the ball on its spot
  const std::optional<Eigen::Vector2d> held =
      rules.set_piece ? std::optional<Eigen::Vector2d>(rules.spot) : std::nullopt;
  c = coordinator_.assess(knowledge, held);
  if (referee.play() == v1::PLAY_STATE_RUNNING && set_piece_kicker_ != 0 &&
      now - set_piece_started_s_ < kKickerLockoutS && c.ball_known &&
      (c.ball - set_piece_spot_).norm() < kKickerLockoutTravelM) {
    excluded.insert(set_piece_kicker_);
  } else if (referee.play() == v1::PLAY_STATE_RUNNING) {
    set_piece_kicker_ = 0;
  }
  coordinator_.choose(c, excluded);
  if (would_go) *would_go = coordinator_.would_go(knowledge, excluded, held);

  const Eigen::Vector2d ball = c.ball_known ? c.ball : Eigen::Vector2d(0, 0);
  // roles: the goalie, the interceptor, then defender and supporters by number
  std::vector<std::uint32_t> rest;
  for (std::uint32_t n : roster_.field_players())
    if (n != c.interceptor) rest.push_back(n);
  const auto rank = std::find(rest.begin(), rest.end(), roster_.number) - rest.begin();
  if (roster_.number == roster_.goalie)
    plan.role = Role::kGoalie;
  else if (roster_.number == c.interceptor)
    plan.role = Role::kInterceptor;
  else
    plan.role = rank == 0 && rest.size() > 1 ? Role::kDefender : Role::kSupporter;

  plan.kick_target = roster_.opponent_goal();
  plan.target_heading_rad = bearing(pose.head<2>(), ball);
  // (an interceptor's heading and kick target are set below)
  switch (plan.role) {
    case Role::kGoalie: {
      const double half_goal = roster_.field.goal_width_m() / 2 - 0.2;
      plan.intention = v1::INTENTION_GOALIE;
      plan.target = {roster_.own_goal().x() + s * 0.45,
                     std::clamp(ball.y(), -half_goal, half_goal)};
      plan.target_heading_rad = s > 0 ? 0.0 : std::numbers::pi;
      break;
    }
    case Role::kInterceptor: {
      plan.intention = v1::INTENTION_APPROACH_BALL;
      plan.target = ball;
      // shoot at the inside of the post farther from the opponent nearest the goal (its goalie)
      const Eigen::Vector2d goal = roster_.opponent_goal();
      const double inside = roster_.field.goal_width_m() / 2 - 0.35;
      double keeper_y = 0, nearest = 1e9;
      for (const PointEstimate& o : belief.opponents()) {
        if ((o.position - goal).norm() < nearest) {
          nearest = (o.position - goal).norm();
          keeper_y = o.position.y();
        }
      }
      plan.kick_target = {goal.x(), nearest < 2.0 ? (keeper_y > 0 ? -inside : inside) : 0.0};
      plan.target_heading_rad = bearing(ball, plan.kick_target);
      break;
    }
    case Role::kDefender: {
      plan.intention = v1::INTENTION_DEFEND;
      Eigen::Vector2d d = roster_.own_goal() + 0.4 * (ball - roster_.own_goal());
      if ((d - ball).norm() < 1.2) d = ball + 1.2 * unit(bearing(ball, roster_.own_goal()));
      if (roster_.in_own_penalty_area(d))
        d.x() = roster_.own_goal().x() + s * (roster_.field.penalty_area_depth_m() + 0.3);
      plan.target = roster_.inside(d);
      break;
    }
    case Role::kSupporter: {
      plan.intention = v1::INTENTION_SUPPORT;
      const double side = ((rank % 2) == 1 ? 1.0 : -1.0) * (ball.y() > 0 ? -1.0 : 1.0);
      const double limit =
          roster_.field.length_m() / 2 - roster_.field.penalty_area_depth_m() - 0.3;
      plan.target = roster_.inside({std::clamp(ball.x() + s * 2.0, -limit, limit),
                                    side * std::min(1.6, roster_.field.width_m() / 2 - 0.6)});
      break;
    }
  }

  if (rules.stand_still) {
    plan.intention = v1::INTENTION_IDLE;
    plan.target = pose.head<2>();
    plan.target_heading_rad = pose.z();
    return plan;
  }
  if (rules.set_piece) {
    const bool kicker = rules.ours && plan.role == Role::kInterceptor;
    plan.intention = plan.role == Role::kGoalie ? v1::INTENTION_GOALIE : v1::INTENTION_SET_PIECE;
    // a new set piece: the pass target is chosen once, and the kicker is not yet in place
    if (rules.command != set_piece_command_ || (rules.spot - set_piece_spot_).norm() > 0.05) {
      set_piece_command_ = rules.command;
      set_piece_spot_ = rules.spot;
      kick_to_.reset();
      kicker_in_place_ = false;
    }
    if (kicker) {
      plan.kicker = true;
      set_piece_kicker_ = roster_.number;
      // pass to a teammate (a goal straight from a set piece does not count)
      Eigen::Vector2d to = roster_.opponent_goal();
      double best = 1e9;
      for (const TeammateEstimate& t : belief.teammates()) {
        if (t.number == roster_.goalie) continue;
        const double d = (t.point.position - rules.spot).norm();
        if (d > 1.0 && d < best) {
          best = d;
          to = t.point.position;
        }
      }
      // at a kick-off every robot stays in its own half: play the ball forward
      if (rules.own_half_only)
        to = rules.spot + Eigen::Vector2d(s * 1.5, ball.y() >= 0 ? -1.0 : 1.0);
      if (!kick_to_) kick_to_ = to;
      to = *kick_to_;
      plan.kick_target = to;
      plan.kick_speed_mps = kSetPiecePassMps;
      plan.target_heading_rad = bearing(rules.spot, to);
      plan.target = roster_.inside(rules.spot - kKickerStandoffM * unit(plan.target_heading_rad),
                                   -0.4);  // may stand beyond a line
      // the ball may be touched once: the kicker walks up only from its place
      // behind the ball, looking at the target
      if (rules.may_kick && !kicker_in_place_)
        kicker_in_place_ = (pose.head<2>() - plan.target).norm() < 0.2 &&
                           std::abs(detail::wrap_angle(plan.target_heading_rad - pose.z())) < 0.2;
      if (rules.may_kick && kicker_in_place_) {
        plan.intention = v1::INTENTION_APPROACH_BALL;
        plan.target = rules.spot;
      } else {
        plan.rules.may_kick = false;
      }
    } else {
      if (rules.ours && c.interceptor != 0) set_piece_kicker_ = c.interceptor;
      if (plan.role == Role::kInterceptor) plan.role = Role::kSupporter;
      const bool goalie = plan.role == Role::kGoalie;
      plan.target = legal(plan.target, rules, goalie);
      plan.target_heading_rad = bearing(plan.target, rules.spot);
      // never through the keep-away disc: leave it the shortest way, then go
      // round it along its edge, at most 60° a step
      const Eigen::Vector2d me = pose.head<2>();
      const double r = rules.keep_away_m + 0.25;
      if (rules.keep_away_m > 0 && !(goalie && !rules.ours && roster_.in_own_penalty_area(me))) {
        const double at = bearing(rules.spot, me), to = bearing(rules.spot, plan.target);
        const double turn = detail::wrap_angle(to - at);
        if ((me - rules.spot).norm() < rules.keep_away_m) {
          plan.target = legal(rules.spot + r * unit(at), rules, goalie);
        } else if (std::abs(turn) > std::numbers::pi / 3) {
          plan.target = legal(rules.spot + r * unit(at + std::copysign(std::numbers::pi / 3, turn)),
                              rules, goalie);
        }
      }
    }
  }
  return plan;
}

}  // namespace midsize::agents
