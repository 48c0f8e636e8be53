#include "midsize/replay/render.hpp"

#include <cmath>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string_view>

namespace midsize::replay {
namespace {

// colours, BGR
const cv::Scalar kCarpet{40, 130, 40};
const cv::Scalar kLine{245, 245, 245};
const cv::Scalar kBall{0, 140, 255};
const cv::Scalar kCyan{230, 200, 0};
const cv::Scalar kMagenta{200, 0, 200};
const cv::Scalar kText{255, 255, 255};

}  // namespace

FieldView::FieldView(const v1::FieldGeometry& field, int width) : width_px(width) {
  half_x_m = 0.5 * field.length_m() + field.boundary_m();
  half_y_m = 0.5 * field.width_m() + field.boundary_m();
  px_per_m = width_px / (2.0 * half_x_m);
  height_px = static_cast<int>(std::lround(2.0 * half_y_m * px_per_m));
}

cv::Point2d FieldView::to_px(double x_m, double y_m) const {
  // +x to the right, +y up (the field frame seen from above)
  return {(x_m + half_x_m) * px_per_m, (half_y_m - y_m) * px_per_m};
}

cv::Mat render_world(const v1::MatchInfo& match, const v1::WorldFrame& frame, int width_px) {
  const v1::FieldGeometry& f = match.field();
  const FieldView view(f, width_px);
  cv::Mat img(view.height_px, view.width_px, CV_8UC3, kCarpet);
  const int lw = std::max(1, static_cast<int>(std::lround(f.line_width_m() * view.px_per_m)));
  auto px = [&](double x, double y) {
    const cv::Point2d p = view.to_px(x, y);
    return cv::Point(static_cast<int>(std::lround(p.x)), static_cast<int>(std::lround(p.y)));
  };
  auto box = [&](double x0, double y0, double x1, double y1, const cv::Scalar& c, int t) {
    cv::rectangle(img, px(x0, y0), px(x1, y1), c, t, cv::LINE_AA);
  };
  const double hx = 0.5 * f.length_m(), hy = 0.5 * f.width_m();
  box(-hx, -hy, hx, hy, kLine, lw);
  cv::line(img, px(0, -hy), px(0, hy), kLine, lw, cv::LINE_AA);
  cv::circle(img, px(0, 0),
             static_cast<int>(std::lround(f.centre_circle_radius_m() * view.px_per_m)), kLine, lw,
             cv::LINE_AA);
  for (double s : {-1.0, 1.0}) {
    box(s * hx, -0.5 * f.penalty_area_width_m(), s * (hx - f.penalty_area_depth_m()),
        0.5 * f.penalty_area_width_m(), kLine, lw);
    box(s * hx, -0.5 * f.goal_area_width_m(), s * (hx - f.goal_area_depth_m()),
        0.5 * f.goal_area_width_m(), kLine, lw);
    box(s * hx, -0.5 * f.goal_width_m(), s * (hx + f.goal_depth_m()), 0.5 * f.goal_width_m(),
        cv::Scalar(200, 200, 200), std::max(1, lw / 2));
    cv::circle(img, px(s * (hx - f.penalty_mark_distance_m()), 0), std::max(1, lw), kLine,
               cv::FILLED, cv::LINE_AA);
  }

  // robots: a square of the type's footprint, team colour, heading stroke, number
  for (const v1::RobotStateMsg& r : frame.robots()) {
    double length = 0.45, width = 0.4;
    for (const v1::RobotInfo& info : match.robots()) {
      if (info.team() != r.team() || info.number() != r.number()) continue;
      for (const v1::RobotTypeParams& t : match.robot_types()) {
        if (t.name() == info.type()) {
          length = t.length_m();
          width = t.width_m();
        }
      }
    }
    const double c = std::cos(r.pose().theta()), s = std::sin(r.pose().theta());
    std::vector<cv::Point> corners;
    for (const auto& [u, v] : {std::pair{0.5, 0.5}, {-0.5, 0.5}, {-0.5, -0.5}, {0.5, -0.5}}) {
      const double x = r.pose().x() + u * length * c - v * width * s;
      const double y = r.pose().y() + u * length * s + v * width * c;
      corners.push_back(px(x, y));
    }
    const cv::Scalar colour =
        match.teams_size() > static_cast<int>(r.team()) &&
                match.teams(static_cast<int>(r.team())).color() == v1::TEAM_COLOR_MAGENTA
            ? kMagenta
            : kCyan;
    cv::fillConvexPoly(img, corners, r.active() ? colour : colour * 0.5, cv::LINE_AA);
    cv::line(img, px(r.pose().x(), r.pose().y()),
             px(r.pose().x() + 0.6 * length * c, r.pose().y() + 0.6 * length * s), kText,
             std::max(1, lw / 2), cv::LINE_AA);
    cv::putText(img, std::to_string(r.number()), px(r.pose().x() + 0.3, r.pose().y() + 0.3),
                cv::FONT_HERSHEY_SIMPLEX, 0.02 * view.px_per_m, kText, std::max(1, lw / 2),
                cv::LINE_AA);
  }

  const double ball_r = match.ball_radius_m() > 0 ? match.ball_radius_m() : 0.11;
  cv::circle(img, px(frame.ball().position().x(), frame.ball().position().y()),
             std::max(2, static_cast<int>(std::lround(ball_r * view.px_per_m))), kBall, cv::FILLED,
             cv::LINE_AA);

  const v1::RefereeState& ref = frame.referee();
  char text[160];
  std::snprintf(text, sizeof text, "t %.2f s  cycle %llu  %s %u:%u %s  %s", frame.sim_time_s(),
                static_cast<unsigned long long>(frame.cycle()),
                match.teams_size() > 0 ? match.teams(0).name().c_str() : "", ref.score_team0(),
                ref.score_team1(), match.teams_size() > 1 ? match.teams(1).name().c_str() : "",
                v1::RefereeCommand_Name(ref.command())
                    .substr(std::string_view("REFEREE_COMMAND_").size())
                    .c_str());
  cv::putText(img, text, cv::Point(10, 24), cv::FONT_HERSHEY_SIMPLEX, 0.6, kText, 1, cv::LINE_AA);
  return img;
}

std::optional<std::string> render_png(LogReader& log, double at_s, const std::string& png_path,
                                      int width_px) {
  if (width_px < 100 || width_px > 8000) return "the picture width must be 100 to 8000 pixels";
  log.rewind();
  v1::LogRecord r;
  while (log.next(r)) {
    if (!r.has_world() || r.world().frame().sim_time_s() + 1e-9 < at_s) continue;
    const cv::Mat img = render_world(log.header().match(), r.world().frame(), width_px);
    try {
      if (!cv::imwrite(png_path, img)) return "cannot write " + png_path;
    } catch (const cv::Exception& e) {
      return "cannot write " + png_path + ": " + e.what();
    }
    return std::nullopt;
  }
  char buf[96];
  std::snprintf(buf, sizeof buf, "no world record at or after %.2f s in this log", at_s);
  return std::string(buf);
}

}  // namespace midsize::replay
