#pragma once
/// `midsize-groundtruth eval`: the pipeline's detections against the
/// simulator's exact state (docs/groundtruth.md, "Accuracy").

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "midsize/groundtruth/groundtruth.hpp"

namespace midsize::groundtruth {

struct Accuracy {
  std::uint64_t frames = 0;
  std::uint64_t expected_objects = 0;  // robots and balls that should have been seen
  std::uint64_t expected_robots = 0, expected_balls = 0;
  std::uint64_t robot_detections = 0, ball_detections = 0;
  std::uint64_t robot_fp = 0, robot_fn = 0, ball_fp = 0, ball_fn = 0;
  std::uint64_t identity_swaps = 0;  // a detection naming a robot at another robot's place
  std::vector<double> pos_err_cm, orient_err_deg, ball_err_cm;
  DetectionCounts counts;

  void add(const Frame& frame, const sim::MatchModel& model, const sim::WorldState& truth,
           const std::vector<Camera>& cameras);
  nlohmann::json to_json() const;
  /// One line for people: frames, objects, position and orientation errors
  /// (mean / p99 / max), false positives and negatives, identity swaps.
  std::string summary() const;
};

/// Robots of the match placed at many positions and headings over the
/// whole field (the overlap and the image corners included), standing.
Accuracy evaluate_static(System& system, const sim::MatchModel& model, int frames,
                         const ProgressFn& progress = {});
/// A match in progress: every robot chasing the ball at full speed, a frame
/// at each camera cycle for `seconds` of sim time.
Accuracy evaluate_dynamic(System& system, const sim::MatchModel& model, double seconds,
                          const ProgressFn& progress = {});

/// Whether the robot's whole marker pattern lies inside some camera's image.
bool robot_expected(const std::vector<Camera>& cameras, const sim::WorldState& w,
                    const sim::MatchModel& model, std::size_t robot);
/// The share of the ball a camera sees best (not hidden by a robot, inside the image).
double ball_visible_share(const std::vector<Camera>& cameras, const sim::WorldState& w,
                          const sim::MatchModel& model);

}  // namespace midsize::groundtruth
