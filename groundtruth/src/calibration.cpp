#include "midsize/groundtruth/calibration.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

namespace midsize::groundtruth {

std::vector<Junction> field_junctions(const sim::FieldDef& f) {
  const double hx = f.half_length(), hy = f.half_width();
  const double pw = 0.5 * f.penalty_area_width_m, pd = f.penalty_area_depth_m;
  const double gw = 0.5 * f.goal_area_width_m, gd = f.goal_area_depth_m;
  std::vector<Junction> out;
  for (double sx : {-1.0, 1.0}) {
    const char* side = sx < 0 ? "left" : "right";
    for (double sy : {-1.0, 1.0}) {
      const std::string s = std::string(side) + (sy < 0 ? " bottom" : " top");
      out.push_back({s + " corner", sx * hx, sy * hy});
      out.push_back({s + " penalty area on the goal line", sx * hx, sy * pw});
      out.push_back({s + " penalty area front", sx * (hx - pd), sy * pw});
      out.push_back({s + " goal area on the goal line", sx * hx, sy * gw});
      out.push_back({s + " goal area front", sx * (hx - gd), sy * gw});
    }
  }
  for (double sy : {-1.0, 1.0}) {
    out.push_back({sy < 0 ? "halfway line, bottom" : "halfway line, top", 0.0, sy * hy});
    out.push_back({sy < 0 ? "centre circle, bottom" : "centre circle, top", 0.0,
                   sy * f.centre_circle_radius_m});
  }
  return out;
}

Camera perturbed(const Camera& exact, double offset_m, double angle_deg) {
  const double a = angle_deg * std::numbers::pi / 180.0;
  // turned about the viewing direction (yaw) and about the image's right axis (tilt)
  const Eigen::Matrix3d turn = (Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()) *
                                Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()))
                                   .toRotationMatrix();
  return Camera(exact.id(), exact.width(), exact.height(), exact.focal_px(), exact.k1(), exact.k2(),
                turn * exact.rotation(),
                exact.position() + Eigen::Vector3d{offset_m, -offset_m, 0.5 * offset_m});
}

namespace {

/// The junction's pixel refined from the white pixels around `guess`: the two
/// lines (their directions in the image from the guess) fitted and crossed.
std::optional<cv::Point2d> refine(const cv::Mat& image, const cv::Point2d& guess,
                                  const cv::Point2d& dir_a, const cv::Point2d& dir_b, int kWindow) {
  std::vector<cv::Point2f> on_a, on_b;
  for (int v = static_cast<int>(guess.y) - kWindow; v <= static_cast<int>(guess.y) + kWindow; ++v) {
    if (v < 0 || v >= image.rows) continue;
    const cv::Vec3b* row = image.ptr<cv::Vec3b>(v);
    for (int u = static_cast<int>(guess.x) - kWindow; u <= static_cast<int>(guess.x) + kWindow;
         ++u) {
      if (u < 0 || u >= image.cols) continue;
      const cv::Vec3b& c = row[u];
      const int lo = std::min({c[0], c[1], c[2]}), hi = std::max({c[0], c[1], c[2]});
      if (lo < 150 || hi - lo > 60) continue;  // white: bright and grey
      const cv::Point2d d(u - guess.x, v - guess.y);
      const double to_a = std::abs(d.x * dir_a.y - d.y * dir_a.x);  // distance to line a
      const double to_b = std::abs(d.x * dir_b.y - d.y * dir_b.x);
      if (std::min(to_a, to_b) > 0.45 * kWindow) continue;
      (to_a < to_b ? on_a : on_b).emplace_back(static_cast<float>(u), static_cast<float>(v));
    }
  }
  if (on_a.size() < 12 || on_b.size() < 12) return std::nullopt;
  cv::Vec4f la, lb;
  cv::fitLine(on_a, la, cv::DIST_HUBER, 0, 0.01, 0.01);
  cv::fitLine(on_b, lb, cv::DIST_HUBER, 0, 0.01, 0.01);
  // each fitted line must run roughly as predicted, or it is another line
  const double cos_a = std::abs(la[0] * dir_a.x + la[1] * dir_a.y);
  const double cos_b = std::abs(lb[0] * dir_b.x + lb[1] * dir_b.y);
  if (cos_a < std::cos(0.2) || cos_b < std::cos(0.2)) return std::nullopt;
  // p = (x0, y0) + t (vx, vy): solve a + t da = b + s db
  const double det = la[0] * (-lb[1]) - la[1] * (-lb[0]);
  if (std::abs(det) < 0.2) return std::nullopt;  // nearly parallel
  const double rx = lb[2] - la[2], ry = lb[3] - la[3];
  const double t = (rx * (-lb[1]) - ry * (-lb[0])) / det;
  const cv::Point2d p(la[2] + t * la[0], la[3] + t * la[1]);
  if (std::hypot(p.x - guess.x, p.y - guess.y) > kWindow) return std::nullopt;
  return p;
}

}  // namespace

namespace {

/// A turn about the image centre and a shift: how far the guess's picture of
/// the lines is from the image.
struct ImageMove {
  double angle_rad = 0;
  cv::Point2d shift{0, 0};
  cv::Point2d centre{0, 0};
  cv::Point2d apply(const cv::Point2d& p) const {
    const double c = std::cos(angle_rad), s = std::sin(angle_rad);
    const cv::Point2d d = p - centre;
    return centre + cv::Point2d(c * d.x - s * d.y, s * d.x + c * d.y) + shift;
  }
};

/// The turn (±4°) and shift (±64 px) that lay the lines where the guess puts
/// them best onto the white of the image: a chamfer match.
ImageMove coarse_move(const cv::Mat& image, const sim::FieldDef& f, const Camera& guess) {
  cv::Mat white(image.rows, image.cols, CV_8UC1);
  for (int v = 0; v < image.rows; ++v) {
    for (int u = 0; u < image.cols; ++u) {
      const cv::Vec3b& c = image.at<cv::Vec3b>(v, u);
      const int lo = std::min({c[0], c[1], c[2]}), hi = std::max({c[0], c[1], c[2]});
      white.at<std::uint8_t>(v, u) = (lo >= 150 && hi - lo <= 60) ? 0 : 255;
    }
  }
  cv::Mat dist;
  cv::distanceTransform(white, dist, cv::DIST_L2, 3);
  // points along every painted line, as the guess sees them
  std::vector<cv::Point2d> pts;
  auto segment = [&](double x0, double y0, double x1, double y1) {
    const double len = std::hypot(x1 - x0, y1 - y0);
    for (double s = 0; s <= len; s += 0.05) {
      const double t = s / len;
      if (auto p = guess.project({x0 + t * (x1 - x0), y0 + t * (y1 - y0), 0.0})) {
        if (guess.in_image(*p, 2.0)) pts.emplace_back(p->x() - 0.5, p->y() - 0.5);
      }
    }
  };
  const double hx = f.half_length(), hy = f.half_width();
  segment(-hx, -hy, hx, -hy), segment(-hx, hy, hx, hy), segment(-hx, -hy, -hx, hy);
  segment(hx, -hy, hx, hy), segment(0, -hy, 0, hy);
  for (double sx : {-1.0, 1.0}) {
    const double pw = 0.5 * f.penalty_area_width_m, pd = f.penalty_area_depth_m;
    const double gw = 0.5 * f.goal_area_width_m, gd = f.goal_area_depth_m;
    segment(sx * hx, -pw, sx * (hx - pd), -pw), segment(sx * hx, pw, sx * (hx - pd), pw);
    segment(sx * (hx - pd), -pw, sx * (hx - pd), pw);
    segment(sx * hx, -gw, sx * (hx - gd), -gw), segment(sx * hx, gw, sx * (hx - gd), gw);
    segment(sx * (hx - gd), -gw, sx * (hx - gd), gw);
  }
  double best = 1e30;
  ImageMove found;
  found.centre = cv::Point2d(0.5 * image.cols - 0.5, 0.5 * image.rows - 0.5);
  std::vector<cv::Point2d> turned(pts.size());
  for (double deg = -4.0; deg <= 4.0 + 1e-9; deg += 0.5) {
    ImageMove m = found;
    m.angle_rad = deg * std::numbers::pi / 180.0;
    m.shift = cv::Point2d(0, 0);
    for (std::size_t i = 0; i < pts.size(); ++i) turned[i] = m.apply(pts[i]);
    for (int dy = -64; dy <= 64; dy += 2) {
      for (int dx = -64; dx <= 64; dx += 2) {
        double sum = 0;
        for (const cv::Point2d& p : turned) {
          const int u = static_cast<int>(std::lround(p.x)) + dx;
          const int v = static_cast<int>(std::lround(p.y)) + dy;
          sum += (u < 0 || v < 0 || u >= dist.cols || v >= dist.rows)
                     ? 30.0
                     : std::min(30.0f, dist.at<float>(v, u));
        }
        if (sum < best) {
          best = sum;
          found.angle_rad = m.angle_rad;
          found.shift = cv::Point2d(dx, dy);
        }
      }
    }
  }
  return found;
}

/// One round: junctions found near where `guess` puts them, then solvePnP
/// from the guess. The estimate and its figures, or nullopt.
std::optional<CalibrationResult> solve(const cv::Mat& image, const sim::FieldDef& field,
                                       const Camera& exact, const Camera& guess, int window,
                                       const ImageMove& move, std::string* error) {
  std::vector<cv::Point3d> object;
  std::vector<cv::Point2d> pixels;
  for (const Junction& j : field_junctions(field)) {
    const auto p = guess.project({j.x_m, j.y_m, 0.0});
    if (!p || !guess.in_image(*p, window + 8.0)) continue;
    auto dir = [&](double dx, double dy) {
      const auto q = guess.project({j.x_m + 0.3 * dx, j.y_m + 0.3 * dy, 0.0});
      cv::Point2d d(q->x() - p->x(), q->y() - p->y());
      return d / std::hypot(d.x, d.y);
    };
    // pixel indices are OpenCV's coordinates: pixel i's centre is i there, i + 0.5 here
    const cv::Point2d at = move.apply(cv::Point2d(p->x() - 0.5, p->y() - 0.5));
    auto turn = [&](cv::Point2d d) {
      const double c = std::cos(move.angle_rad), s = std::sin(move.angle_rad);
      return cv::Point2d(c * d.x - s * d.y, s * d.x + c * d.y);
    };
    if (auto r = refine(image, at, turn(dir(1, 0)), turn(dir(0, 1)), window)) {
      object.emplace_back(j.x_m, j.y_m, 0.0);
      pixels.push_back(*r);
    }
  }
  if (object.size() < 6) {
    if (error) {
      *error = "camera " + std::to_string(exact.id()) + ": only " + std::to_string(object.size()) +
               " line junctions found near where the guess puts them (6 needed)";
    }
    return std::nullopt;
  }
  const cv::Matx33d k(exact.focal_px(), 0, 0.5 * exact.width() - 0.5, 0, exact.focal_px(),
                      0.5 * exact.height() - 0.5, 0, 0, 1);
  const std::vector<double> dist = {exact.k1(), exact.k2(), 0.0, 0.0};
  cv::Mat r0(3, 3, CV_64F);
  for (int a = 0; a < 3; ++a) {
    for (int b = 0; b < 3; ++b) r0.at<double>(a, b) = guess.rotation()(a, b);
  }
  cv::Mat rvec, tvec(3, 1, CV_64F);
  cv::Rodrigues(r0, rvec);
  const Eigen::Vector3d t0 = -(guess.rotation() * guess.position());
  for (int a = 0; a < 3; ++a) tvec.at<double>(a) = t0(a);
  // junctions mistaken for a neighbouring one are left out as outliers
  std::vector<int> inliers;
  cv::solvePnPRansac(object, pixels, k, dist, rvec, tvec, true, 200, 3.0f, 0.99, inliers,
                     cv::SOLVEPNP_ITERATIVE);
  if (inliers.size() < 6) {
    if (error) {
      *error = "camera " + std::to_string(exact.id()) + ": only " + std::to_string(inliers.size()) +
               " of " + std::to_string(object.size()) +
               " line junctions agree on a pose (6 needed)";
    }
    return std::nullopt;
  }
  {
    std::vector<cv::Point3d> o;
    std::vector<cv::Point2d> p;
    for (int i : inliers) {
      o.push_back(object[static_cast<std::size_t>(i)]);
      p.push_back(pixels[static_cast<std::size_t>(i)]);
    }
    object = std::move(o);
    pixels = std::move(p);
  }
  cv::solvePnP(object, pixels, k, dist, rvec, tvec, true, cv::SOLVEPNP_ITERATIVE);
  cv::Mat rm;
  cv::Rodrigues(rvec, rm);
  Eigen::Matrix3d r;
  Eigen::Vector3d t;
  for (int a = 0; a < 3; ++a) {
    t(a) = tvec.at<double>(a);
    for (int b = 0; b < 3; ++b) r(a, b) = rm.at<double>(a, b);
  }
  const Eigen::Vector3d c = -(r.transpose() * t);
  std::vector<cv::Point2d> back;
  cv::projectPoints(object, rvec, tvec, k, dist, back);
  double sq = 0;
  for (std::size_t i = 0; i < back.size(); ++i) {
    sq += std::pow(back[i].x - pixels[i].x, 2) + std::pow(back[i].y - pixels[i].y, 2);
  }
  CalibrationResult out{Camera(exact.id(), exact.width(), exact.height(), exact.focal_px(),
                               exact.k1(), exact.k2(), r, c),
                        static_cast<int>(object.size()),
                        std::sqrt(sq / static_cast<double>(back.size())), 0, 0};
  out.position_error_cm = 100.0 * (c - exact.position()).norm();
  const Eigen::AngleAxisd diff(r * exact.rotation().transpose());
  out.rotation_error_deg = std::abs(diff.angle()) * 180.0 / std::numbers::pi;
  return out;
}

}  // namespace

Result<CalibrationResult> calibrate(System& system, int camera, const Camera& guess) {
  const Camera& exact = system.cameras()[static_cast<std::size_t>(camera)];
  // an image of the empty field: no robots, the ball far away
  sim::WorldState empty;
  empty.ball.position = {1e3, 1e3};
  cv::Mat image;
  system.render(camera, empty, 0, image);
  // each round starts from the last estimate, with a tighter search window
  std::optional<CalibrationResult> best;
  std::string error;
  Camera current = guess;
  ImageMove move = coarse_move(image, system.field(), guess);
  for (int window : {24, 16, 12, 10, 10}) {
    auto r = solve(image, system.field(), exact, current, window, move, &error);
    move = ImageMove{};  // from the second round the estimate itself is close
    if (!r) break;  // the last round that worked is the estimate
    const double moved = (r->estimate.position() - current.position()).norm();
    current = r->estimate;
    best = std::move(r);
    if (moved < 1e-4 && window <= 14) break;
  }
  if (!best) return Error{error};
  return std::move(*best);
}

}  // namespace midsize::groundtruth
