#include "midsize/sim/simulation.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>

#include "detail/perception.hpp"
#include "detail/physics_world.hpp"
#include "detail/radio_channel.hpp"
#include "detail/random.hpp"
#include "midsize/sim/assert.hpp"

namespace midsize::sim {
namespace {

using detail::kBallTag;
using detail::kRobotTagBase;

/// Counts touching contacts and whether any touched during the current step.
class ContactCounter : public b2ContactListener {
 public:
  explicit ContactCounter(WorldState& state) : state_(state) {}
  void BeginContact(b2Contact* c) override {
    ++touching_;
    touched_this_step_ = true;
    const auto a = c->GetFixtureA()->GetBody()->GetUserData().pointer;
    const auto b = c->GetFixtureB()->GetBody()->GetUserData().pointer;
    const std::uintptr_t other = a == kBallTag ? b : (b == kBallTag ? a : 0);
    if (other >= kRobotTagBase) {
      const auto robot = static_cast<std::size_t>(other - kRobotTagBase);
      state_.ball.last_touch_robot = RobotId{static_cast<std::uint8_t>(robot)};
      state_.ball.last_touch_time_s = state_.time_s;
      ++state_.counters.ball_touches;
      ++ball_contacts_[robot];
      ball_touched_in_step_ |= 1u << robot;
    }
  }
  void EndContact(b2Contact* c) override {
    --touching_;
    const auto a = c->GetFixtureA()->GetBody()->GetUserData().pointer;
    const auto b = c->GetFixtureB()->GetBody()->GetUserData().pointer;
    const std::uintptr_t other = a == kBallTag ? b : (b == kBallTag ? a : 0);
    if (other >= kRobotTagBase) --ball_contacts_[static_cast<std::size_t>(other - kRobotTagBase)];
  }
  /// A kicker fired: the plate struck the ball, which is a touch even when
  /// the ball lay within reach without a Box2D contact.
  void kicked(std::size_t robot) {
    state_.ball.last_touch_robot = RobotId{static_cast<std::uint8_t>(robot)};
    state_.ball.last_touch_time_s = state_.time_s;
    ball_touched_in_step_ |= 1u << robot;
  }
  /// A fresh Box2D world has no contacts: they begin again at its first step.
  void reset() {
    ball_contacts_.fill(0);
    ball_touched_in_step_ = 0;
    touching_ = 0;
    touched_this_step_ = false;
  }
  /// True when a contact touched at any time during the step just taken.
  bool finish_step() {
    const bool any = touched_this_step_ || touching_ > 0;
    touched_this_step_ = false;
    std::uint32_t mask = ball_touched_in_step_;
    for (std::size_t r = 0; r < ball_contacts_.size(); ++r) {
      if (ball_contacts_[r] > 0) mask |= 1u << r;
    }
    state_.ball.touching_robots = mask;
    ball_touched_in_step_ = 0;
    return any;
  }

 private:
  WorldState& state_;
  std::array<int, 32> ball_contacts_{};  // ball contacts in force, by RobotId
  std::uint32_t ball_touched_in_step_ = 0;
  long touching_ = 0;
  bool touched_this_step_ = false;
};

double clamp_counted(double v, double lo, double hi, bool& clamped) {
  if (v < lo) {
    clamped = true;
    return lo;
  }
  if (v > hi) {
    clamped = true;
    return hi;
  }
  return v;
}

/// Moves `current` towards `target` by at most `limit`.
double approach(double current, double target, double limit) {
  return current + std::clamp(target - current, -limit, limit);
}

}  // namespace

struct Simulation::Impl {
  explicit Impl(const MatchModel& m, WorldState& s)
      : model(m), state(s), physics(detail::build_physics_world(m)), contacts(s), perception(m) {
    physics.world->SetContactListener(&contacts);
    const std::size_t n = m.robots.size();
    for (std::size_t i = 0; i < n; ++i) {
      command_rng.emplace_back(m.seed, Stream::kCommandNoise, i);
      perception_rng.emplace_back(m.seed, Stream::kPerception, i);
      noise.push_back(perception.make_noise());
      const RobotTypeDef& t = m.type_of(RobotId{static_cast<std::uint8_t>(i)});
      lag_alpha.push_back(t.response_lag_s > 0.0
                              ? 1.0 - std::exp(-m.rates.physics_step_s / t.response_lag_s)
                              : 1.0);
      Percept p;
      p.teammates.reserve(n);
      p.opponents.reserve(n);
      p.radio.reserve(static_cast<std::size_t>(m.radio.inbox_capacity));
      percepts.push_back(std::move(p));
    }
    for (std::uint8_t team = 0; team < 2; ++team) {
      radio.emplace_back(m.radio, m.teams[team].robots,
                         detail::Rng(m.seed, Stream::kRadio, team));
    }
    int max_delay_steps = 0;
    for (const RobotDef& r : m.robots) {
      max_delay_steps =
          std::max(max_delay_steps,
                   static_cast<int>(std::lround(r.perception.delay_s / m.rates.physics_step_s)));
    }
    history.resize(static_cast<std::size_t>(max_delay_steps + 1));
    control.resize(n);
    heading.resize(n);
    inputs.resize(n + 1);
  }

  void read_back() {
    const b2Vec2 bp = physics.ball->GetPosition();
    const b2Vec2 bv = physics.ball->GetLinearVelocity();
    state.ball.position = {bp.x, bp.y};
    state.ball.velocity = {bv.x, bv.y};
    state.ball.spin_radps = physics.ball->GetAngularVelocity();
    for (std::size_t i = 0; i < physics.robots.size(); ++i) {
      const b2Body* b = physics.robots[i];
      RobotState& r = state.robots[i];
      const b2Vec2 p = b->GetPosition();
      const b2Vec2 v = b->GetLinearVelocity();
      r.pose = {p.x, p.y, normalize_angle(b->GetAngle())};
      const b2Rot& q = b->GetTransform().q;
      heading[i] = {q.c, q.s};  // Box2D's own cos/sin of the angle: no trigonometry here
      r.velocity = {v.x, v.y};
      r.omega_radps = b->GetAngularVelocity();
    }
  }

  void write_snapshot(detail::Snapshot& s) const {
    s.time_s = state.time_s;
    s.ball = state.ball.position;
    for (std::size_t i = 0; i < state.robots.size(); ++i) s.robots[i] = state.robots[i].pose;
  }
  void record_snapshot() {
    write_snapshot(history[static_cast<std::size_t>(state.step % history.size())]);
  }

  const detail::Snapshot& snapshot_delayed(double delay_s) const {
    const auto back = static_cast<std::uint64_t>(std::lround(delay_s / model.rates.physics_step_s));
    const std::uint64_t step = state.step >= back ? state.step - back : 0;
    return history[static_cast<std::size_t>(step % history.size())];
  }

  void make_percepts() {
    for (std::size_t i = 0; i < percepts.size(); ++i) {
      const RobotId id{static_cast<std::uint8_t>(i)};
      const detail::Snapshot& seen = snapshot_delayed(model.robots[i].perception.delay_s);
      perception.make(id, seen, state, state.time_s, perception_rng[i], noise[i], percepts[i]);
      radio[model.robots[i].team.value].deliver(id, state.time_s, percepts[i].radio);
    }
  }

  void drive_robot(std::size_t i, float dt) {
    const RobotTypeDef& t = model.type_of(RobotId{static_cast<std::uint8_t>(i)});
    RobotState& r = state.robots[i];
    // the motor set-points follow the command with a first-order lag
    r.v_setpoint_mps += (control[i].noisy_v_mps - r.v_setpoint_mps) * lag_alpha[i];
    r.omega_setpoint_radps +=
        (control[i].noisy_omega_radps - r.omega_setpoint_radps) * lag_alpha[i];
    // the wheels change the actual velocity within the acceleration limits
    const Vec2 h = heading[i];
    const Vec2 left{-h.y, h.x};
    const double v_fwd = r.velocity.dot(h);
    const double v_lat = r.velocity.dot(left);
    const bool speeding_up =
        std::abs(r.v_setpoint_mps) > std::abs(v_fwd) && (r.v_setpoint_mps >= 0.0) == (v_fwd >= 0.0);
    const double lim = (speeding_up ? t.max_accel_mps2 : t.max_decel_mps2) * dt;
    const double v_new = approach(v_fwd, r.v_setpoint_mps, lim);
    const double w_new = approach(r.omega_radps, r.omega_setpoint_radps, t.max_alpha_radps2 * dt);
    // wheels resist sliding sideways up to their grip
    const double lat_new = approach(v_lat, 0.0, t.lateral_grip_mps2 * dt);
    const Vec2 vel = v_new * h + lat_new * left;
    BodyInput& in = inputs[i + 1];
    in.vx = static_cast<float>(vel.x);
    in.vy = static_cast<float>(vel.y);
    in.omega = static_cast<float>(w_new);
    // pan unit
    if (t.pan_limit_rad > 0.0) {
      r.pan_rad = approach(r.pan_rad, r.command.pan_rad, t.pan_speed_radps * dt);
    }
  }

  /// Fires an armed kicker when the ball lies in front of the kicker plate.
  void try_kick(std::size_t i) {
    if (!control[i].kick_armed || state.time_s < state.robots[i].kick_ready_time_s) return;
    const RobotTypeDef& t = model.type_of(RobotId{static_cast<std::uint8_t>(i)});
    const RobotState& r = state.robots[i];
    const Vec2 h = heading_vector(r.pose.theta);
    const Vec2 rel = state.ball.position - r.pose.position();
    const double ahead = rel.dot(h) - 0.5 * t.length_m;  // ball centre beyond the plate
    const double side = rel.cross(h);
    if (ahead < 0.0 || ahead > model.ball.radius_m + t.kick_reach_m ||
        std::abs(side) > 0.5 * t.handler_mouth_m) {
      return;
    }
    const Vec2 v = r.velocity + r.command.kick_speed_mps * h;
    BodyInput& in = inputs[0];
    in.vx = static_cast<float>(v.x);
    in.vy = static_cast<float>(v.y);
    control[i].kick_armed = false;
    state.robots[i].kick_ready_time_s = state.time_s + t.kick_reload_s;
    ++state.counters.kicks;
    contacts.kicked(i);
  }

  /// An active handler's rollers hold a ball seated at its kicker plate:
  /// they pull it onto the plate's centre and stop it leaving, within their
  /// grip — the ball's velocity relative to the plate point (the robot's
  /// velocity plus its turn) loses its outward and sideways parts and gains
  /// a pull of kPull_per_s times its offset from the seat, by at most
  /// grip · dt a step. They never push the ball away (a ball lying ahead of
  /// an arriving robot stays where it lies until the plate reaches it), and
  /// let go for 0.3 s after each kick, so a kick leaves at full speed.
  void grip_ball(std::size_t i, float dt) {
    const RobotTypeDef& t = model.type_of(RobotId{static_cast<std::uint8_t>(i)});
    if (t.handler_grip_mps2 <= 0.0) return;
    const RobotState& r = state.robots[i];
    constexpr double kRelease_s = 0.3;
    if (state.time_s < r.kick_ready_time_s - t.kick_reload_s + kRelease_s) return;
    const Vec2 h = heading_vector(r.pose.theta);
    const Vec2 left{-h.y, h.x};
    const Vec2 rel = state.ball.position - r.pose.position();
    const double seat = 0.5 * t.length_m + model.ball.radius_m;  // ball centre touching the plate
    const double ahead = rel.dot(h) - seat, side = rel.dot(left);
    // the rollers reach a ball up to 5 cm off the plate anywhere in the mouth
    // (where an approach counts the ball as at the handler)
    constexpr double kCapture_m = 0.05;
    if (ahead < -0.02 || ahead > kCapture_m || std::abs(side) > 0.5 * t.handler_mouth_m) return;
    // the seat point's velocity this step: the robot's plus omega × (seat along the heading)
    const BodyInput& robot = inputs[i + 1];
    const Vec2 seat_velocity =
        Vec2{static_cast<double>(robot.vx), static_cast<double>(robot.vy)} + (static_cast<double>(robot.omega) * seat) * left;
    const Vec2 ball_velocity{static_cast<double>(inputs[0].vx), static_cast<double>(inputs[0].vy)};
    const Vec2 slip = ball_velocity - seat_velocity;
    constexpr double kPull_per_s = 8.0;  // how fast an offset from the seat is closed
    const double along = -std::max(0.0, slip.dot(h)) - kPull_per_s * std::max(0.0, ahead);  // inwards only
    const double across = -slip.dot(left) - kPull_per_s * side;
    Vec2 change = along * h + across * left;
    const double most = t.handler_grip_mps2 * static_cast<double>(dt);
    const double size = std::hypot(change.x, change.y);
    if (size > most) change = (most / size) * change;
    inputs[0].vx = static_cast<float>(ball_velocity.x + change.x);
    inputs[0].vy = static_cast<float>(ball_velocity.y + change.y);
  }

  void step() {
    const float dt = static_cast<float>(model.rates.physics_step_s);
    // ball: keeps its velocity unless kicked, then loses speed to rolling resistance
    BodyInput& ball = inputs[0];
    ball.vx = static_cast<float>(state.ball.velocity.x);
    ball.vy = static_cast<float>(state.ball.velocity.y);
    ball.omega = static_cast<float>(state.ball.spin_radps);
    for (std::size_t i = 0; i < state.robots.size(); ++i) {
      drive_robot(i, dt);
      try_kick(i);
    }
    {
      // a rolling ball decelerates at c_rr * g and stops for good: Box2D's
      // linear damping alone would never reach zero
      const double speed = std::hypot(static_cast<double>(ball.vx), static_cast<double>(ball.vy));
      const double decel = model.ball.rolling_resistance * detail::kGravity * dt;
      const double scale = speed > decel ? (speed - decel) / speed : 0.0;
      ball.vx = static_cast<float>(ball.vx * scale);
      ball.vy = static_cast<float>(ball.vy * scale);
    }
    for (std::size_t i = 0; i < state.robots.size(); ++i) grip_ball(i, dt);
    physics.ball->SetLinearVelocity({ball.vx, ball.vy});
    physics.ball->SetAngularVelocity(ball.omega);
    for (std::size_t i = 0; i < physics.robots.size(); ++i) {
      physics.robots[i]->SetLinearVelocity({inputs[i + 1].vx, inputs[i + 1].vy});
      physics.robots[i]->SetAngularVelocity(inputs[i + 1].omega);
    }
    if (sink != nullptr) sink->on_step_inputs(state.step, inputs);

    physics.world->Step(dt, model.rates.velocity_iterations, model.rates.position_iterations);
    ++state.step;
    state.time_s = static_cast<double>(state.step) * model.rates.physics_step_s;
    if (contacts.finish_step()) ++state.counters.steps_with_contact;
    read_back();
    record_snapshot();
  }

  /// The message lists this team's channel handed to its robots' percepts.
  std::vector<const std::vector<RadioMessage>*> delivered(std::size_t team) const {
    std::vector<const std::vector<RadioMessage>*> out;
    for (std::size_t i = 0; i < percepts.size(); ++i)
      if (model.robots[i].team.value == team) out.push_back(&percepts[i].radio);
    return out;
  }

  // a body as a snapshot keeps it: Box2D's own floats, so a restore sets the very bits
  struct BodyState {
    b2Vec2 position;
    b2Vec2 centre;  // of mass, Box2D's sweep: what the next step integrates from
    float angle = 0;
    b2Vec2 velocity;
    float omega = 0;
    bool awake = true;
  };
  static BodyState body_state(const b2Body* b) {
    return {b->GetPosition(), b->GetWorldCenter(), b->GetAngle(), b->GetLinearVelocity(),
            b->GetAngularVelocity(), b->IsAwake()};
  }
  static void set_body(b2Body* b, const BodyState& s) {
    // built in place (build_physics_world's `at`), the body already stands there
    if (!(b->GetPosition() == s.position) || b->GetAngle() != s.angle) b->SetTransform(s.position, s.angle);
    // SetTransform derives the centre of mass from the position; rounded in
    // float, that may miss the saved centre by an ulp, and the next step
    // would integrate from another point. Move the position by ulps until
    // the centre is the saved one (Box2D recomputes the position from the
    // centre at the next step, exactly as the uninterrupted run does).
    if (!(b->GetWorldCenter() == s.centre)) {
      for (int dx = -2; dx <= 2; ++dx)
        for (int dy = -2; dy <= 2; ++dy) {
          b2Vec2 p = s.position;
          for (int k = 0; k < std::abs(dx); ++k) p.x = std::nextafter(p.x, dx > 0 ? 1e9f : -1e9f);
          for (int k = 0; k < std::abs(dy); ++k) p.y = std::nextafter(p.y, dy > 0 ? 1e9f : -1e9f);
          b->SetTransform(p, s.angle);
          if (b->GetWorldCenter() == s.centre) goto centred;
        }
      b->SetTransform(s.position, s.angle);  // no nearby position gives it: keep the saved one
    }
  centred:
    b->SetLinearVelocity(s.velocity);
    b->SetAngularVelocity(s.omega);
    b->SetAwake(s.awake);
  }

  const MatchModel& model;
  WorldState& state;
  detail::PhysicsWorld physics;
  ContactCounter contacts;
  detail::Perception perception;
  std::vector<detail::Rng> command_rng;
  std::vector<detail::Rng> perception_rng;
  std::vector<detail::PerceptionNoise> noise;
  std::vector<double> lag_alpha;  // per robot, per step
  std::vector<Vec2> heading;      // unit heading of each robot after the last step
  /// What the core keeps of each robot's latest command besides RobotState::command.
  struct Control {
    double noisy_v_mps = 0.0;  // command with this cycle's motor noise
    double noisy_omega_radps = 0.0;
    bool kick_armed = false;     // fires at the first step the ball is in reach
    double last_radio_s = -1e9;  // sim time of the robot's last message
  };
  std::vector<Control> control;
  std::vector<detail::RadioChannel> radio;  // by team
  std::vector<Percept> percepts;
  std::vector<detail::Snapshot> history;  // ring, indexed by step
  std::vector<BodyInput> inputs;          // ball, then robots
  BodyInputSink* sink = nullptr;
};

Simulation::Simulation(const MatchModel& model) : model_(model) {
  MIDSIZE_ASSERT(model.robots.size() <= static_cast<std::size_t>(detail::kMaxRobots));
  state_.robots.resize(model.robots.size());
  impl_ = std::make_unique<Impl>(model, state_);
  impl_->read_back();
  // fill the whole history with the start, so a delay at t < delay sees the start
  for (detail::Snapshot& s : impl_->history) impl_->write_snapshot(s);
  impl_->make_percepts();
}

Simulation::~Simulation() = default;

CommandResult Simulation::submit(RobotId robot, const Command& c) {
  MIDSIZE_ASSERT(robot.value < model_.robots.size());
  CommandResult result;
  const std::size_t i = robot.value;
  const RobotTypeDef& t = model_.type_of(robot);
  if (!std::isfinite(c.v_mps) || !std::isfinite(c.omega_radps) ||
      !std::isfinite(c.kick_speed_mps) || !std::isfinite(c.pan_rad)) {
    result.accepted = false;
    result.reason = !std::isfinite(c.v_mps)            ? "v_mps is not a finite number"
                    : !std::isfinite(c.omega_radps)    ? "omega_radps is not a finite number"
                    : !std::isfinite(c.kick_speed_mps) ? "kick_speed_mps is not a finite number"
                                                       : "pan_rad is not a finite number";
    ++state_.counters.commands_rejected;
    return result;
  }
  bool clamped = false;
  Command applied;
  applied.v_mps = clamp_counted(c.v_mps, -t.max_reverse_speed_mps, t.max_speed_mps, clamped);
  applied.omega_radps =
      clamp_counted(c.omega_radps, -t.max_omega_radps, t.max_omega_radps, clamped);
  applied.kick_speed_mps = clamp_counted(c.kick_speed_mps, 0.0, t.kick_max_speed_mps, clamped);
  applied.pan_rad = clamp_counted(c.pan_rad, -t.pan_limit_rad, t.pan_limit_rad, clamped);
  if (clamped) {
    result.clamped = true;
    result.reason = "command outside the robot type's limits: clamped";
    ++state_.counters.commands_clamped;
  }
  RobotState& r = state_.robots[i];
  r.command = applied;
  // motor noise: a fresh relative error on each commanded value, per cycle
  detail::Rng& rng = impl_->command_rng[i];
  Impl::Control& ctl = impl_->control[i];
  const double nv = rng.normal();
  const double nw = rng.normal();
  ctl.noisy_v_mps = std::clamp(applied.v_mps * (1.0 + t.command_noise_rel * nv),
                               -t.max_reverse_speed_mps, t.max_speed_mps);
  ctl.noisy_omega_radps = std::clamp(applied.omega_radps * (1.0 + t.command_noise_rel * nw),
                                     -t.max_omega_radps, t.max_omega_radps);
  ctl.kick_armed = applied.kick_speed_mps > 0.0;

  if (!c.radio_payload.empty()) {
    const double now = state_.time_s;
    detail::RadioChannel& channel = impl_->radio[model_.robots[i].team.value];
    if (c.radio_payload.size() > static_cast<std::size_t>(model_.radio.max_payload_bytes)) {
      result.radio = RadioSendStatus::kTooLarge;
      result.reason = "radio payload larger than radio.max_payload_bytes: not sent";
      channel.count_rejected(RadioSendStatus::kTooLarge);
    } else if (now - ctl.last_radio_s < model_.radio.min_interval_s - 1e-9 ||
               ctl.last_radio_s == now) {  // and at most one per cycle
      result.radio = RadioSendStatus::kTooSoon;
      result.reason =
          "radio message within radio.min_interval_s of the last one (or twice in a cycle): not "
          "sent";
      channel.count_rejected(RadioSendStatus::kTooSoon);
    } else {
      channel.send(robot, model_.robots[i].number, c.radio_payload, now);
      ctl.last_radio_s = now;
      result.radio = RadioSendStatus::kQueued;
    }
  }
  return result;
}

void Simulation::step() { impl_->step(); }

void Simulation::close_cycle() {
  ++state_.cycle;
  impl_->make_percepts();
}

void Simulation::advance_cycle() {
  const int n = model_.rates.steps_per_cycle();
  for (int k = 0; k < n; ++k) step();
  close_cycle();
}

const Percept& Simulation::percept(RobotId robot) const { return impl_->percepts[robot.value]; }

const RadioStats& Simulation::radio_stats(TeamId team) const {
  return impl_->radio[team.value].stats();
}

void Simulation::place_ball(Vec2 position_m, Vec2 velocity_mps) {
  impl_->physics.ball->SetTransform(detail::to_b2(position_m.x, position_m.y), 0.0f);
  impl_->physics.ball->SetLinearVelocity(detail::to_b2(velocity_mps.x, velocity_mps.y));
  impl_->physics.ball->SetAngularVelocity(0.0f);
  impl_->physics.ball->SetAwake(true);
  impl_->read_back();
}

void Simulation::place_robot(RobotId robot, Pose2 pose) {
  b2Body* b = impl_->physics.robots[robot.value];
  b->SetTransform(detail::to_b2(pose.x, pose.y), static_cast<float>(pose.theta));
  b->SetLinearVelocity({0.0f, 0.0f});
  b->SetAngularVelocity(0.0f);
  b->SetAwake(true);
  RobotState& r = state_.robots[robot.value];
  r.v_setpoint_mps = 0.0;
  r.omega_setpoint_radps = 0.0;
  impl_->read_back();
}

void Simulation::place_robot(RobotId robot, Pose2 pose, Vec2 velocity_mps, double omega_radps) {
  place_robot(robot, pose);
  b2Body* b = impl_->physics.robots[robot.value];
  b->SetLinearVelocity(detail::to_b2(velocity_mps.x, velocity_mps.y));
  b->SetAngularVelocity(static_cast<float>(omega_radps));
  RobotState& r = state_.robots[robot.value];
  // the motors already drive it so: set-points and the last command's noisy values match
  r.v_setpoint_mps = velocity_mps.dot(heading_vector(pose.theta));
  r.omega_setpoint_radps = omega_radps;
  impl_->control[robot.value].noisy_v_mps = r.v_setpoint_mps;
  impl_->control[robot.value].noisy_omega_radps = omega_radps;
  impl_->read_back();
}

void Simulation::set_body_input_sink(BodyInputSink* sink) { impl_->sink = sink; }

struct SimulationSnapshot::Data {
  const MatchModel* model = nullptr;
  WorldState state;
  std::vector<detail::Rng> command_rng, perception_rng;
  std::vector<detail::PerceptionNoise> noise;
  std::vector<Vec2> heading;
  std::vector<Simulation::Impl::Control> control;
  std::vector<detail::RadioChannel> radio;
  std::vector<Percept> percepts;  // radio payloads point into `radio` here
  std::vector<detail::Snapshot> history;
  std::vector<BodyInput> inputs;
  std::vector<Simulation::Impl::BodyState> bodies;  // ball, then robots
};

double SimulationSnapshot::time_s() const { return data_ ? data_->state.time_s : 0.0; }

SimulationSnapshot Simulation::snapshot() const {
  auto d = std::make_shared<SimulationSnapshot::Data>();
  const Impl& m = *impl_;
  d->model = &model_;
  d->state = state_;
  d->command_rng = m.command_rng;
  d->perception_rng = m.perception_rng;
  d->noise = m.noise;
  d->heading = m.heading;
  d->control = m.control;
  d->percepts = m.percepts;
  for (std::size_t team = 0; team < m.radio.size(); ++team)
    d->radio.push_back(detail::RadioChannel::live_copy(m.radio[team], m.delivered(team)));
  for (std::size_t i = 0; i < d->percepts.size(); ++i) {
    const std::size_t team = model_.robots[i].team.value;
    d->radio[team].rebase(d->percepts[i].radio, m.radio[team]);
  }
  d->history = m.history;
  d->inputs = m.inputs;
  d->bodies.push_back(Impl::body_state(m.physics.ball));
  for (const b2Body* b : m.physics.robots) d->bodies.push_back(Impl::body_state(b));
  SimulationSnapshot out;
  out.data_ = std::move(d);
  return out;
}

void Simulation::restore(const SimulationSnapshot& snapshot) {
  MIDSIZE_ASSERT(!snapshot.empty());
  const SimulationSnapshot::Data& d = *snapshot.data_;
  MIDSIZE_ASSERT(d.model == &model_ || d.model->robots.size() == model_.robots.size());
  Impl& m = *impl_;
  state_ = d.state;
  m.command_rng = d.command_rng;
  m.perception_rng = d.perception_rng;
  m.noise = d.noise;
  m.heading = d.heading;
  m.control = d.control;
  for (std::size_t team = 0; team < m.radio.size(); ++team) {
    std::vector<const std::vector<RadioMessage>*> delivered;
    for (std::size_t i = 0; i < d.percepts.size(); ++i)
      if (model_.robots[i].team.value == team) delivered.push_back(&d.percepts[i].radio);
    m.radio[team].assign_live(d.radio[team], delivered);
  }
  m.percepts = d.percepts;
  for (std::size_t i = 0; i < m.percepts.size(); ++i) {
    const std::size_t team = model_.robots[i].team.value;
    m.radio[team].rebase(m.percepts[i].radio, d.radio[team]);
  }
  m.history = d.history;
  m.inputs = d.inputs;
  // a fresh world: no contact cache, broad-phase tree or sleep timer of the past survives
  std::vector<detail::BodyPlacement> at;
  at.reserve(d.bodies.size());
  for (const Impl::BodyState& b : d.bodies) at.push_back({b.position, b.angle});
  m.physics = detail::build_physics_world(model_, at);
  m.physics.world->SetContactListener(&m.contacts);
  m.contacts.reset();
  Impl::set_body(m.physics.ball, d.bodies[0]);
  for (std::size_t i = 0; i < m.physics.robots.size(); ++i)
    Impl::set_body(m.physics.robots[i], d.bodies[i + 1]);
}

void Simulation::reseed_noise(std::uint64_t seed) {
  for (std::size_t i = 0; i < impl_->command_rng.size(); ++i) {
    impl_->command_rng[i] = detail::Rng(seed, Stream::kCommandNoise, i);
    impl_->perception_rng[i] = detail::Rng(seed, Stream::kPerception, i);
  }
}

std::unique_ptr<Simulation> Simulation::clone() const {
  auto copy = std::make_unique<Simulation>(model_);
  copy->restore(snapshot());
  return copy;
}


namespace {
struct Fnv {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  void bytes(const void* p, std::size_t n) {
    const auto* c = static_cast<const unsigned char*>(p);
    for (std::size_t k = 0; k < n; ++k) {
      h ^= c[k];
      h *= 0x100000001b3ULL;
    }
  }
  template <typename T>
  void value(const T& v) {
    bytes(&v, sizeof v);
  }
  void vec(Vec2 v) {
    value(v.x);
    value(v.y);
  }
  void pose(Pose2 p) {
    value(p.x);
    value(p.y);
    value(p.theta);
  }
};
}  // namespace

std::uint64_t Simulation::hash() const {
  Fnv f;
  f.value(state_.time_s);
  f.value(state_.step);
  f.value(state_.cycle);
  f.vec(state_.ball.position);
  f.vec(state_.ball.velocity);
  f.value(state_.ball.spin_radps);
  // hashed as the int it was before it became an optional id: golden hashes stay
  const int last_touch = state_.ball.last_touch_robot ? state_.ball.last_touch_robot->value : -1;
  f.value(last_touch);
  for (const RobotState& r : state_.robots) {
    f.pose(r.pose);
    f.vec(r.velocity);
    f.value(r.omega_radps);
    f.value(r.pan_rad);
    f.value(r.v_setpoint_mps);
    f.value(r.omega_setpoint_radps);
    f.value(r.kick_ready_time_s);
  }
  f.value(state_.counters.steps_with_contact);
  f.value(state_.counters.commands_clamped);
  f.value(state_.counters.commands_rejected);
  f.value(state_.counters.kicks);
  f.value(state_.counters.ball_touches);
  for (const Percept& p : impl_->percepts) {
    f.pose(p.own_pose);
    f.value(p.odometry_v_mps);
    f.value(p.odometry_omega_radps);
    f.value(p.ball_seen);
    if (p.ball_seen) f.vec(p.ball_position);
    for (const SeenRobot& s : p.teammates) {
      f.vec(s.position);
      f.value(s.number);
    }
    for (const SeenRobot& s : p.opponents) f.vec(s.position);
    for (int k = 0; k < p.range_count; ++k) f.value(p.ranges_m[static_cast<std::size_t>(k)]);
    for (const RadioMessage& m : p.radio) {
      f.value(m.sequence);
      f.value(m.sender.value);
      f.bytes(m.payload.data(), m.payload.size());
    }
  }
  for (const auto& ch : impl_->radio) {
    const RadioStats& s = ch.stats();
    f.value(s.messages_sent);
    f.value(s.deliveries);
    f.value(s.lost_in_outage);
    f.value(s.lost_independent);
  }
  return f.h;
}

}  // namespace midsize::sim
