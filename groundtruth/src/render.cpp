// Rendering: each camera's image of the world, ray by ray. The static field
// (carpet, lines, goals, lighting) is cast once per camera; per frame only
// the pixels near the ball and the robots are cast again, several times
// within the exposure (motion blur) and within the pixel (anti-aliasing),
// and sensor noise from a seeded table is added to every pixel.

#include "detail/render.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numbers>

#include "midsize/sim/random_streams.hpp"

namespace midsize::groundtruth::detail {
namespace {

constexpr std::size_t kNoiseTableSize = std::size_t{1} << 21;  // > one 780 x 580 BGR image

double uniform01(std::uint64_t& s) {
  return (static_cast<double>(sim::splitmix64(s) >> 11) + 0.5) / 9007199254740992.0;
}

/// Distance from p to the segment ab.
double segment_distance(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                        const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return (a + t * ab - p).norm();
}

// the 4 samples of a pixel: sub-pixel offsets (rotated grid) paired with
// times within the exposure, as shares of it from its start
constexpr double kSampleU[4] = {0.375, 0.875, 0.125, 0.625};
constexpr double kSampleV[4] = {0.125, 0.375, 0.625, 0.875};
constexpr double kSampleT[4] = {0.125, 0.625, 0.375, 0.875};

}  // namespace

const Colour kCarpet{45, 125, 45};
const Colour kLineWhite{235, 235, 235};
const Colour kOutside{90, 90, 90};
const Colour kGoal{200, 200, 200};
const Colour kBallOrange{0, 120, 255};
const Colour kTeamCyan{230, 200, 0};
const Colour kTeamMagenta{220, 0, 220};
const Colour kCodeYellow{0, 220, 240};
const Colour kCodeBlue{255, 90, 20};
const Colour kPlate{35, 35, 35};
const Colour kSide{60, 60, 60};

double illumination(double x, double y, double variation) {
  // smooth over the field, within ±1 before scaling
  const double g =
      0.6 * std::sin(0.35 * x + 0.4) * std::cos(0.5 * y) + 0.4 * std::sin(0.3 * y - 0.25 * x + 1.1);
  return 1.0 + variation * g;
}

CameraRenderer::CameraRenderer(const sim::MatchModel& model, const Camera& camera,
                               std::uint64_t seed)
    : model_(model), camera_(camera) {
  const int w = camera.width(), h = camera.height();
  rays_.resize(static_cast<std::size_t>(w) * h);
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const Eigen::Vector3d d = camera.ray(u + 0.5, v + 0.5);
      rays_[static_cast<std::size_t>(v) * w + u] = d.cast<float>();
    }
  }
  background_ = cv::Mat(h, w, CV_8UC3);
  const double variation = model.groundtruth.illumination_variation;
  const Eigen::Vector3d o = camera.position();
  auto floor_point = [&](const Eigen::Vector3d& d) {
    const double t = -o.z() / d.z();
    return Eigen::Vector2d{o.x() + t * d.x(), o.y() + t * d.y()};
  };
  // the floor's colour at each pixel centre; where a neighbour differs (an
  // edge), 4 samples within the pixel, rays interpolated from the centres'
  std::vector<Colour> centre(static_cast<std::size_t>(w) * h);
  for (std::size_t at = 0; at < centre.size(); ++at) {
    centre[at] = floor_colour(floor_point(rays_[at].cast<double>()));
  }
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const std::size_t at = static_cast<std::size_t>(v) * w + u;
      const Eigen::Vector3d r0 = rays_[at].cast<double>();
      const bool edge =
          (u > 0 && centre[at - 1] != centre[at]) || (u + 1 < w && centre[at + 1] != centre[at]) ||
          (v > 0 && centre[at - w] != centre[at]) || (v + 1 < h && centre[at + w] != centre[at]);
      double acc[3] = {0, 0, 0};
      if (!edge) {
        const Eigen::Vector2d p = floor_point(r0);
        const double g = illumination(p.x(), p.y(), variation);
        for (int k = 0; k < 3; ++k) acc[k] = centre[at][k] * g;
      } else {
        const Eigen::Vector3d ru = (u + 1 < w ? rays_[at + 1] : rays_[at]).cast<double>() - r0;
        const Eigen::Vector3d rv = (v + 1 < h ? rays_[at + w] : rays_[at]).cast<double>() - r0;
        for (int s = 0; s < 4; ++s) {
          const Eigen::Vector2d p =
              floor_point(r0 + (kSampleU[s] - 0.5) * ru + (kSampleV[s] - 0.5) * rv);
          const Colour c = floor_colour(p);
          const double g = illumination(p.x(), p.y(), variation);
          for (int k = 0; k < 3; ++k) acc[k] += 0.25 * c[k] * g;
        }
      }
      cv::Vec3b& px = background_.at<cv::Vec3b>(v, u);
      for (int k = 0; k < 3; ++k) px[k] = cv::saturate_cast<std::uint8_t>(acc[k]);
    }
  }
  // sensor noise: a table of Gaussian samples (σ of the model), read at a
  // different offset every frame
  noise_.resize(kNoiseTableSize);
  std::uint64_t s =
      sim::stream_state(seed, sim::Stream::kCameraNoise, static_cast<std::uint64_t>(camera.id()));
  const double sigma = model.groundtruth.noise_sigma;
  for (std::size_t k = 0; k < kNoiseTableSize; k += 2) {
    const double r = std::sqrt(-2.0 * std::log(uniform01(s)));
    const double a = 2.0 * std::numbers::pi * uniform01(s);
    noise_[k] =
        static_cast<std::int8_t>(std::clamp(std::lround(sigma * r * std::cos(a)), -127L, 127L));
    noise_[k + 1] =
        static_cast<std::int8_t>(std::clamp(std::lround(sigma * r * std::sin(a)), -127L, 127L));
  }
  noise_seed_ = seed;
}

Colour CameraRenderer::floor_colour(const Eigen::Vector2d& p) const {
  const sim::FieldDef& f = model_.field;
  const double hx = f.half_length(), hy = f.half_width();
  const double lw = 0.5 * f.line_width_m;
  // goals behind the goal lines
  if (std::abs(p.x()) > hx && std::abs(p.x()) < hx + f.goal_depth_m &&
      std::abs(p.y()) < 0.5 * f.goal_width_m + f.post_size_m) {
    return kGoal;
  }
  if (std::abs(p.x()) > hx + f.boundary_m || std::abs(p.y()) > hy + f.boundary_m) return kOutside;
  auto near_segment = [&](double x0, double y0, double x1, double y1) {
    return segment_distance(p, {x0, y0}, {x1, y1}) <= lw;
  };
  // outer lines, halfway line
  if (near_segment(-hx, -hy, hx, -hy) || near_segment(-hx, hy, hx, hy) ||
      near_segment(-hx, -hy, -hx, hy) || near_segment(hx, -hy, hx, hy) ||
      near_segment(0, -hy, 0, hy)) {
    return kLineWhite;
  }
  if (std::abs(p.norm() - f.centre_circle_radius_m) <= lw) return kLineWhite;
  for (double s : {-1.0, 1.0}) {
    const double pa = 0.5 * f.penalty_area_width_m, pd = f.penalty_area_depth_m;
    const double ga = 0.5 * f.goal_area_width_m, gd = f.goal_area_depth_m;
    if (near_segment(s * hx, -pa, s * (hx - pd), -pa) ||
        near_segment(s * hx, pa, s * (hx - pd), pa) ||
        near_segment(s * (hx - pd), -pa, s * (hx - pd), pa) ||
        near_segment(s * hx, -ga, s * (hx - gd), -ga) ||
        near_segment(s * hx, ga, s * (hx - gd), ga) ||
        near_segment(s * (hx - gd), -ga, s * (hx - gd), ga)) {
      return kLineWhite;
    }
    if ((p - Eigen::Vector2d{s * (hx - f.penalty_mark_distance_m), 0.0}).norm() <= 2.0 * lw) {
      return kLineWhite;
    }
    for (double t : {-1.0, 1.0}) {
      const double d = (p - Eigen::Vector2d{s * hx, t * hy}).norm();
      if (std::abs(d - f.corner_arc_radius_m) <= lw && std::abs(p.x()) <= hx &&
          std::abs(p.y()) <= hy) {
        return kLineWhite;
      }
    }
  }
  return kCarpet;
}

namespace {

/// A robot or the ball as the rays see it during one exposure sample.
struct Shape {
  bool ball = false;
  double x = 0, y = 0, theta = 0;  // at the sample's time
  double c = 1, s = 0;
  double half_length = 0, half_width = 0, height = 0, radius = 0;
  const Colour* team = nullptr;
  std::uint32_t code = 0;
  double gain = 1.0;  // the light where it is (it varies over metres, not within a robot)
};

/// Nearest hit of the ray o + t d with the shape; its colour in `out`.
bool hit(const Shape& sh, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double& t_out,
         Colour& out) {
  if (sh.ball) {
    const Eigen::Vector3d c{sh.x, sh.y, sh.radius};
    const Eigen::Vector3d oc = o - c;
    const double b = oc.dot(d), cc = oc.squaredNorm() - sh.radius * sh.radius;
    const double dd = d.squaredNorm();
    const double disc = b * b - dd * cc;
    if (disc < 0) return false;
    const double t = (-b - std::sqrt(disc)) / dd;
    if (t <= 0) return false;
    t_out = t;
    out = kBallOrange;
    return true;
  }
  // into the robot's frame: a box [-L/2, L/2] × [-W/2, W/2] × [0, h]
  const double ox = o.x() - sh.x, oy = o.y() - sh.y;
  const double lx = sh.c * ox + sh.s * oy, ly = -sh.s * ox + sh.c * oy;
  const double dx = sh.c * d.x() + sh.s * d.y(), dy = -sh.s * d.x() + sh.c * d.y();
  double t0 = -1e30, t1 = 1e30;
  int face = -1;
  auto slab = [&](double o1, double d1, double lo, double hi, int axis) {
    if (std::abs(d1) < 1e-12) return o1 >= lo && o1 <= hi;
    double a = (lo - o1) / d1, b = (hi - o1) / d1;
    if (a > b) std::swap(a, b);
    if (a > t0) {
      t0 = a;
      face = axis;
    }
    t1 = std::min(t1, b);
    return t0 <= t1;
  };
  if (!slab(lx, dx, -sh.half_length, sh.half_length, 0)) return false;
  if (!slab(ly, dy, -sh.half_width, sh.half_width, 1)) return false;
  if (!slab(o.z(), d.z(), 0.0, sh.height, 2)) return false;
  if (t0 <= 0) return false;
  t_out = t0;
  if (face != 2) {
    out = kSide;
    return true;
  }
  // the top: the marker pattern
  const double px = lx + t0 * dx, py = ly + t0 * dy;
  const double r2 = px * px + py * py;
  if (r2 <= kCentreRadiusM * kCentreRadiusM) {
    out = *sh.team;
    return true;
  }
  if (r2 <= (kPatternRadiusM + 0.01) * (kPatternRadiusM + 0.01)) {
    for (int k = 0; k < 4; ++k) {
      const double a = kCodeAnglesDeg[k] * std::numbers::pi / 180.0;
      const double mx = px - kCodeDistanceM * std::cos(a), my = py - kCodeDistanceM * std::sin(a);
      if (mx * mx + my * my <= kCodeRadiusM * kCodeRadiusM) {
        out = ((sh.code >> k) & 1u) ? kCodeYellow : kCodeBlue;
        return true;
      }
    }
  }
  out = kPlate;
  return true;
}

}  // namespace

void CameraRenderer::render(const sim::WorldState& w, std::uint64_t frame_number,
                            const ImageOptions& options, cv::Mat& out) const {
  background_.copyTo(out);
  const int width = camera_.width(), height = camera_.height();
  const double exposure = model_.groundtruth.exposure_s;
  const double variation = model_.groundtruth.illumination_variation;
  const Eigen::Vector3d o = camera_.position();

  // what moves: the ball and every robot, with where it is at each sample's time
  struct Mover {
    Shape at[4];
    int u0 = 0, v0 = 0, u1 = -1, v1 = -1;  // image box
  };
  std::vector<Mover> movers;
  movers.reserve(w.robots.size() + 1);
  auto add_box = [&](Mover& m, const Eigen::Vector3d& p) {
    const auto px = camera_.project(p);
    if (!px) return;
    // far outside the image only the side matters: keep the numbers castable
    const double x = std::clamp(px->x(), -1e6, 1e6), y = std::clamp(px->y(), -1e6, 1e6);
    m.u0 = std::min(m.u0, static_cast<int>(std::floor(x)) - 1);
    m.v0 = std::min(m.v0, static_cast<int>(std::floor(y)) - 1);
    m.u1 = std::max(m.u1, static_cast<int>(std::ceil(x)) + 1);
    m.v1 = std::max(m.v1, static_cast<int>(std::ceil(y)) + 1);
  };
  {
    Mover m;
    m.u0 = width, m.v0 = height;
    const double r = model_.ball.radius_m;
    for (int s = 0; s < 4; ++s) {
      const double tau = (kSampleT[s] - 0.5) * exposure;
      Shape& sh = m.at[s];
      sh.ball = true;
      sh.radius = r;
      sh.x = w.ball.position.x + tau * w.ball.velocity.x;
      sh.y = w.ball.position.y + tau * w.ball.velocity.y;
      sh.gain = illumination(sh.x, sh.y, variation);
      for (double dx : {-r, r}) {
        for (double dy : {-r, r}) {
          for (double z : {0.0, 2.0 * r}) add_box(m, {sh.x + dx, sh.y + dy, z});
        }
      }
    }
    movers.push_back(m);
  }
  for (std::size_t i = 0; i < w.robots.size(); ++i) {
    const sim::RobotDef& def = model_.robots[i];
    const sim::RobotTypeDef& type = model_.robot_types[static_cast<std::size_t>(def.type_index)];
    const sim::RobotState& rs = w.robots[i];
    Mover m;
    m.u0 = width, m.v0 = height;
    for (int s = 0; s < 4; ++s) {
      const double tau = (kSampleT[s] - 0.5) * exposure;
      Shape& sh = m.at[s];
      sh.x = rs.pose.x + tau * rs.velocity.x;
      sh.y = rs.pose.y + tau * rs.velocity.y;
      sh.theta = rs.pose.theta + tau * rs.omega_radps;
      sh.c = std::cos(sh.theta);
      sh.s = std::sin(sh.theta);
      sh.half_length = 0.5 * type.length_m;
      sh.half_width = 0.5 * type.width_m;
      sh.height = type.height_m;
      sh.team = model_.teams[def.team.value].color == sim::TeamColor::kMagenta ? &kTeamMagenta
                                                                               : &kTeamCyan;
      sh.code = static_cast<std::uint32_t>(def.number);
      sh.gain = illumination(sh.x, sh.y, variation);
      for (double a : {-1.0, 1.0}) {
        for (double b : {-1.0, 1.0}) {
          const double cx = sh.x + a * sh.half_length * sh.c - b * sh.half_width * sh.s;
          const double cy = sh.y + a * sh.half_length * sh.s + b * sh.half_width * sh.c;
          add_box(m, {cx, cy, 0.0});
          add_box(m, {cx, cy, sh.height});
        }
      }
    }
    movers.push_back(m);
  }

  for (const Mover& m : movers) {
    const int u0 = std::max(0, m.u0), v0 = std::max(0, m.v0);
    const int u1 = std::min(width - 1, m.u1), v1 = std::min(height - 1, m.v1);
    if (u0 > u1 || v0 > v1) continue;
    // the other movers whose boxes overlap this one: they may hide it or be hidden
    std::vector<const Mover*> near;
    for (const Mover& n : movers) {
      if (n.u1 >= u0 && n.u0 <= u1 && n.v1 >= v0 && n.v0 <= v1) near.push_back(&n);
    }
    for (int v = v0; v <= v1; ++v) {
      cv::Vec3b* row = out.ptr<cv::Vec3b>(v);
      const cv::Vec3b* bg = background_.ptr<cv::Vec3b>(v);
      for (int u = u0; u <= u1; ++u) {
        const std::size_t at = static_cast<std::size_t>(v) * width + u;
        const Eigen::Vector3d r0 = rays_[at].cast<double>();
        const Eigen::Vector3d ru = (u + 1 < width ? rays_[at + 1] : rays_[at]).cast<double>() - r0;
        const Eigen::Vector3d rv =
            (v + 1 < height ? rays_[at + width] : rays_[at]).cast<double>() - r0;
        double acc[3] = {0, 0, 0};
        bool any = false;
        for (int s = 0; s < 4; ++s) {
          const Eigen::Vector3d d = r0 + (kSampleU[s] - 0.5) * ru + (kSampleV[s] - 0.5) * rv;
          double best = 1e30, g = 1.0;
          Colour c{};
          bool found = false;
          for (const Mover* n : near) {
            double t;
            Colour col;
            if (hit(n->at[s], o, d, t, col) && t < best) {
              best = t;
              c = col;
              g = n->at[s].gain;
              found = true;
            }
          }
          if (found) {
            any = true;
            for (int k = 0; k < 3; ++k) acc[k] += c[k] * g;
          } else {
            for (int k = 0; k < 3; ++k) acc[k] += bg[u][k];
          }
        }
        if (!any) continue;
        for (int k = 0; k < 3; ++k) row[u][k] = cv::saturate_cast<std::uint8_t>(0.25 * acc[k]);
      }
    }
  }

  // colour cast (tests of lighting the table was not made for), then noise
  const bool cast =
      options.red_gain != 1.0 || options.green_gain != 1.0 || options.blue_gain != 1.0;
  if (cast) {
    cv::multiply(out, cv::Scalar(options.blue_gain, options.green_gain, options.red_gain), out);
  }
  std::uint64_t s = sim::camera_frame_state(noise_seed_, camera_.id(), frame_number);
  const std::size_t bytes = out.total() * 3;
  // a random offset into the table, wrapping around its end (images larger
  // than the table reuse it)
  const std::size_t offset = sim::splitmix64(s) % kNoiseTableSize;
  std::uint8_t* p = out.ptr<std::uint8_t>(0);
  for (std::size_t k = 0, j = offset; k < bytes;) {
    const std::size_t run = std::min(bytes - k, kNoiseTableSize - j);
    const std::int8_t* n = noise_.data() + j;
    for (std::size_t i = 0; i < run; ++i) {
      const int v = p[k + i] + n[i];
      p[k + i] = static_cast<std::uint8_t>(v < 0 ? 0 : (v > 255 ? 255 : v));
    }
    k += run;
    j = 0;
  }
}

}  // namespace midsize::groundtruth::detail
