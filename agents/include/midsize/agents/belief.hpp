#pragma once
/// A robot's belief state (the seed's Ch. 2.1.2): Gaussian estimates of its
/// own dynamic pose, the ball, its teammates and the opponents, from its own
/// percepts (Kalman filters) and its teammates' SharedBelief messages heard
/// on the radio. Every time is sim time from the percepts; nothing here
/// reads a clock.

#include <Eigen/Core>
#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <vector>

#include "midsize/agents/kalman.hpp"
#include "midsize/v1/midsize.pb.h"
#include "midsize/v1/team.pb.h"

namespace midsize::agents {

/// What a bot knows of its own sensors (the seed's Ch. 7.4.1 figures by
/// default, but for the ball: an error growing with the distance, 0.22 m at
/// 4.75 m), and how long unconfirmed knowledge is trusted.
struct SensorModel {
  double own_position_sigma_m = 0.09;
  double own_heading_sigma_rad = 0.05;
  double ball_sigma_m = 0.03;
  double ball_sigma_per_m = 0.04;  // added to ball_sigma_m per metre of distance
  double teammate_sigma_m = 0.25;
  double opponent_sigma_m = 0.25;
  double radio_timeout_s = 1.0;     // a teammate's message older than this is forgotten
  double ball_timeout_s = 8.0;      // a ball nobody has seen for this long is unknown
  double opponent_timeout_s = 1.5;  // an opponent track nobody confirmed for this long is dropped
};

/// A point estimate in the field frame: mean, covariance, when last observed.
struct PointEstimate {
  Eigen::Vector2d position = Eigen::Vector2d::Zero();        // m
  Eigen::Vector2d velocity = Eigen::Vector2d::Zero();        // m/s
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Identity();  // m²
  double last_seen_s = -1e9;                                 // sim time of the latest observation
};

/// A teammate as this robot believes it: from its radio message when one is
/// fresh, else from seeing it.
struct TeammateEstimate {
  std::uint32_t number = 0;
  PointEstimate point;
  double theta_rad = 0;
  bool heading_known = false;  // only the radio tells a teammate's heading
  v1::Intention intention = v1::INTENTION_UNSPECIFIED;
  std::optional<v1::SharedBelief> message;  // its latest accepted message
  double message_time_s = -1e9;             // when it was sent
};

class BeliefState {
 public:
  BeliefState(const v1::Welcome& welcome, SensorModel sensors = {});

  /// The robot's own percept of this cycle (sets the belief's time).
  void update(const v1::Percept& percept);
  /// A teammate's message, already checked (radio.hpp); `sent_s` is its send time.
  void hear(const v1::SharedBelief& message, double sent_s);

  double now_s() const { return now_s_; }
  bool started() const { return started_; }
  std::uint32_t team() const { return team_; }
  std::uint32_t number() const { return number_; }

  /// Own pose now: x, y (m), theta (rad), and its covariance.
  Eigen::Vector3d own_pose() const { return pose_now_; }
  Eigen::Vector2d own_velocity() const { return velocity_now_; }
  Eigen::Matrix3d own_covariance() const { return pose_cov_; }
  double own_speed_mps() const { return speed_mps_; }
  double own_omega_radps() const { return omega_radps_; }

  bool ball_known() const;
  /// The ball now (predicted from its latest observation by anyone).
  PointEstimate ball() const;
  /// Time since the robot itself last saw the ball.
  double ball_unseen_by_me_s() const { return now_s_ - ball_seen_by_me_s_; }

  /// Teammates known now, in order of number (the robot itself left out).
  std::vector<TeammateEstimate> teammates() const;
  /// Opponent tracks confirmed within the timeout, predicted to now.
  std::vector<PointEstimate> opponents() const;

  /// This robot's belief as a radio message (sequence and intention set by the caller).
  v1::SharedBelief to_shared() const;
  /// This robot's belief as telemetry (intention and times set by the caller).
  void fill(v1::Telemetry& telemetry) const;

  const SensorModel& sensors() const { return sensors_; }

 private:
  struct OdometrySample {
    double t_s, v_mps, omega_radps;
  };
  struct OpponentTrack {
    PointFilter filter{1.5};
    double last_seen_s = 0;
  };
  void update_pose(const v1::Percept& p);
  void observe_opponent(double t_s, const Eigen::Vector2d& z, double sigma_m);

  SensorModel sensors_;
  std::uint32_t team_ = 0, number_ = 0;
  bool started_ = false;
  double now_s_ = 0;
  // own pose: an EKF on (x, y, theta) at the percepts' observation time,
  // carried to now with the odometry since then
  bool pose_init_ = false;
  double pose_t_s_ = 0;
  Eigen::Vector3d pose_ = Eigen::Vector3d::Zero();
  Eigen::Matrix3d pose_cov_ = Eigen::Matrix3d::Identity();
  Eigen::Vector3d pose_now_ = Eigen::Vector3d::Zero();
  Eigen::Vector2d velocity_now_ = Eigen::Vector2d::Zero();
  double speed_mps_ = 0, omega_radps_ = 0;
  std::deque<OdometrySample> odometry_;
  PointFilter ball_{1.0};
  int ball_misses_ = 0;  // cycles in a row the ball should have been in view and was not
  double fov_rad_ = 0, range_m_ = 0;
  Eigen::Vector2d ball_bound_m_{1e9, 1e9};  // the barrier, less the ball's radius: |x|, |y| limits
  double ball_seen_by_me_s_ = -1e9;
  double ball_seen_s_ = -1e9;
  std::map<std::uint32_t, PointFilter> seen_teammates_;
  std::map<std::uint32_t, double> seen_teammate_time_;
  std::map<std::uint32_t, TeammateEstimate> heard_;
  std::vector<OpponentTrack> opponents_;
};

}  // namespace midsize::agents
