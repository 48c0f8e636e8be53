#include "midsize/agents/belief.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numbers>

#include "detail/geometry.hpp"

namespace midsize::agents {
namespace {

using detail::wrap_angle;

// A ball observation this far from the prediction is a new motion (a kick,
// a bounce): the filter starts again from it.
constexpr double kBallResetM = 0.9;
// A teammate's ball estimate is fused only while the teammate saw it itself this recently.
constexpr double kFreshRadioBallS = 0.3;
constexpr double kOpponentGateM = 0.8;
constexpr std::size_t kMaxOpponentTracks = 8;
constexpr double kSeenTeammateTimeoutS = 1.0;
// The ball believed well inside the camera's view but not reported this
// many cycles in a row (false negatives are a few per cent): it is not there.
constexpr int kBallMissesToForget = 4;
constexpr double kPlacedBallSigmaM = 0.02;  // the referee's spot: where the ball is held
constexpr double kBallAccelSigma = 1.0;     // m/s²: rolling; kicks reset the filter

Eigen::Matrix2d isotropic(double sigma_m) {
  return sigma_m * sigma_m * Eigen::Matrix2d::Identity();
}

Eigen::Matrix2d covariance_of(double sx_m, double sy_m, double rho) {
  Eigen::Matrix2d c;
  c << sx_m * sx_m, rho * sx_m * sy_m, rho * sx_m * sy_m, sy_m * sy_m;
  return c;
}

std::int32_t mm(double m) {
  return static_cast<std::int32_t>(std::lround(std::clamp(m, -1e5, 1e5) * 1000.0));
}
std::uint32_t umm(double m) {
  return static_cast<std::uint32_t>(std::lround(std::clamp(m, 0.0, 1e5) * 1000.0));
}

/// Standard deviations and correlation (per mille) of a 2x2 covariance.
void split(const Eigen::Matrix2d& c, std::uint32_t& sx, std::uint32_t& sy, std::int32_t& rho) {
  const double a = std::sqrt(std::max(c(0, 0), 0.0)), b = std::sqrt(std::max(c(1, 1), 0.0));
  sx = umm(a);
  sy = umm(b);
  rho = a > 0 && b > 0 ? static_cast<std::int32_t>(
                             std::lround(std::clamp(c(0, 1) / (a * b), -1.0, 1.0) * 1000.0))
                       : 0;
}

void set_point(v1::PointBelief& out, const PointEstimate& e, double now_s) {
  out.mutable_position()->set_x(e.position.x());
  out.mutable_position()->set_y(e.position.y());
  out.mutable_velocity()->set_x(e.velocity.x());
  out.mutable_velocity()->set_y(e.velocity.y());
  out.set_var_xx(e.covariance(0, 0));
  out.set_var_xy(e.covariance(0, 1));
  out.set_var_yy(e.covariance(1, 1));
  out.set_age_s(std::max(0.0, now_s - e.last_seen_s));
}

}  // namespace

BeliefState::BeliefState(const v1::Welcome& welcome, SensorModel sensors)
    : sensors_(sensors), team_(welcome.team()), number_(welcome.number()) {
  const v1::FieldGeometry& f = welcome.match().field();
  const double ball_r = welcome.match().ball_radius_m();
  if (f.length_m() > 0 && f.width_m() > 0)
    ball_bound_m_ = {f.length_m() / 2 + f.boundary_m() - ball_r,
                     f.width_m() / 2 + f.boundary_m() - ball_r};
  for (const v1::RobotInfo& r : welcome.match().robots()) {
    if (r.team() == team_ && r.number() == number_) {
      pose_ << r.start().x(), r.start().y(), r.start().theta();
      pose_now_ = pose_;
      for (const v1::RobotTypeParams& t : welcome.match().robot_types()) {
        if (t.name() != r.type()) continue;
        fov_rad_ = t.fov_deg() * std::numbers::pi / 180.0;
        range_m_ = t.range_m();
      }
      // the match file may give this robot another camera than its type's
      if (r.has_fov_deg()) fov_rad_ = r.fov_deg() * std::numbers::pi / 180.0;
      if (r.has_range_m()) range_m_ = r.range_m();
    }
  }
}

void BeliefState::update(const v1::Percept& p) {
  now_s_ = p.sim_time_s();
  started_ = true;
  update_pose(p);
  const double t_obs = std::min(p.observed_time_s(), now_s_);
  if (p.ball_seen()) {
    const Eigen::Vector2d z(p.ball_position().x(), p.ball_position().y());
    if (ball_.initialized()) {
      PointFilter probe = ball_;
      probe.predict(t_obs);
      if ((probe.position() - z).norm() > kBallResetM) ball_ = PointFilter(kBallAccelSigma);
    }
    ball_misses_ = 0;
    const double distance = (z - own_pose().head<2>()).norm();
    ball_.observe(std::max(t_obs, ball_.initialized() ? ball_.time_s() : t_obs), z,
                  sensors_.ball_sigma_m + sensors_.ball_sigma_per_m * distance);
    ball_seen_by_me_s_ = ball_seen_s_ = t_obs;
  } else if (ball_known() && fov_rad_ > 0) {
    // negative information: where we believe the ball, we should see it
    const Eigen::Vector2d b = ball().position;
    const double d = (b - pose_now_.head<2>()).norm();
    const double off = std::abs(detail::wrap_angle(detail::bearing(pose_now_.head<2>(), b) -
                                                   pose_now_.z() - p.camera_pan_rad()));
    if (d > 0.5 && d < 0.8 * range_m_ && off < 0.5 * fov_rad_ - 0.15) {
      if (++ball_misses_ >= kBallMissesToForget) {
        ball_ = PointFilter(kBallAccelSigma);
        ball_seen_s_ = -1e9;
        ball_misses_ = 0;
      }
    } else {
      ball_misses_ = 0;
    }
  }
  // the referee's word: while a set piece is prepared the ball is held on
  // its spot, whether seen or not (a ball that went out is placed there)
  const v1::RefereeState& ref = p.referee();
  if (ref.state() == v1::GAME_STATE_RUNNING && ref.play() == v1::PLAY_STATE_PREPARING &&
      ref.has_designated_position()) {
    const Eigen::Vector2d spot(ref.designated_position().x(), ref.designated_position().y());
    ball_ = PointFilter(kBallAccelSigma);
    ball_.observe(now_s_, spot, kPlacedBallSigmaM);
    ball_seen_s_ = now_s_;
    ball_misses_ = 0;
  }
  for (const v1::SeenRobot& r : p.teammates()) {
    if (r.number() == 0 || r.number() == number_) continue;
    auto [it, fresh] = seen_teammates_.try_emplace(r.number(), PointFilter(1.5));
    it->second.observe(std::max(t_obs, it->second.initialized() ? it->second.time_s() : t_obs),
                       {r.position().x(), r.position().y()}, sensors_.teammate_sigma_m);
    seen_teammate_time_[r.number()] = t_obs;
  }
  for (const v1::SeenRobot& r : p.opponents()) {
    observe_opponent(t_obs, {r.position().x(), r.position().y()}, sensors_.opponent_sigma_m);
  }
  std::erase_if(opponents_, [&](const OpponentTrack& t) {
    return now_s_ - t.last_seen_s > sensors_.opponent_timeout_s;
  });
  std::erase_if(heard_, [&](const auto& kv) {
    return now_s_ - kv.second.message_time_s > sensors_.radio_timeout_s;
  });
}

void BeliefState::update_pose(const v1::Percept& p) {
  odometry_.push_back({p.sim_time_s(), p.odometry_v_mps(), p.odometry_omega_radps()});
  while (odometry_.size() > 1 && odometry_.front().t_s < p.sim_time_s() - 1.0)
    odometry_.pop_front();
  speed_mps_ = p.odometry_v_mps();
  omega_radps_ = p.odometry_omega_radps();
  // dead reckoning from `from` to `to` with the odometry readings: a reading
  // at time t describes the motion of the cycle that ends at t
  auto carry = [&](Eigen::Vector3d x, double from, double to, Eigen::Matrix3d* cov) {
    double t = from;
    for (std::size_t i = 0; i < odometry_.size() && t < to; ++i) {
      const OdometrySample& s = odometry_[i];
      if (s.t_s <= t && i + 1 < odometry_.size()) continue;
      const double until = i + 1 < odometry_.size() ? std::min(s.t_s, to) : to;
      const double dt = until - t;
      if (dt <= 0) continue;
      const double heading = x.z() + 0.5 * s.omega_radps * dt;
      x.x() += s.v_mps * dt * std::cos(heading);
      x.y() += s.v_mps * dt * std::sin(heading);
      x.z() = wrap_angle(x.z() + s.omega_radps * dt);
      if (cov) {
        Eigen::Matrix3d f = Eigen::Matrix3d::Identity();
        f(0, 2) = -s.v_mps * dt * std::sin(heading);
        f(1, 2) = s.v_mps * dt * std::cos(heading);
        const double qd = std::pow(0.05 * s.v_mps * dt, 2) + 1e-4 * dt;
        const double qa = std::pow(0.05 * s.omega_radps * dt, 2) + 5e-4 * dt;
        *cov = f * *cov * f.transpose();
        (*cov)(0, 0) += qd;
        (*cov)(1, 1) += qd;
        (*cov)(2, 2) += qa;
      }
      t = until;
    }
    return x;
  };
  const double t_obs = std::min(p.observed_time_s(), p.sim_time_s());
  const Eigen::Vector3d z(p.own_pose().x(), p.own_pose().y(), p.own_pose().theta());
  const Eigen::Vector3d r(sensors_.own_position_sigma_m * sensors_.own_position_sigma_m,
                          sensors_.own_position_sigma_m * sensors_.own_position_sigma_m,
                          sensors_.own_heading_sigma_rad * sensors_.own_heading_sigma_rad);
  if (!pose_init_) {
    pose_ = z;
    pose_cov_ = r.asDiagonal();
    pose_init_ = true;
  } else {
    if (t_obs > pose_t_s_) pose_ = carry(pose_, pose_t_s_, t_obs, &pose_cov_);
    const Eigen::Matrix3d s = pose_cov_ + Eigen::Matrix3d(r.asDiagonal());
    const Eigen::Matrix3d k = pose_cov_ * s.inverse();
    Eigen::Vector3d innovation = z - pose_;
    innovation.z() = wrap_angle(innovation.z());
    pose_ += k * innovation;
    pose_.z() = wrap_angle(pose_.z());
    pose_cov_ = (Eigen::Matrix3d::Identity() - k) * pose_cov_;
    // the percept's error is correlated over about a second, so the filter
    // must not believe it averages away: keep at least a quarter of it
    for (int i = 0; i < 3; ++i) pose_cov_(i, i) = std::max(pose_cov_(i, i), 0.25 * r(i));
  }
  pose_t_s_ = t_obs;
  pose_now_ = carry(pose_, t_obs, p.sim_time_s(), nullptr);
  velocity_now_ = speed_mps_ * detail::unit(pose_now_.z());
}

void BeliefState::observe_opponent(double t_s, const Eigen::Vector2d& z, double sigma_m) {
  OpponentTrack* best = nullptr;
  double best_d = kOpponentGateM;
  for (OpponentTrack& t : opponents_) {
    PointFilter probe = t.filter;
    probe.predict(t_s);
    const double d = (probe.position() - z).norm();
    if (d < best_d) {
      best_d = d;
      best = &t;
    }
  }
  if (!best) {
    if (opponents_.size() >= kMaxOpponentTracks) return;
    opponents_.emplace_back();
    best = &opponents_.back();
  }
  best->filter.observe(std::max(t_s, best->filter.initialized() ? best->filter.time_s() : t_s), z,
                       sigma_m);
  best->last_seen_s = std::max(best->last_seen_s, t_s);
}

void BeliefState::hear(const v1::SharedBelief& m, double sent_s) {
  const double stamp = m.stamp_ms() / 1000.0;
  TeammateEstimate& e = heard_[m.sender()];
  e.number = m.sender();
  e.message = m;
  e.message_time_s = sent_s;
  e.intention = m.intention();
  e.heading_known = true;
  e.theta_rad = m.pose().theta_mrad() / 1000.0;
  e.point.position = {m.pose().x_mm() / 1000.0, m.pose().y_mm() / 1000.0};
  e.point.velocity = {m.pose().vx_mmps() / 1000.0, m.pose().vy_mmps() / 1000.0};
  e.point.covariance = covariance_of(m.pose().sigma_x_mm() / 1000.0, m.pose().sigma_y_mm() / 1000.0,
                                     m.pose().rho_permille() / 1000.0);
  e.point.last_seen_s = stamp;
  // the sender's own fresh sight of the ball is an observation for us too
  if (m.has_ball() && m.ball().age_ms() / 1000.0 <= kFreshRadioBallS) {
    const Eigen::Vector2d bv(m.ball().vx_mmps() / 1000.0, m.ball().vy_mmps() / 1000.0);
    Eigen::Vector2d z(m.ball().x_mm() / 1000.0, m.ball().y_mm() / 1000.0);
    const double sigma = std::max(m.ball().sigma_x_mm(), m.ball().sigma_y_mm()) / 1000.0;
    double t = stamp;
    if (ball_.initialized() && t < ball_.time_s()) {
      z = detail::roll_ball(z, bv, ball_.time_s() - t, nullptr);
      t = ball_.time_s();
    }
    if (ball_.initialized()) {
      PointFilter probe = ball_;
      probe.predict(t);
      if ((probe.position() - z).norm() > kBallResetM) {
        // disagreement: trust our own recent sight over a teammate's
        if (now_s_ - ball_seen_by_me_s_ < kFreshRadioBallS) return;
        ball_ = PointFilter(kBallAccelSigma);
      }
    }
    ball_.observe(t, z, std::max(sigma, 0.05));
    ball_seen_s_ = std::max(ball_seen_s_, stamp - m.ball().age_ms() / 1000.0);
  }
  for (const v1::RadioOpponent& o : m.opponents()) {
    if (now_s_ - stamp > kFreshRadioBallS) break;
    observe_opponent(stamp, {o.x_mm() / 1000.0, o.y_mm() / 1000.0},
                     std::max(0.05, o.sigma_mm() / 1000.0));
  }
}

bool BeliefState::ball_known() const {
  return ball_.initialized() && now_s_ - ball_seen_s_ <= sensors_.ball_timeout_s;
}

PointEstimate BeliefState::ball() const {
  PointEstimate e;
  if (!ball_.initialized()) return e;
  PointFilter f = ball_;
  f.predict(now_s_);
  e.position =
      detail::roll_ball(ball_.position(), ball_.velocity(), now_s_ - ball_.time_s(), &e.velocity);
  // the barrier stops a ball believed to roll on (it is dead, and
  // the referee will place it)
  const Eigen::Vector2d inside = e.position.cwiseMax(-ball_bound_m_).cwiseMin(ball_bound_m_);
  if (inside != e.position) {
    e.position = inside;
    e.velocity.setZero();
  }
  e.covariance = f.position_covariance();
  e.last_seen_s = ball_seen_s_;
  return e;
}

std::vector<TeammateEstimate> BeliefState::teammates() const {
  std::map<std::uint32_t, TeammateEstimate> out;
  for (const auto& [n, f] : seen_teammates_) {
    const auto t = seen_teammate_time_.find(n);
    if (t == seen_teammate_time_.end() || now_s_ - t->second > kSeenTeammateTimeoutS) continue;
    PointFilter g = f;
    g.predict(now_s_);
    TeammateEstimate e;
    e.number = n;
    e.point.position = g.position();
    e.point.velocity = g.velocity();
    e.point.covariance = g.position_covariance();
    e.point.last_seen_s = t->second;
    out[n] = e;
  }
  for (const auto& [n, h] : heard_) {
    if (now_s_ - h.message_time_s > sensors_.radio_timeout_s) continue;
    TeammateEstimate e = h;
    const double dt = std::max(0.0, now_s_ - h.point.last_seen_s);
    e.point.position += dt * h.point.velocity;
    e.point.covariance += isotropic(0.5 * dt);
    out[n] = e;  // its own word beats our sight of it
  }
  std::vector<TeammateEstimate> v;
  for (auto& [n, e] : out) v.push_back(std::move(e));
  return v;
}

std::vector<PointEstimate> BeliefState::opponents() const {
  std::vector<PointEstimate> v;
  for (const OpponentTrack& t : opponents_) {
    PointFilter f = t.filter;
    f.predict(now_s_);
    PointEstimate e;
    e.position = f.position();
    e.velocity = f.velocity();
    e.covariance = f.position_covariance();
    e.last_seen_s = t.last_seen_s;
    v.push_back(e);
  }
  return v;
}

v1::SharedBelief BeliefState::to_shared() const {
  v1::SharedBelief m;
  m.set_sender(number_);
  m.set_stamp_ms(static_cast<std::uint32_t>(std::lround(std::max(0.0, now_s_) * 1000.0)));
  v1::RadioPose& pose = *m.mutable_pose();
  pose.set_x_mm(mm(pose_now_.x()));
  pose.set_y_mm(mm(pose_now_.y()));
  pose.set_theta_mrad(static_cast<std::int32_t>(std::lround(pose_now_.z() * 1000.0)));
  pose.set_vx_mmps(mm(velocity_now_.x()));
  pose.set_vy_mmps(mm(velocity_now_.y()));
  std::uint32_t sx, sy;
  std::int32_t rho;
  split(pose_cov_.topLeftCorner<2, 2>(), sx, sy, rho);
  pose.set_sigma_x_mm(sx);
  pose.set_sigma_y_mm(sy);
  pose.set_rho_permille(rho);
  pose.set_sigma_theta_mrad(umm(std::sqrt(std::max(0.0, pose_cov_(2, 2)))));
  if (ball_known()) {
    const PointEstimate b = ball();
    v1::RadioBall& rb = *m.mutable_ball();
    rb.set_x_mm(mm(b.position.x()));
    rb.set_y_mm(mm(b.position.y()));
    rb.set_vx_mmps(mm(b.velocity.x()));
    rb.set_vy_mmps(mm(b.velocity.y()));
    split(b.covariance, sx, sy, rho);
    rb.set_sigma_x_mm(sx);
    rb.set_sigma_y_mm(sy);
    rb.set_rho_permille(rho);
    rb.set_age_ms(static_cast<std::uint32_t>(
        std::lround(std::clamp(ball_unseen_by_me_s(), 0.0, 60.0) * 1000.0)));
  }
  // the four opponents nearest to this robot
  std::vector<PointEstimate> opp = opponents();
  std::sort(opp.begin(), opp.end(), [&](const PointEstimate& a, const PointEstimate& b) {
    return (a.position - pose_now_.head<2>()).squaredNorm() <
           (b.position - pose_now_.head<2>()).squaredNorm();
  });
  for (std::size_t i = 0; i < opp.size() && i < 4; ++i) {
    v1::RadioOpponent& o = *m.add_opponents();
    o.set_x_mm(mm(opp[i].position.x()));
    o.set_y_mm(mm(opp[i].position.y()));
    o.set_sigma_mm(umm(std::sqrt(std::max(opp[i].covariance(0, 0), opp[i].covariance(1, 1)))));
  }
  return m;
}

void BeliefState::fill(v1::Telemetry& t) const {
  t.mutable_own_pose()->set_x(pose_now_.x());
  t.mutable_own_pose()->set_y(pose_now_.y());
  t.mutable_own_pose()->set_theta(pose_now_.z());
  t.mutable_own_velocity()->set_x(velocity_now_.x());
  t.mutable_own_velocity()->set_y(velocity_now_.y());
  t.set_own_var_xx(pose_cov_(0, 0));
  t.set_own_var_xy(pose_cov_(0, 1));
  t.set_own_var_yy(pose_cov_(1, 1));
  t.set_own_var_theta(pose_cov_(2, 2));
  t.set_ball_known(ball_known());
  if (ball_known()) set_point(*t.mutable_ball(), ball(), now_s_);
  for (const TeammateEstimate& m : teammates()) {
    set_point(*t.add_teammates(), m.point, now_s_);
    t.add_teammate_numbers(m.number);
  }
  for (const PointEstimate& o : opponents()) set_point(*t.add_opponents(), o, now_s_);
}

}  // namespace midsize::agents
