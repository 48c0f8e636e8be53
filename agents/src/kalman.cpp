#include "midsize/agents/kalman.hpp"

#include <Eigen/Dense>

namespace midsize::agents {

void PointFilter::predict(double t_s) {
  if (!initialized_ || t_s <= t_) return;
  const double dt = t_s - t_;
  Eigen::Matrix4d f = Eigen::Matrix4d::Identity();
  f(0, 2) = f(1, 3) = dt;
  // white acceleration noise: the discrete process noise of a constant-velocity model
  const double q = q_ * q_, dt2 = dt * dt, dt3 = dt2 * dt, dt4 = dt3 * dt;
  Eigen::Matrix4d qm = Eigen::Matrix4d::Zero();
  for (int k = 0; k < 2; ++k) {
    qm(k, k) = q * dt4 / 4.0;
    qm(k, k + 2) = qm(k + 2, k) = q * dt3 / 2.0;
    qm(k + 2, k + 2) = q * dt2;
  }
  x_ = f * x_;
  p_ = f * p_ * f.transpose() + qm;
  t_ = t_s;
}

void PointFilter::observe(double t_s, const Eigen::Vector2d& z, double sigma_m) {
  const double r = sigma_m * sigma_m;
  if (!initialized_) {
    x_ << z.x(), z.y(), 0.0, 0.0;
    p_ = Eigen::Matrix4d::Zero();
    p_(0, 0) = p_(1, 1) = r;
    p_(2, 2) = p_(3, 3) = 4.0;  // unknown speed: a few m/s
    t_ = t_s;
    initialized_ = true;
    return;
  }
  predict(t_s);
  Eigen::Matrix<double, 2, 4> h = Eigen::Matrix<double, 2, 4>::Zero();
  h(0, 0) = h(1, 1) = 1.0;
  const Eigen::Matrix2d s = h * p_ * h.transpose() + r * Eigen::Matrix2d::Identity();
  const Eigen::Matrix<double, 4, 2> k = p_ * h.transpose() * s.inverse();
  x_ += k * (z - h * x_);
  p_ = (Eigen::Matrix4d::Identity() - k * h) * p_;
}

}  // namespace midsize::agents
