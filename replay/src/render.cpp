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

#include "midsize/sim/model_codec.hpp"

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

KeepAway keep_away_of(const wire::LogReader& log) {
  KeepAway k;
  if (const Result<sim::MatchModel> model = sim::decode_model(log.header().match_model())) {
    k.set_piece_m = model->referee.opponent_distance_m;
    k.dropped_ball_m = model->referee.dropped_ball_distance_m;
  }
  return k;
}

std::vector<cv::Rect> place_labels(const cv::Size& image, const std::vector<LabelRequest>& labels,
                                   std::vector<cv::Rect> taken) {
  const cv::Rect inside(2, 2, image.width - 4, image.height - 4);
  auto overlap = [&](const cv::Rect& r) {
    double area = 0;
    for (const cv::Rect& t : taken) area += (r & t).area();
    area += r.area() - (r & inside).area();  // what leaves the picture counts as well
    return area;
  };
  std::vector<cv::Rect> placed;
  for (const LabelRequest& l : labels) {
    const int w = l.size.width, h = l.size.height, c = l.clearance_px;
    const cv::Point a = l.anchor;
    const cv::Rect robot(a.x - c, a.y - c, 2 * c, 2 * c);
    // right, left, above, below, then the corners: nearest the robot first;
    // then, where the crowd leaves none of these free, spots further out,
    // nearest first (the label gets a leader line to its robot)
    std::vector<cv::Point> spots = {{a.x + c, a.y - h / 2}, {a.x - c - w, a.y - h / 2}, {a.x - w / 2, a.y - c - h},
                                    {a.x - w / 2, a.y + c},  {a.x + c, a.y - c - h},     {a.x - c - w, a.y - c - h},
                                    {a.x + c, a.y + c},      {a.x - c - w, a.y + c}};
    std::vector<std::pair<double, cv::Point>> further;
    const int sx = std::max(4, w / 4), sy = std::max(4, h / 2 + 1);
    for (int j = -12; j <= 12; ++j) {
      for (int i = -12; i <= 12; ++i) {
        const cv::Point p(a.x - w / 2 + i * sx, a.y - h / 2 + j * sy);
        if ((cv::Rect(p.x, p.y, w, h) & robot).area() > 0) continue;
        const double dx = p.x + w / 2.0 - a.x, dy = p.y + h / 2.0 - a.y;
        further.push_back({dx * dx + dy * dy, p});
      }
    }
    std::stable_sort(further.begin(), further.end(),
                     [](const auto& x, const auto& y) { return x.first < y.first; });
    for (const auto& f : further) spots.push_back(f.second);
    std::optional<cv::Rect> best;
    double best_overlap = 0;
    for (const cv::Point& p : spots) {
      const cv::Rect r(p.x, p.y, w, h);
      const double o = overlap(r);
      if (!best || o < best_overlap) {
        best = r;
        best_overlap = o;
      }
      if (o == 0) break;
    }
    cv::Rect r = *best;
    r.x = std::clamp(r.x, inside.x, std::max(inside.x, inside.x + inside.width - r.width));
    r.y = std::clamp(r.y, inside.y, std::max(inside.y, inside.y + inside.height - r.height));
    placed.push_back(r);
    taken.push_back(r);
  }
  return placed;
}

namespace {

/// Text with a dark rim, legible on the carpet, the lines and the robots alike.
void draw_text(cv::Mat& img, const std::string& text, cv::Point baseline_left, double scale,
               const cv::Scalar& colour, int thickness = 1) {
  cv::putText(img, text, baseline_left, cv::FONT_HERSHEY_SIMPLEX, scale, cv::Scalar(20, 20, 20), thickness + 2,
              cv::LINE_AA);
  cv::putText(img, text, baseline_left, cv::FONT_HERSHEY_SIMPLEX, scale, colour, thickness, cv::LINE_AA);
}

/// The box a text takes (top-left based, descenders included).
cv::Size text_box(const std::string& text, double scale, int thickness = 1) {
  int baseline = 0;
  const cv::Size s = cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, scale, thickness + 2, &baseline);
  return {s.width, s.height + baseline};
}

std::string short_command(v1::RefereeCommand c) {
  return v1::RefereeCommand_Name(c).substr(std::string_view("REFEREE_COMMAND_").size());
}

}  // namespace

cv::Mat render_world(const v1::MatchInfo& match, const v1::WorldFrame& frame, int width_px,
                     const Reports& reports, const v1::GroundTruthFrame* detections, const KeepAway& keep_away) {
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

  // robots: a square of the type's footprint, team colour, heading stroke; a label each, placed last
  struct PendingLabel {
    std::string text;
    cv::Point anchor;
    int clearance_px;
  };
  std::vector<PendingLabel> labels;
  auto team_colour = [&](std::uint32_t team) {
    return match.teams_size() > static_cast<int>(team) &&
                   match.teams(static_cast<int>(team)).color() == v1::TEAM_COLOR_MAGENTA
               ? kMagenta
               : kCyan;
  };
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
    const cv::Scalar colour = team_colour(r.team());
    cv::fillConvexPoly(img, corners, r.active() ? colour : colour * 0.5, cv::LINE_AA);
    cv::line(img, px(r.pose().x(), r.pose().y()),
             px(r.pose().x() + 0.6 * length * c, r.pose().y() + 0.6 * length * s), kText,
             std::max(1, lw / 2), cv::LINE_AA);
    std::string label = std::to_string(r.number());
    const cv::Point centre = px(r.pose().x(), r.pose().y());
    const int clearance = static_cast<int>(std::lround(0.5 * std::max(length, width) * view.px_per_m)) + 2;

    const auto report = reports.find({r.team(), r.number()});
    if (report == reports.end()) {
      labels.push_back({label, centre, clearance});
      continue;
    }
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
    label += std::string(" ") + intention_label(t.intention());
    if (t.interceptor() > 0) label += " >" + std::to_string(t.interceptor());
    labels.push_back({label, centre, clearance});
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
  // the set piece: where the ball is played from and how far the others keep away
  const v1::RefereeState& ref = frame.referee();
  const bool set_piece = ref.has_designated_position() &&
                         (ref.play() == v1::PLAY_STATE_PREPARING || ref.play() == v1::PLAY_STATE_READY ||
                          ref.play() == v1::PLAY_STATE_STOPPED);
  if (set_piece) {
    const cv::Point spot = px(ref.designated_position().x(), ref.designated_position().y());
    const double radius_m = ref.command() == v1::REFEREE_COMMAND_DROP_BALL ? keep_away.dropped_ball_m : keep_away.set_piece_m;
    const cv::Size axes(static_cast<int>(std::lround(radius_m * view.px_per_m)),
                        static_cast<int>(std::lround(radius_m * view.px_per_m)));
    for (int deg = 0; deg < 360; deg += 20) {  // dashed
      cv::ellipse(img, spot, axes, 0, deg, deg + 11, kText, 1, cv::LINE_AA);
    }
    cv::line(img, spot - cv::Point(6, 0), spot + cv::Point(6, 0), kText, 1, cv::LINE_AA);
    cv::line(img, spot - cv::Point(0, 6), spot + cv::Point(0, 6), kText, 1, cv::LINE_AA);
  }

  // the text: time, score and the referee's command with its team (top left),
  // the teams' legend (top right), what the marks mean (bottom), then the
  // robots' labels where none of these are
  const double status_scale = std::clamp(view.width_px / 2000.0, 0.4, 0.8);
  const double label_scale = std::clamp(0.011 * view.px_per_m, 0.3, 0.7);
  const std::string team0 = match.teams_size() > 0 ? match.teams(0).name() : "";
  const std::string team1 = match.teams_size() > 1 ? match.teams(1).name() : "";
  std::string command = short_command(ref.command());
  if (!ref.for_both_teams() && ref.command() != v1::REFEREE_COMMAND_NONE && match.teams_size() > 1) {
    command += " " + (ref.target_team() == 0 ? team0 : team1);
  }
  char status[200];
  std::snprintf(status, sizeof status, "t %.2f s  cycle %llu  %s %u:%u %s  %s", frame.sim_time_s(),
                static_cast<unsigned long long>(frame.cycle()), team0.c_str(), ref.score_team0(), ref.score_team1(),
                team1.c_str(), command.c_str());
  std::vector<cv::Rect> taken;
  const cv::Size status_box = text_box(status, status_scale);
  draw_text(img, status, cv::Point(8, 6 + status_box.height - 4), status_scale, kText);
  taken.emplace_back(6, 4, status_box.width + 4, status_box.height + 4);
  int right = view.width_px - 8;
  for (int team = match.teams_size() - 1; team >= 0; --team) {
    const std::string& name = match.teams(team).name();
    const cv::Size box = text_box(name, status_scale);
    const int swatch = box.height - 4;
    const int x = right - box.width - swatch - 6;
    cv::rectangle(img, cv::Rect(x, 8, swatch, swatch), team_colour(static_cast<std::uint32_t>(team)), cv::FILLED);
    cv::rectangle(img, cv::Rect(x, 8, swatch, swatch), cv::Scalar(20, 20, 20), 1);
    draw_text(img, name, cv::Point(x + swatch + 4, 6 + box.height - 4), status_scale, kText);
    taken.emplace_back(x - 2, 4, box.width + swatch + 8, box.height + 4);
    right = x - 14;
  }
  if (!reports.empty()) {
    const std::string key =
        "white outline: a robot's belief of itself (1-sigma ellipse); ring: its belief of the ball; "
        "label: number, intention >who it thinks should go";
    const double key_scale = std::clamp(view.width_px / 3000.0, 0.3, 0.5);
    const cv::Size box = text_box(key, key_scale);
    draw_text(img, key, cv::Point(8, view.height_px - 8), key_scale, kText);
    taken.emplace_back(6, view.height_px - 8 - box.height, box.width + 4, box.height + 4);
  }
  std::vector<LabelRequest> wanted;
  for (const PendingLabel& l : labels) wanted.push_back({l.anchor, text_box(l.text, label_scale), l.clearance_px});
  const std::vector<cv::Rect> where = place_labels(img.size(), wanted, taken);
  for (std::size_t k = 0; k < labels.size(); ++k) {
    const cv::Rect& r = where[k];
    const cv::Point a = labels[k].anchor;
    // a label pushed away from its robot by the crowd: a thin line back to it
    const cv::Point nearest(std::clamp(a.x, r.x, r.x + r.width), std::clamp(a.y, r.y, r.y + r.height));
    if (cv::norm(nearest - a) > labels[k].clearance_px + 6) cv::line(img, a, nearest, kText, 1, cv::LINE_AA);
    draw_text(img, labels[k].text, cv::Point(r.x, r.y + r.height - 3), label_scale, kText);
  }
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
    const cv::Mat img = render_world(log.header().match(), frame, width_px, reports, walker.detections(),
                                     keep_away_of(log));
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
  const KeepAway keep_away = keep_away_of(log);
  FrameWalker walker(log);
  v1::WorldFrame frame;
  Reports reports;
  while (walker.next(frame, reports)) {
    if (frame.sim_time_s() + 1e-9 < from_s) continue;
    if (frame.sim_time_s() > to_s + 1e-9) break;
    cv::Mat picture = render_world(match, frame, width_px, reports, walker.detections(), keep_away);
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
