#pragma once
/// Top-down pictures of a recorded match, drawn with OpenCV.

#include <cstdint>
#include <map>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <utility>

#include "midsize/wire/log.hpp"
#include "midsize/v1/team.pb.h"

namespace midsize::replay {

/// Maps field coordinates (m) to pixels of a picture `width_px` wide that
/// shows the field and its run-off.
struct FieldView {
  FieldView(const v1::FieldGeometry& field, int width_px);
  cv::Point2d to_px(double x_m, double y_m) const;
  int width_px = 0, height_px = 0;
  double px_per_m = 0.0;
  double half_x_m = 0.0, half_y_m = 0.0;  // the area shown, from the centre spot
};

/// What each robot reported for a cycle, by (team, number): its telemetry.
using Reports = std::map<std::pair<std::uint32_t, std::uint32_t>, v1::Telemetry>;

/// The field, the true robots (team colour, number, heading), the ball, and
/// the referee's state and the time as text; with `reports`, each robot's
/// belief of itself (an outline, its 1-σ ellipse, a line from the truth) and
/// of the ball (a ring, its ellipse), and its intention and whom it thinks
/// should go for the ball as a label; with `detections`, the ground-truth
/// camera system's robots and ball (ringed, numbered).
cv::Mat render_world(const v1::MatchInfo& match, const v1::WorldFrame& frame, int width_px,
                     const Reports& reports = {}, const v1::GroundTruthFrame* detections = nullptr);

/// Walks a log's world frames in order, each with the telemetry the robots
/// sent in answer to its cycle (or at most two cycles before).
class FrameWalker {
 public:
  explicit FrameWalker(wire::LogReader& log);
  bool next(v1::WorldFrame& frame, Reports& reports);
  /// The ground-truth frame recorded last before the frame next() gave
  /// (within 0.2 s of it); nullptr when there is none.
  const v1::GroundTruthFrame* detections() const;

 private:
  std::optional<v1::GroundTruthFrame> detections_, pending_detections_;
  double frame_time_s_ = 0.0;
  wire::LogReader& log_;
  v1::LogRecord record_;
  std::optional<v1::WorldFrame> pending_;
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::pair<std::uint64_t, v1::Telemetry>>
      latest_;
};

/// The world record at sim time `at_s` (the first at or after it), drawn and
/// written to `png_path`; the problem in words on failure.
std::optional<std::string> render_png(wire::LogReader& log, double at_s, const std::string& png_path,
                                      int width_px);

/// Every world record from `from_s` to `to_s` as one video frame (MPEG-4 at
/// the match's cycle rate, real time), written to `video_path`; the number
/// of frames, or the problem in words.
struct VideoResult {
  std::uint64_t frames = 0;
  std::optional<std::string> error;
};
VideoResult render_video(wire::LogReader& log, double from_s, double to_s, const std::string& video_path,
                         int width_px, const ProgressFn& progress = {});

}  // namespace midsize::replay
