// Detection: colour table → classified image → connected components → size
// and shape filters → code discs grouped around team discs → identity from
// the code, pose from a least-squares fit of the whole pattern at the
// robot's marker height → merging over the cameras.

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <numbers>
#include <opencv2/imgproc.hpp>

#include "detail/render.hpp"
#include "midsize/groundtruth/groundtruth.hpp"

namespace midsize::groundtruth {
namespace detail {

Hsv to_hsv(double b, double g, double r) {
  const double mx = std::max({r, g, b}), mn = std::min({r, g, b});
  Hsv out{0.0, mx > 0 ? (mx - mn) / mx : 0.0, mx};
  if (mx - mn < 1e-9) return out;
  if (mx == r) {
    out.h = 60.0 * std::fmod((g - b) / (mx - mn) + 6.0, 6.0);
  } else if (mx == g) {
    out.h = 60.0 * ((b - r) / (mx - mn) + 2.0);
  } else {
    out.h = 60.0 * ((r - g) / (mx - mn) + 4.0);
  }
  return out;
}

ColourTable build_colour_table(const ClassWindow (&windows)[kClassCount]) {
  ColourTable t;
  for (int b = 0; b < 32; ++b) {
    for (int g = 0; g < 32; ++g) {
      for (int r = 0; r < 32; ++r) {
        const Hsv c = to_hsv((b * 8 + 4) / 255.0, (g * 8 + 4) / 255.0, (r * 8 + 4) / 255.0);
        if (c.s <= 0) continue;
        for (int k = 1; k < kClassCount; ++k) {
          const ClassWindow& w = windows[k];
          if (c.h >= w.hue_lo && c.h <= w.hue_hi && c.s >= w.min_saturation && c.v >= w.min_value) {
            t.cls[static_cast<std::size_t>(b << 10 | g << 5 | r)] = static_cast<std::uint8_t>(k);
            break;
          }
        }
      }
    }
  }
  return t;
}

}  // namespace detail

namespace {

using detail::ColourClass;

struct Blob {
  ColourClass cls = detail::kNone;
  double u = 0, v = 0;  // centroid, px
  double area = 0;
  int label = 0;
};

double wrap(double a) { return std::remainder(a, 2.0 * std::numbers::pi); }

const Eigen::Vector2d code_position(int k) {
  const double a = kCodeAnglesDeg[k] * std::numbers::pi / 180.0;
  return {kCodeDistanceM * std::cos(a), kCodeDistanceM * std::sin(a)};
}

}  // namespace

struct System::Impl {
  const sim::MatchModel* model = nullptr;
  ImageOptions options;
  std::vector<Camera> cameras;            // the exact ones: the images are rendered with these
  std::vector<Camera> detection_cameras;  // the ones detection projects with
  std::vector<std::unique_ptr<detail::CameraRenderer>> renderers;
  detail::ClassWindow windows[detail::kClassCount] = {};
  detail::ColourTable table;
  std::vector<cv::Mat> raw, classes;
  cv::Mat mask, labels, stats, centroids;
  double mean_marker_height = 0.6;
  // roster: (team, number) → marker height
  std::map<std::pair<int, std::uint32_t>, double> roster;

  CameraFrame detect(int cam, const cv::Mat& image) {
    const Camera& camera = detection_cameras[static_cast<std::size_t>(cam)];
    CameraFrame out;
    out.camera = cam;
    cv::Mat& cls = classes[static_cast<std::size_t>(cam)];
    cls.create(image.rows, image.cols, CV_8UC1);
    mask.create(image.rows, image.cols, CV_8UC1);
    for (int v = 0; v < image.rows; ++v) {
      const cv::Vec3b* in = image.ptr<cv::Vec3b>(v);
      std::uint8_t* c = cls.ptr<std::uint8_t>(v);
      std::uint8_t* m = mask.ptr<std::uint8_t>(v);
      for (int u = 0; u < image.cols; ++u) {
        c[u] = table.at(in[u]);
        m[u] = c[u] != detail::kNone ? 255 : 0;
      }
    }
    const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
    std::vector<Blob> blobs;
    for (int i = 1; i < n; ++i) {
      const int x = stats.at<int>(i, cv::CC_STAT_LEFT), y = stats.at<int>(i, cv::CC_STAT_TOP);
      const int bw = stats.at<int>(i, cv::CC_STAT_WIDTH), bh = stats.at<int>(i, cv::CC_STAT_HEIGHT);
      const int area = stats.at<int>(i, cv::CC_STAT_AREA);
      ++out.counts.blobs;
      if (area < 4) {  // noise specks are not worth a look
        ++out.counts.rejected_blobs;
        continue;
      }
      int votes[detail::kClassCount] = {0};
      for (int v = y; v < y + bh; ++v) {
        const int* l = labels.ptr<int>(v);
        const std::uint8_t* c = cls.ptr<std::uint8_t>(v);
        for (int u = x; u < x + bw; ++u) {
          if (l[u] == i) ++votes[c[u]];
        }
      }
      const int best =
          static_cast<int>(std::max_element(votes + 1, votes + detail::kClassCount) - votes);
      Blob b;
      b.cls = static_cast<ColourClass>(best);
      // OpenCV's centroids count pixel indices; pixel i's centre is at i + 0.5 here
      b.u = centroids.at<double>(i, 0) + 0.5;
      b.v = centroids.at<double>(i, 1) + 0.5;
      b.area = area;
      b.label = i;
      // size and shape: a disc of the expected size where it is in the image
      const bool ball = b.cls == detail::kClassBall;
      const double z = ball ? model->ball.radius_m : mean_marker_height;
      const double mpp = camera.metres_per_px(b.u, b.v, z);
      const double radius =
          ball ? model->ball.radius_m
               : (b.cls == detail::kClassCyan || b.cls == detail::kClassMagenta ? kCentreRadiusM
                                                                                : kCodeRadiusM);
      const double expected = mpp > 0 ? std::numbers::pi * std::pow(radius / mpp, 2) : 0.0;
      const double fill = static_cast<double>(area) / (bw * bh);
      const double aspect = static_cast<double>(std::max(bw, bh)) / std::min(bw, bh);
      const double lo = ball ? 0.2 : 0.35, hi = ball ? 1.8 : 2.2;
      if (expected <= 0 || area < lo * expected || area > hi * expected || fill < 0.4 ||
          aspect > (ball ? 3.0 : 2.2)) {
        ++out.counts.rejected_blobs;
        continue;
      }
      blobs.push_back(b);
    }

    // code discs go to the nearest team disc within reach
    std::vector<int> centres, codes;
    for (int k = 0; k < static_cast<int>(blobs.size()); ++k) {
      const ColourClass c = blobs[k].cls;
      if (c == detail::kClassCyan || c == detail::kClassMagenta) centres.push_back(k);
      if (c == detail::kClassYellow || c == detail::kClassBlue) codes.push_back(k);
    }
    std::vector<std::vector<int>> members(centres.size());
    for (int k : codes) {
      const Blob& b = blobs[k];
      double best = 1e30;
      int at = -1;
      for (std::size_t c = 0; c < centres.size(); ++c) {
        const Blob& cb = blobs[centres[c]];
        const double mpp = camera.metres_per_px(cb.u, cb.v, mean_marker_height);
        const double d = std::hypot(b.u - cb.u, b.v - cb.v) * mpp;  // metres, roughly
        if (d > 0.6 * kCodeDistanceM && d < 1.45 * kCodeDistanceM && d < best) {
          best = d;
          at = static_cast<int>(c);
        }
      }
      if (at >= 0) members[static_cast<std::size_t>(at)].push_back(k);
    }
    std::vector<RobotDetection> robots;
    for (std::size_t c = 0; c < centres.size(); ++c) {
      if (auto r = read_pattern(camera, blobs[centres[c]], blobs, members[c], out.counts)) {
        robots.push_back(*r);
      }
    }
    // one identity once per camera: the more confident one stays
    std::map<std::pair<int, std::uint32_t>, RobotDetection> unique;
    for (const RobotDetection& r : robots) {
      auto [it, fresh] = unique.emplace(std::pair{r.team, r.number}, r);
      if (!fresh) {
        ++out.counts.rejected_groups;
        if (r.confidence > it->second.confidence) it->second = r;
      }
    }
    for (auto& [key, r] : unique) out.robots.push_back(r);

    for (const Blob& b : blobs) {
      if (b.cls != detail::kClassBall) continue;
      const auto p = camera.to_field(b.u, b.v, model->ball.radius_m);
      if (!p) continue;
      // orange inside a robot's footprint is not the ball
      bool inside = false;
      for (const RobotDetection& r : out.robots) {
        inside = inside || std::hypot(p->x() - r.x_m, p->y() - r.y_m) < 0.18;
      }
      if (inside) {
        ++out.counts.rejected_blobs;
        continue;
      }
      const double mpp = camera.metres_per_px(b.u, b.v, model->ball.radius_m);
      const double expected = std::numbers::pi * std::pow(model->ball.radius_m / mpp, 2);
      BallDetection d;
      d.x_m = p->x();
      d.y_m = p->y();
      d.confidence = std::min(1.0, b.area / expected);
      d.camera = cam;
      d.pixel_u = b.u;
      d.pixel_v = b.v;
      d.area_px = b.area;
      out.balls.push_back(d);
    }
    return out;
  }

  /// A robot from a team disc and its code discs, or nothing (counted).
  std::optional<RobotDetection> read_pattern(const Camera& camera, const Blob& centre,
                                             const std::vector<Blob>& blobs,
                                             const std::vector<int>& codes,
                                             DetectionCounts& counts) {
    if (codes.size() < 3 || codes.size() > 4) {
      ++counts.rejected_groups;
      return std::nullopt;
    }
    const int team = centre.cls == detail::kClassCyan ? colour_team(sim::TeamColor::kCyan)
                                                      : colour_team(sim::TeamColor::kMagenta);
    if (team < 0) {
      ++counts.rejected_groups;
      return std::nullopt;
    }
    // angles of the code discs around the centre, on the plane of a typical marker
    auto field_at = [&](const Blob& b, double z) { return camera.to_field(b.u, b.v, z); };
    const auto c0 = field_at(centre, mean_marker_height);
    if (!c0) return std::nullopt;
    struct Seen {
      int blob;
      double angle;
    };
    std::vector<Seen> seen;
    for (int k : codes) {
      const auto p = field_at(blobs[k], mean_marker_height);
      if (!p) return std::nullopt;
      seen.push_back({k, std::atan2(p->y() - c0->y(), p->x() - c0->x())});
    }
    std::sort(seen.begin(), seen.end(),
              [](const Seen& a, const Seen& b) { return a.angle < b.angle; });
    // nominal code indices in ascending angle: -135, -55, 55, 135
    const int nominal_sorted[4] = {2, 1, 0, 3};
    struct Fit {
      double residual = 1e30, heading = 0;
      int assigned[4] = {-1, -1, -1, -1};  // nominal index per seen disc
    };
    std::vector<Fit> fits;
    const int m = static_cast<int>(seen.size());
    for (int missing = (m == 4 ? -1 : 0); missing < (m == 4 ? 0 : 4); ++missing) {
      // the nominal discs that are there, in ascending angle
      std::vector<int> present;
      for (int j = 0; j < 4; ++j) {
        if (nominal_sorted[j] != missing) present.push_back(nominal_sorted[j]);
      }
      for (int rot = 0; rot < m; ++rot) {
        Fit f;
        double sx = 0, sy = 0;
        for (int j = 0; j < m; ++j) {
          const int k = present[static_cast<std::size_t>((j + rot) % m)];
          f.assigned[j] = k;
          const double d = wrap(seen[j].angle - kCodeAnglesDeg[k] * std::numbers::pi / 180.0);
          sx += std::cos(d), sy += std::sin(d);
        }
        f.heading = std::atan2(sy, sx);
        f.residual = 0;
        for (int j = 0; j < m; ++j) {
          const double d = wrap(
              seen[j].angle - kCodeAnglesDeg[f.assigned[j]] * std::numbers::pi / 180.0 - f.heading);
          f.residual += d * d;
        }
        f.residual = std::sqrt(f.residual / m);
        fits.push_back(f);
      }
    }
    std::sort(fits.begin(), fits.end(),
              [](const Fit& a, const Fit& b) { return a.residual < b.residual; });
    const Fit& best = fits[0];
    const double max_residual = 12.0 * std::numbers::pi / 180.0;
    if (best.residual > max_residual ||
        (fits.size() > 1 && fits[1].residual < 2.0 * best.residual + 0.02)) {
      ++counts.rejected_groups;  // no clear reading of the pattern
      return std::nullopt;
    }
    std::uint32_t number = 0;
    int missing_bit = -1;
    bool have[4] = {false, false, false, false};
    for (int j = 0; j < m; ++j) {
      const int k = best.assigned[j];
      have[k] = true;
      if (blobs[seen[j].blob].cls == detail::kClassYellow) number |= 1u << k;
    }
    for (int k = 0; k < 4; ++k) {
      if (!have[k]) missing_bit = k;
    }
    if (missing_bit >= 0) {
      // three discs: the number only if exactly one completion is on the team
      const std::uint32_t a = number, b = number | (1u << missing_bit);
      const bool ra = roster.count({team, a}) > 0, rb = roster.count({team, b}) > 0;
      if (ra == rb) {
        ++counts.rejected_groups;
        return std::nullopt;
      }
      number = ra ? a : b;
      ++counts.partial_patterns;
    }
    const auto entry = roster.find({team, number});
    if (entry == roster.end()) {
      ++counts.rejected_groups;  // a code no robot of that team carries
      return std::nullopt;
    }
    const double z = entry->second;
    // least-squares fit of the pattern (centre and the seen discs) at the marker height
    std::vector<Eigen::Vector2d> model_pts, seen_pts;
    std::vector<double> weight;
    const auto cz = field_at(centre, z);
    if (!cz) return std::nullopt;
    model_pts.push_back({0, 0});
    seen_pts.push_back(*cz);
    weight.push_back(centre.area);
    for (int j = 0; j < m; ++j) {
      const auto p = field_at(blobs[seen[j].blob], z);
      if (!p) return std::nullopt;
      model_pts.push_back(code_position(best.assigned[j]));
      seen_pts.push_back(*p);
      weight.push_back(blobs[seen[j].blob].area);
    }
    double wsum = 0;
    Eigen::Vector2d mm{0, 0}, sm{0, 0};
    for (std::size_t k = 0; k < model_pts.size(); ++k) {
      wsum += weight[k];
      mm += weight[k] * model_pts[k];
      sm += weight[k] * seen_pts[k];
    }
    mm /= wsum;
    sm /= wsum;
    double num = 0, den = 0;
    for (std::size_t k = 0; k < model_pts.size(); ++k) {
      const Eigen::Vector2d a = model_pts[k] - mm, b = seen_pts[k] - sm;
      num += weight[k] * (a.x() * b.y() - a.y() * b.x());
      den += weight[k] * (a.x() * b.x() + a.y() * b.y());
    }
    const double theta = std::atan2(num, den);
    const Eigen::Matrix2d rot = Eigen::Rotation2Dd(theta).toRotationMatrix();
    const Eigen::Vector2d t = sm - rot * mm;
    double sq = 0;
    for (std::size_t k = 0; k < model_pts.size(); ++k) {
      sq += (rot * model_pts[k] + t - seen_pts[k]).squaredNorm();
    }
    const double rms = std::sqrt(sq / static_cast<double>(model_pts.size()));
    if (rms > 0.025) {
      ++counts.rejected_groups;
      return std::nullopt;
    }
    RobotDetection r;
    r.team = team;
    r.number = number;
    r.x_m = t.x();
    r.y_m = t.y();
    r.theta_rad = wrap(theta);
    r.confidence = std::clamp(1.0 - rms / 0.03, 0.0, 1.0) * (missing_bit >= 0 ? 0.4 : 1.0);
    r.camera = camera.id();
    r.pixel_u = centre.u;
    r.pixel_v = centre.v;
    r.height_m = z;
    return r;
  }

  int colour_team(sim::TeamColor c) const {
    for (int t = 0; t < 2; ++t) {
      if (model->teams[t].color == c) return t;
    }
    return -1;
  }

  /// The colour table's calibration: calibration scenes (every robot over
  /// the field, the ball) rendered under the nominal light, the pixels
  /// inside each disc and the ball sampled, and each class's window set
  /// around what was seen: hue from its 0.2 to 99.8 percentile ± 8°,
  /// saturation and value down to their 0.2 percentile less a margin for
  /// the blurred and anti-aliased rims of the discs (the samples are their
  /// insides).
  void calibrate_colours() {
    std::vector<detail::Hsv> samples[detail::kClassCount];
    const sim::FieldDef& f = model->field;
    const double hx = f.half_length(), hy = f.half_width();
    const std::size_t n = model->robots.size();
    sim::WorldState w;
    w.robots.resize(n);
    cv::Mat img;
    auto sample_disc = [&](const Camera& cam, const cv::Mat& image, const Eigen::Vector3d& p,
                           double radius_m, int cls) {
      const auto px = cam.project(p);
      if (!px || !cam.in_image(*px, 12.0)) return;
      const double mpp = cam.metres_per_px(px->x(), px->y(), p.z());
      const double r = 0.55 * radius_m / mpp;
      for (int v = static_cast<int>(px->y() - r); v <= static_cast<int>(px->y() + r); ++v) {
        for (int u = static_cast<int>(px->x() - r); u <= static_cast<int>(px->x() + r); ++u) {
          if (std::hypot(u + 0.5 - px->x(), v + 0.5 - px->y()) > r) continue;
          const cv::Vec3b c = image.at<cv::Vec3b>(v, u);
          samples[cls].push_back(detail::to_hsv(c[0] / 255.0, c[1] / 255.0, c[2] / 255.0));
        }
      }
    };
    for (int k = 0; k < 8; ++k) {
      for (std::size_t i = 0; i < n; ++i) {
        const double t = (static_cast<double>(i) + 0.5) / static_cast<double>(n);
        w.robots[i].pose = {-0.85 * hx + 1.7 * hx * t + 0.2 * k,
                            0.8 * hy * std::sin(1.7 * static_cast<double>(i) + k),
                            0.9 * static_cast<double>(i) + 1.3 * k};
      }
      w.ball.position = {(k % 2 == 0 ? -0.6 : 0.6) * hx + 0.1 * k, -0.7 * hy + 0.2 * hy * k};
      for (std::size_t c = 0; c < cameras.size(); ++c) {
        const Camera& cam = cameras[c];
        renderers[c]->render(w, 1000 + static_cast<std::uint64_t>(k), ImageOptions{}, img);
        bool ball_clear = true;
        for (std::size_t i = 0; i < n; ++i) {
          const sim::RobotDef& def = model->robots[i];
          const sim::Pose2& pose = w.robots[i].pose;
          const double z = model->robot_types[static_cast<std::size_t>(def.type_index)].height_m;
          ball_clear = ball_clear &&
                       std::hypot(pose.x - w.ball.position.x, pose.y - w.ball.position.y) > 0.8;
          const int team_cls = model->teams[def.team.value].color == sim::TeamColor::kMagenta
                                   ? detail::kClassMagenta
                                   : detail::kClassCyan;
          sample_disc(cam, img, {pose.x, pose.y, z}, kCentreRadiusM, team_cls);
          for (int b = 0; b < 4; ++b) {
            const double a = pose.theta + kCodeAnglesDeg[b] * std::numbers::pi / 180.0;
            const bool one = (static_cast<std::uint32_t>(def.number) >> b) & 1u;
            sample_disc(
                cam, img,
                {pose.x + kCodeDistanceM * std::cos(a), pose.y + kCodeDistanceM * std::sin(a), z},
                kCodeRadiusM, one ? detail::kClassYellow : detail::kClassBlue);
          }
        }
        if (ball_clear) {
          sample_disc(cam, img, {w.ball.position.x, w.ball.position.y, model->ball.radius_m},
                      model->ball.radius_m, detail::kClassBall);
        }
      }
    }
    windows[detail::kNone] = {0, 0, 2, 2};
    for (int c = 1; c < detail::kClassCount; ++c) {
      std::vector<detail::Hsv>& v = samples[c];
      if (v.empty()) {
        windows[c] = {0, 0, 2, 2};  // a class the match never shows (no robot with that bit)
        continue;
      }
      auto quantile = [&](auto key, double q) {
        std::vector<double> x;
        x.reserve(v.size());
        for (const detail::Hsv& h : v) x.push_back(key(h));
        std::sort(x.begin(), x.end());
        return x[std::min(x.size() - 1,
                          static_cast<std::size_t>(q * static_cast<double>(x.size())))];
      };
      windows[c].hue_lo = quantile([](const detail::Hsv& h) { return h.h; }, 0.002) - 8.0;
      windows[c].hue_hi = quantile([](const detail::Hsv& h) { return h.h; }, 0.998) + 8.0;
      windows[c].min_saturation =
          std::max(0.35, quantile([](const detail::Hsv& h) { return h.s; }, 0.002) - 0.3);
      windows[c].min_value =
          std::max(0.25, quantile([](const detail::Hsv& h) { return h.v; }, 0.002) - 0.5);
    }
    table = detail::build_colour_table(windows);
  }

  static void merge(Frame& f) {
    std::map<std::pair<int, std::uint32_t>, std::vector<const RobotDetection*>> by_id;
    for (const CameraFrame& c : f.cameras) {
      for (const RobotDetection& r : c.robots) by_id[{r.team, r.number}].push_back(&r);
    }
    for (auto& [id, list] : by_id) {
      const RobotDetection* best = *std::max_element(
          list.begin(), list.end(), [](const RobotDetection* a, const RobotDetection* b) {
            return a->confidence < b->confidence;
          });
      RobotDetection m = *best;
      // seen well by two cameras in the overlap: the confidence-weighted mean
      double w = 0, x = 0, y = 0, sx = 0, sy = 0;
      for (const RobotDetection* r : list) {
        if (r->confidence < 0.5) continue;
        w += r->confidence;
        x += r->confidence * r->x_m;
        y += r->confidence * r->y_m;
        sx += r->confidence * std::cos(r->theta_rad);
        sy += r->confidence * std::sin(r->theta_rad);
      }
      if (w > 0) {
        m.x_m = x / w;
        m.y_m = y / w;
        m.theta_rad = std::atan2(sy, sx);
      }
      f.robots.push_back(m);
    }
    for (const CameraFrame& c : f.cameras) {
      for (const BallDetection& b : c.balls) {
        bool merged = false;
        for (BallDetection& m : f.balls) {
          if (std::hypot(m.x_m - b.x_m, m.y_m - b.y_m) < 0.25) {
            const double w = m.confidence + b.confidence;
            m.x_m = (m.confidence * m.x_m + b.confidence * b.x_m) / w;
            m.y_m = (m.confidence * m.y_m + b.confidence * b.y_m) / w;
            if (b.confidence > m.confidence) {
              m.camera = b.camera, m.pixel_u = b.pixel_u, m.pixel_v = b.pixel_v;
            }
            m.confidence = std::max(m.confidence, b.confidence);
            merged = true;
            break;
          }
        }
        if (!merged) f.balls.push_back(b);
      }
    }
  }
};

System::System() : impl_(std::make_unique<Impl>()) {}
System::~System() = default;

Result<std::unique_ptr<System>> System::create(const sim::MatchModel& model,
                                               const ImageOptions& options) {
  auto fail = [](std::string why) { return Result<std::unique_ptr<System>>::failure(std::move(why)); };
  const sim::GroundTruthDef& g = model.groundtruth;
  if (g.cameras.empty()) {
    return fail("no ground-truth cameras: name a preset (groundtruth.preset) or list cameras");
  }
  std::unique_ptr<System> s(new System());
  Impl& im = *s->impl_;
  im.model = &model;
  im.options = options;
  im.cameras = cameras_of(g);
  im.detection_cameras = im.cameras;
  double highest = 0.0, sum = 0.0;
  for (const sim::RobotDef& r : model.robots) {
    if (r.number < 1 || static_cast<std::uint32_t>(r.number) > kMaxMarkerNumber) {
      return fail("player " + std::to_string(r.number) + " of '" + model.teams[r.team.value].name +
                  "': the top marker encodes numbers 1 to " + std::to_string(kMaxMarkerNumber));
    }
    const double h = model.robot_types[static_cast<std::size_t>(r.type_index)].height_m;
    im.roster[{r.team.value, static_cast<std::uint32_t>(r.number)}] = h;
    highest = std::max(highest, h);
    sum += h;
  }
  if (!model.robots.empty()) im.mean_marker_height = sum / static_cast<double>(model.robots.size());
  if (model.teams[0].color == model.teams[1].color) {
    return fail("both teams wear the same marker colour: the cameras cannot tell them apart");
  }
  if (auto problem =
          coverage_problem(im.cameras, model.field, std::max(highest, 0.1), kPatternRadiusM)) {
    return fail(*problem);
  }
  for (const Camera& c : im.cameras) {
    im.renderers.push_back(std::make_unique<detail::CameraRenderer>(model, c, model.seed));
  }
  im.raw.resize(im.cameras.size());
  im.classes.resize(im.cameras.size());
  im.calibrate_colours();
  return s;
}

const std::vector<Camera>& System::cameras() const { return impl_->cameras; }
const sim::FieldDef& System::field() const { return impl_->model->field; }

void FrameTrigger::after_step(const sim::WorldState& w) {
  if (w.time_s + 1e-9 < system_.capture_time(next_)) return;
  take_(w, next_);
  ++next_;
}

double System::capture_time(std::uint64_t k) const {
  return static_cast<double>(k) / impl_->model->groundtruth.rate_hz;
}

void System::render(int camera, const sim::WorldState& w, std::uint64_t frame_number,
                    cv::Mat& out) {
  impl_->renderers[static_cast<std::size_t>(camera)]->render(w, frame_number, impl_->options, out);
}

CameraFrame System::detect(int camera, const cv::Mat& image) {
  return impl_->detect(camera, image);
}

void System::use_detection_cameras(std::vector<Camera> cameras) {
  if (cameras.size() == impl_->cameras.size()) impl_->detection_cameras = std::move(cameras);
}

Frame System::capture(const sim::WorldState& w, std::uint64_t frame_number) {
  Frame f;
  f.number = frame_number;
  f.capture_time_s = w.time_s;
  for (std::size_t c = 0; c < impl_->cameras.size(); ++c) {
    render(static_cast<int>(c), w, frame_number, impl_->raw[c]);
    f.cameras.push_back(impl_->detect(static_cast<int>(c), impl_->raw[c]));
  }
  Impl::merge(f);
  return f;
}

cv::Mat System::raw_image(int camera) const {
  return impl_->raw[static_cast<std::size_t>(camera)].clone();
}

cv::Mat System::classified_image(int camera) const {
  static const cv::Vec3b colours[detail::kClassCount] = {
      {0, 0, 0}, {0, 128, 255}, {255, 255, 0}, {255, 0, 255}, {0, 255, 255}, {255, 0, 0}};
  const cv::Mat& cls = impl_->classes[static_cast<std::size_t>(camera)];
  cv::Mat out(cls.rows, cls.cols, CV_8UC3);
  for (int v = 0; v < cls.rows; ++v) {
    for (int u = 0; u < cls.cols; ++u)
      out.at<cv::Vec3b>(v, u) = colours[cls.at<std::uint8_t>(v, u)];
  }
  return out;
}

cv::Mat System::annotated_image(int camera, const Frame& frame) const {
  cv::Mat out = raw_image(camera);
  const Camera& cam = impl_->cameras[static_cast<std::size_t>(camera)];
  for (const CameraFrame& cf : frame.cameras) {
    if (cf.camera != camera) continue;
    for (const RobotDetection& r : cf.robots) {
      const auto c = cam.project({r.x_m, r.y_m, r.height_m});
      const auto tip = cam.project(
          {r.x_m + 0.25 * std::cos(r.theta_rad), r.y_m + 0.25 * std::sin(r.theta_rad), r.height_m});
      if (!c || !tip) continue;
      const cv::Point pc(static_cast<int>(c->x()), static_cast<int>(c->y()));
      cv::circle(out, pc, 22, {255, 255, 255}, 1, cv::LINE_AA);
      cv::line(out, pc, cv::Point(static_cast<int>(tip->x()), static_cast<int>(tip->y())),
               {255, 255, 255}, 2, cv::LINE_AA);
      char text[48];
      std::snprintf(text, sizeof text, "%s %u (%.2f)", impl_->model->teams[r.team].name.c_str(),
                    r.number, r.confidence);
      cv::putText(out, text, pc + cv::Point(24, -10), cv::FONT_HERSHEY_SIMPLEX, 0.45,
                  {255, 255, 255}, 1, cv::LINE_AA);
    }
    for (const BallDetection& b : cf.balls) {
      cv::circle(out, cv::Point(static_cast<int>(b.pixel_u), static_cast<int>(b.pixel_v)), 16,
                 {0, 0, 255}, 2, cv::LINE_AA);
    }
  }
  return out;
}

}  // namespace midsize::groundtruth
