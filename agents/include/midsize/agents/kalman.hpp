#pragma once
/// A constant-velocity Kalman filter for a point on the field (the ball, an
/// opponent, a teammate heard on the radio): mean and covariance of
/// position and velocity, predicted to any sim time and corrected by
/// position observations (work in progress for the belief state, Ch. 2.1.2).

#include <Eigen/Core>

namespace midsize::agents {

class PointFilter {
 public:
  /// `accel_sigma`: how hard the point may change its velocity, m/s².
  explicit PointFilter(double accel_sigma_mps2 = 2.0) : q_(accel_sigma_mps2) {}

  bool initialized() const { return initialized_; }
  double time_s() const { return t_; }
  /// Moves the estimate forward to `t_s` (never back).
  void predict(double t_s);
  /// A position seen at `t_s` with isotropic standard deviation `sigma_m`.
  void observe(double t_s, const Eigen::Vector2d& position, double sigma_m);

  Eigen::Vector2d position() const { return x_.head<2>(); }
  Eigen::Vector2d velocity() const { return x_.tail<2>(); }
  Eigen::Matrix2d position_covariance() const { return p_.topLeftCorner<2, 2>(); }

 private:
  double q_;
  bool initialized_ = false;
  double t_ = 0.0;
  Eigen::Vector4d x_ = Eigen::Vector4d::Zero();
  Eigen::Matrix4d p_ = Eigen::Matrix4d::Identity();
};

}  // namespace midsize::agents
