#include "midsize/replay/render.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <optional>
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
const cv::Scalar kBelief{255, 255, 255};
const cv::Scalar kBallBelief{120, 220, 255};
const cv::Scalar kDetection{0, 0, 255};

const char* intention_label(v1::Intention i) {
  switch (i) {
    case v1::INTENTION_APPROACH_BALL:
      return "go";
    case v1::INTENTION_SUPPORT:
      return "support";
    case v1::INTENTION_DEFEND:
      return "defend";
    case v1::INTENTION_GOALIE:
      return "goalie";
    case v1::INTENTION_SET_PIECE:
      return "set piece";
    case v1::INTENTION_IDLE:
      return "idle";
    default:
      return "?";
  }
}

/// The 1-σ ellipse of a 2-D covariance: half axes (m) and the angle of the first (deg).
struct Ellipse {
  double a = 0, b = 0, angle_deg = 0;
};
Ellipse sigma_ellipse(double xx, double xy, double yy) {
  const double mean = 0.5 * (xx + yy);
  const double d = std::sqrt(std::max(0.0, 0.25 * (xx - yy) * (xx - yy) + xy * xy));
  const double l1 = std::max(0.0, mean + d), l2 = std::max(0.0, mean - d);
  return {std::sqrt(l1), std::sqrt(l2), 0.5 * std::atan2(2.0 * xy, xx - yy) * 180.0 / M_PI};
}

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

cv::Mat render_world(const v1::MatchInfo& match, const v1::WorldFrame& frame, int width_px,
                     const Reports& reports, const v1::GroundTruthFrame* detections) {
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

  auto footprint = [&](const v1::Pose2& pose, double length, double width) {
    const double c = std::cos(pose.theta()), s = std::sin(pose.theta());
    std::vector<cv::Point> corners;
    for (const auto& [u, v] : {std::pair{0.5, 0.5}, {-0.5, 0.5}, {-0.5, -0.5}, {0.5, -0.5}}) {
      corners.push_back(
          px(pose.x() + u * length * c - v * width * s, pose.y() + u * length * s + v * width * c));
    }
    return corners;
  };
  auto ellipse = [&](double x, double y, double xx, double xy, double yy, const cv::Scalar& c) {
    const Ellipse e = sigma_ellipse(xx, xy, yy);
    if (e.a <= 0) return;
    const int a = std::max(1, static_cast<int>(std::lround(e.a * view.px_per_m)));
    const int b = std::max(1, static_cast<int>(std::lround(e.b * view.px_per_m)));
    // image y points down: the angle turns the other way
    cv::ellipse(img, px(x, y), cv::Size(a, b), -e.angle_deg, 0, 360, c, 1, cv::LINE_AA);
  };
  const double ball_r = match.ball_radius_m() > 0 ? match.ball_radius_m() : 0.11;
  const int ball_px = std::max(2, static_cast<int>(std::lround(ball_r * view.px_per_m)));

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
    const std::vector<cv::Point> corners = footprint(r.pose(), length, width);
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

    const auto report = reports.find({r.team(), r.number()});
    if (report == reports.end()) continue;
    const v1::Telemetry& t = report->second;
    // belief of itself: outline, 1-σ ellipse, a line from where it really is
    cv::polylines(img, footprint(t.own_pose(), length, width), true, kBelief, 1, cv::LINE_AA);
    cv::line(img, px(r.pose().x(), r.pose().y()), px(t.own_pose().x(), t.own_pose().y()), kBelief,
             1, cv::LINE_AA);
    ellipse(t.own_pose().x(), t.own_pose().y(), t.own_var_xx(), t.own_var_xy(), t.own_var_yy(),
            kBelief);
    if (t.ball_known()) {
      const v1::PointBelief& b = t.ball();
      cv::circle(img, px(b.position().x(), b.position().y()), ball_px, kBallBelief, 1, cv::LINE_AA);
      ellipse(b.position().x(), b.position().y(), b.var_xx(), b.var_xy(), b.var_yy(), kBallBelief);
      if (t.intention() == v1::INTENTION_APPROACH_BALL) {
        cv::arrowedLine(img, px(r.pose().x(), r.pose().y()), px(b.position().x(), b.position().y()),
                        kBallBelief, std::max(1, lw / 2), cv::LINE_AA, 0, 0.05);
      }
    }
    std::string label = intention_label(t.intention());
    if (t.interceptor() > 0) label += " >" + std::to_string(t.interceptor());
    cv::putText(img, label, px(r.pose().x() + 0.3, r.pose().y() - 0.15), cv::FONT_HERSHEY_SIMPLEX,
                0.012 * view.px_per_m, kText, 1, cv::LINE_AA);
  }

  cv::circle(img, px(frame.ball().position().x(), frame.ball().position().y()), ball_px, kBall,
             cv::FILLED, cv::LINE_AA);
  if (detections) {
    // the cameras' view: a ring and heading tick per robot, a ring per ball
    for (const v1::DetectedRobot& d : detections->robots()) {
      const cv::Point c = px(d.pose().x(), d.pose().y());
      cv::circle(img, c, std::max(3, static_cast<int>(0.28 * view.px_per_m)), kDetection, 1,
                 cv::LINE_AA);
      cv::line(img, c,
               px(d.pose().x() + 0.35 * std::cos(d.pose().theta()),
                  d.pose().y() + 0.35 * std::sin(d.pose().theta())),
               kDetection, 1, cv::LINE_AA);
    }
    for (const v1::DetectedBall& d : detections->balls()) {
      cv::circle(img, px(d.position().x(), d.position().y()), ball_px + 3, kDetection, 1,
                 cv::LINE_AA);
    }
  }
  if (!reports.empty()) {
    cv::putText(img,
                "white outline: a robot's belief of itself (1-sigma ellipse); ring: its belief "
                "of the ball; label: intention >who it thinks should go",
                cv::Point(10, view.height_px - 10), cv::FONT_HERSHEY_SIMPLEX, 0.4, kText, 1,
                cv::LINE_AA);
  }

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

FrameWalker::FrameWalker(wire::LogReader& log) : log_(log) { log_.rewind(); }

bool FrameWalker::next(v1::WorldFrame& frame, Reports& reports) {
  // a frame is handed out once the next world record shows its cycle's
  // commands have all been read
  auto hand_out = [&]() {
    frame = std::move(*pending_);
    pending_.reset();
    frame_time_s_ = frame.sim_time_s();
    reports.clear();
    for (const auto& [who, entry] : latest_) {
      if (entry.first <= frame.cycle() && entry.first + 2 >= frame.cycle()) {
        reports[who] = entry.second;
      }
    }
  };
  while (log_.next(record_)) {
    if (record_.has_world()) {
      const bool ready = pending_.has_value();
      v1::WorldFrame incoming = record_.world().frame();
      // a camera frame is recorded after the world record of the cycle it was
      // taken in: it goes with that world record, handed out now
      if (pending_detections_) {
        detections_ = std::move(pending_detections_);
        pending_detections_.reset();
      }
      if (ready) hand_out();
      pending_ = std::move(incoming);
      if (ready) return true;
    } else if (record_.has_groundtruth()) {
      pending_detections_ = record_.groundtruth().frame();
    } else if (record_.has_input() && record_.input().has_command() &&
               !record_.input().command().telemetry().empty()) {
      v1::Telemetry t;
      if (t.ParseFromString(record_.input().command().telemetry())) {
        latest_[{record_.input().team(), record_.input().number()}] = {
            record_.input().command().cycle(), std::move(t)};
      }
    }
  }
  if (!pending_) return false;
  hand_out();
  return true;
}

const v1::GroundTruthFrame* FrameWalker::detections() const {
  if (!detections_ || frame_time_s_ - detections_->capture_time_s() > 0.2) return nullptr;
  return &*detections_;
}

std::optional<std::string> render_png(wire::LogReader& log, double at_s, const std::string& png_path,
                                      int width_px) {
  if (width_px < 100 || width_px > 8000) return "the picture width must be 100 to 8000 pixels";
  FrameWalker walker(log);
  v1::WorldFrame frame;
  Reports reports;
  while (walker.next(frame, reports)) {
    if (frame.sim_time_s() + 1e-9 < at_s) continue;
    const cv::Mat img =
        render_world(log.header().match(), frame, width_px, reports, walker.detections());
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

namespace {

/// Points file descriptor 2 at /dev/null for its lifetime.
class StderrSetAside {
 public:
  StderrSetAside() {
    std::fflush(stderr);
    saved_ = ::dup(STDERR_FILENO);
    const int null = ::open("/dev/null", O_WRONLY);
    if (saved_ >= 0 && null >= 0) ::dup2(null, STDERR_FILENO);
    if (null >= 0) ::close(null);
  }
  ~StderrSetAside() {
    std::fflush(stderr);
    if (saved_ >= 0) {
      ::dup2(saved_, STDERR_FILENO);
      ::close(saved_);
    }
  }
  StderrSetAside(const StderrSetAside&) = delete;
  StderrSetAside& operator=(const StderrSetAside&) = delete;

 private:
  int saved_ = -1;
};

}  // namespace

VideoResult render_video(wire::LogReader& log, double from_s, double to_s, const std::string& video_path,
                         int width_px, const ProgressFn& progress) {
  VideoResult out;
  if (width_px < 100 || width_px > 4000) {
    out.error = "the video width must be 100 to 4000 pixels";
    return out;
  }
  if (!(to_s >= from_s)) {
    out.error = "--to must not be before --from";
    return out;
  }
  const v1::MatchInfo& match = log.header().match();
  const double cycle_s = match.cycle_s() > 0 ? match.cycle_s() : 0.05;
  const FieldView view(match.field(), width_px);
  // formats that browsers and common players play: the extension chooses
  const std::string ext = std::filesystem::path(video_path).extension().string();
  int fourcc = 0;
  if (ext == ".mp4") fourcc = cv::VideoWriter::fourcc('a', 'v', 'c', '1');       // H.264 in MP4
  else if (ext == ".webm") fourcc = cv::VideoWriter::fourcc('V', 'P', '0', '9');  // VP9 in WebM
  else {
    out.error = "cannot write " + video_path + ": the video must be .mp4 (H.264) or .webm (VP9), not '" +
                (ext.empty() ? std::string("no extension") : ext) + "'";
    return out;
  }
  // H.264 and VP9 in 4:2:0 need even sides: the picture is padded by a pixel where it is odd
  const cv::Size size(view.width_px + (view.width_px & 1), view.height_px + (view.height_px & 1));
  cv::VideoWriter writer;
  try {
    // WebM has no codec tags: OpenCV's FFmpeg writer prints (to stderr,
    // unconditionally) that the tag is unknown and then picks the codec by
    // its id, as wanted. The line only alarms the user, so stderr is set aside
    // while the writer opens; a failure is reported below in our words.
    std::optional<StderrSetAside> quiet;
    if (ext == ".webm") quiet.emplace();
    writer.open(video_path, cv::CAP_FFMPEG, fourcc, 1.0 / cycle_s, size);
  } catch (const cv::Exception& e) {
    out.error = "cannot write " + video_path + ": " + e.what();
    return out;
  }
  if (!writer.isOpened()) {
    out.error = "cannot write " + video_path + " (a writable folder? an encoder for " +
                (ext == ".mp4" ? "H.264" : "VP9") + "?)";
    return out;
  }
  FrameWalker walker(log);
  v1::WorldFrame frame;
  Reports reports;
  while (walker.next(frame, reports)) {
    if (frame.sim_time_s() + 1e-9 < from_s) continue;
    if (frame.sim_time_s() > to_s + 1e-9) break;
    cv::Mat picture = render_world(match, frame, width_px, reports, walker.detections());
    if (picture.size() != size) {
      cv::copyMakeBorder(picture, picture, 0, size.height - picture.rows, 0, size.width - picture.cols,
                         cv::BORDER_REPLICATE);
    }
    writer.write(picture);
    ++out.frames;
    if (progress) {  // per cent of the stretch asked for, or of the log when it runs to the end
      const bool to_end = to_s >= 1e11;
      const double share = to_end ? static_cast<double>(log.position()) / static_cast<double>(std::max<std::uint64_t>(log.size(), 1))
                                  : (frame.sim_time_s() - from_s) / std::max(to_s - from_s, 1e-9);
      progress(static_cast<std::uint64_t>(std::clamp(share, 0.0, 1.0) * 100.0), 100);
    }
  }
  writer.release();
  if (out.frames == 0) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "no world record between %.2f and %.2f s in this log", from_s,
                  to_s);
    out.error = buf;
  }
  return out;
}

}  // namespace midsize::replay
