#pragma once
/// What the ground-truth cameras detect: a frame of robot and ball
/// detections, per camera and merged, and the colour marker they read. Plain
/// data without OpenCV, so whoever passes frames on (the wire, the match
/// core, the server) does not pull in the camera pipeline.

#include <cstdint>
#include <string>
#include <vector>

#include "midsize/sim/match_model.hpp"

namespace midsize::groundtruth {

/// The top marker (robot frame, x forward): a team-coloured centre disc and
/// four code discs, yellow (1) or blue (0); bit k is the disc at
/// kCodeAnglesDeg[k]. The front pair is narrower than the back pair, which
/// gives the heading.
inline constexpr double kCentreRadiusM = 0.05;
inline constexpr double kCodeRadiusM = 0.04;
inline constexpr double kCodeDistanceM = 0.13;
inline constexpr double kCodeAnglesDeg[4] = {55.0, -55.0, -135.0, 135.0};
inline constexpr double kPatternRadiusM = kCodeDistanceM + kCodeRadiusM;
inline constexpr std::uint32_t kMaxMarkerNumber = sim::kMaxGroundTruthMarkerNumber;  // four bits, 0 unused

struct RobotDetection {
  int team = 0;
  std::uint32_t number = 0;
  double x_m = 0, y_m = 0, theta_rad = 0;
  double confidence = 0;  // 0..1: fit of the pattern, all four code discs seen
  int camera = -1;        // the camera it came from (merged: the most confident)
  double pixel_u = 0, pixel_v = 0;
  double height_m = 0;  // the marker height it was projected at
};

struct BallDetection {
  double x_m = 0, y_m = 0;
  double confidence = 0;  // the seen share of the ball's expected area, at most 1
  int camera = -1;
  double pixel_u = 0, pixel_v = 0;
  double area_px = 0;
};

/// What the pipeline passed over, for counting bad input.
struct DetectionCounts {
  std::uint64_t blobs = 0;
  std::uint64_t rejected_blobs = 0;    // size or shape not a marker or ball
  std::uint64_t rejected_groups = 0;   // a centre disc without a readable, known code
  std::uint64_t partial_patterns = 0;  // three code discs: low confidence
};

struct CameraFrame {
  int camera = 0;
  std::vector<RobotDetection> robots;
  std::vector<BallDetection> balls;
  DetectionCounts counts;
};

struct Frame {
  std::uint64_t number = 0;     // counts camera cycles from 0
  double capture_time_s = 0.0;  // sim time of the physics step it was taken at
  std::vector<CameraFrame> cameras;
  std::vector<RobotDetection> robots;  // merged over the cameras, by team and number
  std::vector<BallDetection> balls;    // merged
};

/// Where the ground truth goes as SSL-Vision datagrams (ssl_vision.hpp sends them).
struct SslVisionTarget {
  std::string address = "127.0.0.1";  // unicast loopback by default
  std::uint16_t port = 10006;
  bool multicast = false;  // 224.5.23.2 on the loopback interface (address ignored)
  /// t_capture and t_sent: Unix time as the SSL-Vision protocol defines them
  /// (when the physics step was taken, when the datagram left), or the sim time.
  enum class Clock { kUnix, kSim } clock = Clock::kUnix;
};

}  // namespace midsize::groundtruth
