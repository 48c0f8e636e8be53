#pragma once
/// The ground-truth camera system (docs/groundtruth.md): overhead cameras
/// rendered from the world state with OpenCV, and a colour-marker detection
/// pipeline that turns the images back into robot poses and the ball,
/// merged over all cameras. Its output depends only on the world state, the
/// match model and the master seed.

#include <cstdint>
#include <functional>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "midsize/groundtruth/camera.hpp"
#include "midsize/sim/match_model.hpp"
#include "midsize/sim/simulation.hpp"
#include "midsize/sim/world_state.hpp"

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
inline constexpr std::uint32_t kMaxMarkerNumber = 15;  // four bits, 0 unused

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

/// What the images are made of, besides the match model's realism: for
/// tests of lighting the colour table was not made for.
struct ImageOptions {
  double red_gain = 1.0, green_gain = 1.0, blue_gain = 1.0;  // a colour cast on every pixel
};

class System;

/// Called after every physics step; calls `take` at the first step at or
/// after each frame's capture time (frame k is due at k / rate_hz).
class FrameTrigger {
 public:
  using Take = std::function<void(const sim::WorldState& state, std::uint64_t frame)>;
  FrameTrigger(const System& system, Take take) : system_(system), take_(std::move(take)) {}
  void after_step(const sim::WorldState& w);
  std::uint64_t frames() const { return next_; }

 private:
  const System& system_;
  Take take_;
  std::uint64_t next_ = 0;
};

class System {
 public:
  /// The match's cameras and pipeline; nullptr with `error` when the set-up
  /// cannot work: no cameras, part of the field unseen (which part), a
  /// player number the marker cannot encode.
  static std::unique_ptr<System> create(const sim::MatchModel& model, std::string* error,
                                        const ImageOptions& options = {});
  ~System();

  const std::vector<Camera>& cameras() const;
  const sim::FieldDef& field() const;
  /// Frame `k` is due at k / rate_hz; taken at the first step at or after it.
  double capture_time(std::uint64_t k) const;
  /// Renders every camera's image of `w` (at w.time_s) and detects in it.
  Frame capture(const sim::WorldState& w, std::uint64_t frame_number);
  /// The last capture's images of a camera: raw, colour-classified, annotated.
  cv::Mat raw_image(int camera) const;
  cv::Mat classified_image(int camera) const;
  cv::Mat annotated_image(int camera, const Frame& frame) const;

  /// Renders one camera without detecting (benchmarks, tests).
  void render(int camera, const sim::WorldState& w, std::uint64_t frame_number, cv::Mat& out);
  /// Detects in an image of a camera.
  CameraFrame detect(int camera, const cv::Mat& image);
  /// Detects with these camera models (e.g. poses estimated by calibrate())
  /// instead of the exact ones the images are rendered with.
  void use_detection_cameras(std::vector<Camera> cameras);

 private:
  System();
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace midsize::groundtruth
