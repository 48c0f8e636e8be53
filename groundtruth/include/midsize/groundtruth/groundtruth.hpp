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
#include "midsize/groundtruth/frame.hpp"
#include "midsize/sim/match_model.hpp"
#include "midsize/sim/result.hpp"
#include "midsize/sim/world_state.hpp"

namespace midsize::groundtruth {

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
  /// The match's cameras and pipeline; or why the set-up cannot work: no
  /// cameras, part of the field unseen (which part), a player number the
  /// marker cannot encode.
  static Result<std::unique_ptr<System>> create(const sim::MatchModel& model,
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
