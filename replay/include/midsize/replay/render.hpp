#pragma once
/// Top-down pictures of a recorded match, drawn with OpenCV.

#include <opencv2/core.hpp>
#include <optional>
#include <string>

#include "midsize/replay/log.hpp"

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

/// The field, the true robots (team colour, number, heading), the ball, and
/// the referee's state and the time as text.
cv::Mat render_world(const v1::MatchInfo& match, const v1::WorldFrame& frame, int width_px);

/// The world record at sim time `at_s` (the first at or after it), drawn and
/// written to `png_path`; the problem in words on failure.
std::optional<std::string> render_png(LogReader& log, double at_s, const std::string& png_path,
                                      int width_px);

}  // namespace midsize::replay
