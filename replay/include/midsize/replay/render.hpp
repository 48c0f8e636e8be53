#pragma once
/// Top-down pictures of a recorded match, drawn with OpenCV.

#include <cstdint>
#include <map>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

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

/// How far the referee keeps players from the ball at a set piece and at a
/// dropped ball (the match file's referee section), m.
struct KeepAway {
  double set_piece_m = 3.0;
  double dropped_ball_m = 1.0;
};
/// The distances of the match a log recorded (the defaults if its model does not decode).
KeepAway keep_away_of(const wire::LogReader& log);

/// A label to place near `anchor` (px), `size` its text box (px).
struct LabelRequest {
  cv::Point anchor;
  cv::Size size;
  int clearance_px = 0;  // keep this far from the anchor (a robot's half size)
};
/// Where each label goes (its text box, top-left based): the first of eight
/// spots round its anchor that lies wholly inside `image` and overlaps no
/// box in `taken` nor a label placed before it; where none does, the spot
/// that overlaps least, moved inside the image.
std::vector<cv::Rect> place_labels(const cv::Size& image, const std::vector<LabelRequest>& labels,
                                   std::vector<cv::Rect> taken = {});

/// The field, the true robots (team colour, heading), the ball; a legend of
/// the teams (names, colours), the time, score and referee command with its
/// team; at a set piece the spot and the keep-away circle; each robot's
/// number as a label placed clear of the others and inside the picture. With
/// `reports`, each robot's belief of itself (an outline, its 1-σ ellipse, a
/// line from the truth) and of the ball (a ring, its ellipse), and its
/// intention and whom it thinks should go for the ball in its label; with
/// `detections`, the ground-truth camera system's robots and ball (ringed).
cv::Mat render_world(const v1::MatchInfo& match, const v1::WorldFrame& frame, int width_px,
                     const Reports& reports = {}, const v1::GroundTruthFrame* detections = nullptr,
                     const KeepAway& keep_away = {});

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

/// Every world record from `from_s` to `to_s` as one video frame at the
/// match's cycle rate (real time), written to `video_path`: H.264 in MP4
/// (.mp4) or VP9 in WebM (.webm), any other extension refused; `progress`
/// counts per cent. The number of frames, or the problem in words.
struct VideoResult {
  std::uint64_t frames = 0;
  std::optional<std::string> error;
};
VideoResult render_video(wire::LogReader& log, double from_s, double to_s, const std::string& video_path,
                         int width_px, const ProgressFn& progress = {});

}  // namespace midsize::replay
