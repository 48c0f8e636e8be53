#pragma once
/// The immutable description of a match: field, ball, robot types, teams,
/// rates, radio and seed. Built once by the match loader (match_loader.hpp)
/// and passed as `const MatchModel&`; everything that changes lives in
/// WorldState (world_state.hpp).

#include <cstdint>
#include <string>
#include <vector>

#include "midsize/sim/types.hpp"

namespace midsize::sim {

/// Field geometry. Lengths in m, measured between the outer edges of lines.
struct FieldDef {
  std::string preset;                    // preset the values came from ("seed-lab", "msl", or "")
  double length_m = 18.0;                // touch-line length, goal line to goal line
  double width_m = 12.0;                 // goal-line length
  double line_width_m = 0.125;           // painted line width
  double centre_circle_radius_m = 2.0;   // centre circle radius
  double goal_width_m = 2.0;             // inner distance between the posts
  double goal_depth_m = 0.5;             // net depth behind the goal line
  double goal_height_m = 1.0;            // crossbar height (for rendering)
  double post_size_m = 0.125;            // side of the square posts
  double goal_area_depth_m = 0.75;       // goal area, from the goal line
  double goal_area_width_m = 3.5;        // goal area, along the goal line
  double penalty_area_depth_m = 2.25;    // penalty area, from the goal line
  double penalty_area_width_m = 6.5;     // penalty area, along the goal line
  double penalty_mark_distance_m = 3.0;  // penalty mark, from the goal line
  double corner_arc_radius_m = 0.75;     // corner arc radius
  double boundary_m = 1.5;               // run-off between the outer lines and the safety barrier

  double half_length() const { return 0.5 * length_m; }
  double half_width() const { return 0.5 * width_m; }
};

/// The ball: FIFA size 5 by default.
struct BallDef {
  double radius_m = 0.11;
  double mass_kg = 0.43;
  double restitution = 0.6;           // coefficient against robots, posts and barrier
  double friction = 0.2;              // Coulomb friction against other bodies
  double rolling_resistance = 0.035;  // c_rr: deceleration = c_rr * g while rolling
  double spin_damping_per_s = 2.0;    // decay of spin about the vertical axis, 1/s
};

/// How a robot type's front keeps the ball.
enum class BallHandler : std::uint8_t {
  kGuideRail,   // passive V-shaped rail in front (AGILO)
  kFrontPocket  // flat kicker plate between two short bumpers (Sparrow)
};

/// What a robot senses and how badly: the seed's simulator simulates the
/// inaccuracy of state estimation, not the estimation itself.
struct PerceptionDef {
  double fov_deg = 90.0;                // camera opening angle, 0 (blind) .. 360 (omni)
  double range_m = 8.0;                 // farthest object the camera reports
  double own_position_sigma_m = 0.09;   // stationary sigma of the own-position error, per axis
  double own_heading_sigma_rad = 0.05;  // stationary sigma of the own-heading error
  double teammate_sigma_m = 0.25;       // stationary sigma, per axis
  double opponent_sigma_m = 0.25;       // stationary sigma, per axis
  double ball_sigma_m = 0.22;           // stationary sigma, per axis
  double ball_sigma_per_m = 0.0;        // added to ball_sigma_m per metre from the camera
  double correlation_time_s = 1.0;      // Gauss-Markov correlation time of every error
  double false_negative_rate = 0.02;    // chance that a visible object is not reported
  double delay_s = 0.0;                 // percepts describe the world this long ago
  double odometry_sigma_rel = 0.05;     // white relative noise on odometry v and omega
};

/// Infrared near-range sensors, modelled as distance rays in the robot frame.
struct RangeSensorDef {
  int ray_count = 0;          // 0: the type has no range sensors
  double range_m = 0.8;       // longest distance a ray reports
  double spread_deg = 180.0;  // rays are spread evenly over this arc, centred forward
  double sigma_m = 0.01;      // white noise on each reading
};

/// A robot type: the shared, documented parameters of one kind of robot.
struct RobotTypeDef {
  std::string name;
  // body
  double length_m = 0.45;  // footprint along the heading, without the ball handler
  double width_m = 0.40;   // footprint across the heading
  double chamfer_m = 0.0;  // corner chamfer of the footprint
  double height_m = 0.6;   // top-marker height above the carpet
  double mass_kg = 15.0;
  // ball handler at the front
  BallHandler handler = BallHandler::kGuideRail;
  double handler_depth_m = 0.07;   // how far the handler reaches in front of the body
  double handler_mouth_m = 0.30;   // opening between the handler tips
  double handler_throat_m = 0.12;  // width of the flat front between the handler arms
  /// An active handler's grip: the largest acceleration (m/s²) its rollers
  /// give a ball seated at the kicker plate, relative to the robot, pulling it
  /// onto the plate's centre; 0: a passive handler (the ball only rolls and
  /// bounces against it). Released for 0.3 s after each kick.
  double handler_grip_mps2 = 0.0;
  // drive: differential drive commanded with [v, omega]
  double max_speed_mps = 2.0;          // forward
  double max_reverse_speed_mps = 1.0;  // backward
  double max_accel_mps2 = 2.0;         // speeding up
  double max_decel_mps2 = 3.0;         // braking
  double max_omega_radps = 4.0;
  double max_alpha_radps2 = 10.0;
  double response_lag_s = 0.1;      // first-order time constant from command to motor set-point
  double lateral_grip_mps2 = 8.0;   // largest sideways deceleration the wheels provide
  double command_noise_rel = 0.03;  // relative sigma of v and omega, drawn once per cycle
  // kicker
  double kick_max_speed_mps = 4.0;  // ball speed relative to the robot at full power
  double kick_reload_s = 0.5;       // time before the kicker can fire again
  double kick_reach_m = 0.06;       // ball centre beyond the kicker plate still in reach
  // camera
  double pan_limit_rad = 0.0;    // the camera turns within +-pan_limit; 0: fixed
  double pan_speed_radps = 0.0;  // fastest pan
  PerceptionDef perception;
  RangeSensorDef range_sensors;
};

/// Team colours, as the MSL referee names them.
enum class TeamColor : std::uint8_t { kCyan, kMagenta };

/// One robot of the match.
struct RobotDef {
  RobotId id;  // dense index in MatchModel::robots
  TeamId team;
  int number = 1;            // shirt number within the team, 1..99
  int type_index = 0;        // into MatchModel::robot_types
  Pose2 start;               // start pose in the field frame
  PerceptionDef perception;  // the type's perception with the match's overrides
};

/// Who keeps goal: the bots' convention, told to them in the Welcome (the
/// referee has no goalie rule).
enum class GoalieRule : std::uint8_t {
  kLowestNumber,  // the lowest shirt number, when the team has two robots or more
  kNone           // every robot a field player (e.g. the coordination experiments)
};

struct TeamDef {
  std::string name;
  TeamColor color = TeamColor::kCyan;
  GoalieRule goalie = GoalieRule::kLowestNumber;
  std::string token;            // claims this team's robots; "": the server generates one
  std::vector<RobotId> robots;  // in number order
};

struct RatesDef {
  double physics_step_s = 0.01;   // fixed Box2D step
  double control_cycle_s = 0.05;  // percept/command period, a multiple of the step
  int velocity_iterations = 8;
  int position_iterations = 3;
  int steps_per_cycle() const;
};

/// The team radio: unreliable, delayed, teammates only.
struct RadioDef {
  double latency_s = 0.02;        // fixed part of the delivery delay
  double latency_jitter_s = 0.0;  // uniform extra delay in [0, jitter]
  double quality = 1.0;           // share of messages that arrive, 0..1
  double burstiness = 0.5;        // share of the loss caused by outages (rest: independent drops)
  double mean_outage_s = 2.0;     // mean length of an outage
  int max_payload_bytes = 1024;
  double min_interval_s = 0.1;  // a robot may send one message per interval
  int inbox_capacity = 64;      // undelivered messages kept per robot; oldest dropped
};

enum class MatchMode : std::uint8_t { kSync, kRealtime };

/// How the automatic referee takes part: it decides, it only proposes (logs
/// what it would have done while an operator decides), or it is not there.
enum class RefereeMode : std::uint8_t { kActive, kPassive, kOff };

/// The referee's rules and timings (docs/referee.md). [msl] marks values
/// from the MSL rules, [assumed] our choices for an automatic referee.
struct RefereeDef {
  RefereeMode mode = RefereeMode::kActive;
  double half_duration_s = 60.0;     // sim time per half, stoppages included [assumed: demo]
  double half_time_break_s = 5.0;    // sim time between the halves [assumed: demo]
  double restart_delay_s = 1.0;      // STOP to the set-piece command [assumed]
  double prepare_timeout_s = 5.0;    // set-piece command to START, distances kept or not [assumed]
  double kick_timeout_s = 7.0;       // START to play on when the attackers do not kick [msl]
  double opponent_distance_m = 3.0;  // opponents from the ball at a set piece [msl]
  double teammate_distance_m = 2.0;  // the kicker's teammates from the ball [msl]
  double dropped_ball_distance_m = 1.0;  // every robot from a dropped ball [msl]
  double dropped_ball_inset_m = 1.0;     // a dropped ball after an exit, inside the line [assumed]
  double min_kick_travel_m = 0.5;        // ball travel before the kicker may touch it again [msl]
  double stuck_time_s = 8.0;      // no progress of the ball this long: dropped ball [assumed]
  double stuck_radius_m = 0.3;    // "no progress": the ball stays within this radius [assumed]
  double holding_radius_m = 3.0;  // dribbling limit around where the ball was taken [msl]
  double possession_gap_s = 0.3;  // a contact gap shorter than this keeps possession [assumed]
  int refbox_port[2] = {28097, 28098};  // RefBox 2020 endpoint, one loopback port per team
  /// The targetTeam string per team: stock base stations compare it with their
  /// team's multicast group, so the defaults are groups of that form (docs/referee.md).
  std::string refbox_team_id[2] = {"224.16.32.74", "224.16.32.201"};
};

/// One overhead ground-truth camera (docs/groundtruth.md): where it hangs,
/// where it points, and its lens.
struct CameraDef {
  double x_m = 0.0, y_m = 0.0;   // above this field point
  double height_m = 4.5;         // lens centre above the floor
  double yaw_deg = 0.0;          // image +x axis direction in the field frame (0: along field +x)
  double fov_deg = 90.0;         // opening angle along the image width, of the undistorted pinhole
  double k1 = -0.12, k2 = 0.01;  // radial distortion, r_d = r (1 + k1 r² + k2 r⁴), normalized r
};

/// The ground-truth camera system (groundtruth/, docs/groundtruth.md).
/// The highest player number the ground-truth cameras' top marker encodes (four bits, 0 unused).
inline constexpr int kMaxGroundTruthMarkerNumber = 15;

struct GroundTruthDef {
  std::string preset;         // config/groundtruth/<preset>.yaml it came from ("" if none)
  bool live = false;          // run in this match even in sync mode (realtime always runs it)
  bool global_state = false;  // robots get the detections in their percepts
  double rate_hz = 15.0;      // frames per second per camera [seed]
  int image_width_px = 780, image_height_px = 580;
  std::vector<CameraDef> cameras;
  // realism: the eval and the benchmark use these defaults
  double noise_sigma = 4.0;             // per-pixel sensor noise, grey levels of 255
  double illumination_variation = 0.2;  // brightness varies by ± this share across the field
  double exposure_s = 0.01;             // motion blur: objects move during this time
};

struct MatchModel {
  std::string name;
  std::string source_file;  // where it was loaded from ("" for strings)
  std::uint64_t seed = 1;   // the master seed of every random stream
  MatchMode mode = MatchMode::kSync;
  double duration_s = 60.0;  // sim time an in-process run lasts
  FieldDef field;
  BallDef ball;
  RatesDef rates;
  RadioDef radio;
  std::vector<RobotTypeDef> robot_types;
  TeamDef teams[2];
  std::string control_token;  // the server's control role; "": the server generates one
  std::string referee_token;  // the manual referee role; "": the server generates one
  RefereeDef referee;
  GroundTruthDef groundtruth;
  std::vector<RobotDef> robots;  // RobotId order

  const RobotTypeDef& type_of(RobotId id) const {
    return robot_types[static_cast<std::size_t>(robots[id.value].type_index)];
  }
};

}  // namespace midsize::sim
