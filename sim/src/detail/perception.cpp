#include "detail/perception.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace midsize::sim::detail {
namespace {

/// Distance along a unit ray from o to a disc (c, r); +inf when missed or behind.
double ray_disc(Vec2 o, Vec2 dir, Vec2 c, double r) {
  const Vec2 oc = c - o;
  const double along = oc.dot(dir);
  const double d2 = oc.squared_norm() - along * along;
  if (d2 > r * r) return std::numeric_limits<double>::infinity();
  const double t = along - std::sqrt(r * r - d2);
  return t >= 0.0 ? t : std::numeric_limits<double>::infinity();
}

/// True when the segment a-b passes within r of c (ends excluded by the caller).
bool segment_hits_disc(Vec2 a, Vec2 b, Vec2 c, double r) {
  const Vec2 ab = b - a;
  const double len2 = ab.squared_norm();
  double u = len2 > 0.0 ? (c - a).dot(ab) / len2 : 0.0;
  u = std::clamp(u, 0.0, 1.0);
  const Vec2 p = a + u * ab;
  return (c - p).squared_norm() < r * r;
}

}  // namespace

Perception::Perception(const MatchModel& model) : model_(model) {
  for (const RobotDef& r : model.robots) {
    const RobotTypeDef& t = model.type_of(r.id);
    occlusion_radius_m_.push_back(0.5 * std::min(t.length_m, t.width_m));
    cos_half_fov_.push_back(std::cos(0.5 * r.perception.fov_deg * std::numbers::pi / 180.0));
    const RangeSensorDef& rs = t.range_sensors;
    const double spread = rs.spread_deg * std::numbers::pi / 180.0;
    std::vector<Vec2> offsets;
    for (int k = 0; k < rs.ray_count; ++k) {
      const double rel = rs.ray_count == 1
                             ? 0.0
                             : -0.5 * spread + spread * k / static_cast<double>(rs.ray_count - 1);
      offsets.push_back(heading_vector(rel));
    }
    ray_offsets_.push_back(std::move(offsets));
  }
}

PerceptionNoise Perception::make_noise() const {
  PerceptionNoise n;
  n.robots.resize(model_.robots.size());
  n.robots_last_s.assign(model_.robots.size(), 0.0);
  return n;
}

bool Perception::line_of_sight(RobotId self, int target, Vec2 from, Vec2 to,
                               const Snapshot& s) const {
  for (std::size_t k = 0; k < model_.robots.size(); ++k) {
    if (static_cast<int>(k) == self.value || static_cast<int>(k) == target) continue;
    if (segment_hits_disc(from, to, s.robots[k].position(), occlusion_radius_m_[k])) return false;
  }
  return true;
}

void Perception::make(RobotId self, const Snapshot& seen, const WorldState& now, double now_s,
                      Rng& rng, PerceptionNoise& noise, Percept& out) const {
  const RobotDef& me = model_.robots[self.value];
  const PerceptionDef& p = me.perception;
  const double tau = p.correlation_time_s;
  const Pose2 true_pose = seen.robots[self.value];
  const RobotState& current = now.robots[self.value];

  out.time_s = now_s;
  out.observed_time_s = seen.time_s;
  out.cycle = now.cycle;
  out.teammates.clear();
  out.opponents.clear();

  // own pose: correlated error on every axis
  {
    const double dt = now_s - noise.own_last_s;
    noise.own_last_s = now_s;
    const double ex = noise.own[0].advance(rng, p.own_position_sigma_m, tau, dt);
    const double ey = noise.own[1].advance(rng, p.own_position_sigma_m, tau, dt);
    const double eh = noise.own[2].advance(rng, p.own_heading_sigma_rad, tau, dt);
    out.own_pose = {true_pose.x + ex, true_pose.y + ey, normalize_angle(true_pose.theta + eh)};
  }
  // odometry is the wheels' own sensing: current, white noise
  const Vec2 heading_now = heading_vector(current.pose.theta);
  {
    const double v = current.velocity.dot(heading_now);
    out.odometry_v_mps = v * (1.0 + p.odometry_sigma_rel * rng.normal());
    out.odometry_omega_radps = current.omega_radps * (1.0 + p.odometry_sigma_rel * rng.normal());
  }
  out.camera_pan_rad = current.pan_rad;

  // camera: field of view, range, occlusion, misses
  const Vec2 eye = true_pose.position();
  const Vec2 view = heading_vector(true_pose.theta + current.pan_rad);
  const double cos_half_fov = cos_half_fov_[self.value];
  const bool omni = p.fov_deg >= 360.0;
  // inside the lens when the angle to the view axis is at most fov/2:
  // d.view >= |d| cos(fov/2), without a trigonometric call per object
  auto in_view = [&](Vec2 target) {
    if (p.fov_deg <= 0.0) return false;
    const Vec2 d = target - eye;
    const double d2 = d.squared_norm();
    if (d2 > p.range_m * p.range_m) return false;
    if (omni) return true;
    return d.dot(view) >= std::sqrt(d2) * cos_half_fov;
  };

  out.ball_seen = false;
  if (in_view(seen.ball) && line_of_sight(self, -1, eye, seen.ball, seen) &&
      rng.uniform() >= p.false_negative_rate) {
    const double dt = now_s - noise.ball_last_s;
    noise.ball_last_s = now_s;
    double ex, ey;
    if (p.ball_sigma_per_m > 0.0) {
      // a camera's error grows with the distance: a unit process scaled by
      // the sigma at the ball's distance, so its correlation is unchanged
      const double sigma = p.ball_sigma_m + p.ball_sigma_per_m * (seen.ball - eye).norm();
      ex = sigma * noise.ball[0].advance(rng, 1.0, tau, dt);
      ey = sigma * noise.ball[1].advance(rng, 1.0, tau, dt);
    } else {
      ex = noise.ball[0].advance(rng, p.ball_sigma_m, tau, dt);
      ey = noise.ball[1].advance(rng, p.ball_sigma_m, tau, dt);
    }
    out.ball_seen = true;
    out.ball_position = {seen.ball.x + ex, seen.ball.y + ey};
  }

  for (std::size_t k = 0; k < model_.robots.size(); ++k) {
    if (k == self.value) continue;
    const Vec2 target = seen.robots[k].position();
    if (!in_view(target) || !line_of_sight(self, static_cast<int>(k), eye, target, seen)) continue;
    if (rng.uniform() < p.false_negative_rate) continue;
    const RobotDef& other = model_.robots[k];
    const bool mate = other.team == me.team;
    const double sigma = mate ? p.teammate_sigma_m : p.opponent_sigma_m;
    const double dt = now_s - noise.robots_last_s[k];
    noise.robots_last_s[k] = now_s;
    const double ex = noise.robots[k][0].advance(rng, sigma, tau, dt);
    const double ey = noise.robots[k][1].advance(rng, sigma, tau, dt);
    SeenRobot sr{{target.x + ex, target.y + ey}, mate ? other.number : 0};
    (mate ? out.teammates : out.opponents).push_back(sr);
  }
  // opponents nearest first, so an identity is not leaked through list order
  std::sort(out.opponents.begin(), out.opponents.end(),
            [&](const SeenRobot& a, const SeenRobot& b) {
              return (a.position - eye).squared_norm() < (b.position - eye).squared_norm();
            });

  range_rays(self, now, heading_now, rng, out);
}

void Perception::range_rays(RobotId self, const WorldState& now, Vec2 heading, Rng& rng,
                            Percept& out) const {
  const RobotTypeDef& t = model_.type_of(self);
  const RangeSensorDef& rs = t.range_sensors;
  out.range_count = rs.ray_count;
  if (rs.ray_count == 0) return;
  const FieldDef& f = model_.field;
  const Vec2 o = now.robots[self.value].pose.position();
  const double edge = 0.5 * std::min(t.length_m, t.width_m);  // sensors sit on the body edge
  const double reach = edge + rs.range_m;
  const double bx = f.half_length() + f.boundary_m;
  const double by = f.half_width() + f.boundary_m;
  // only discs that can come within reach are tested against each ray
  std::array<Vec2, kMaxRobots + 1> centre;
  std::array<double, kMaxRobots + 1> radius;
  std::size_t n = 0;
  auto consider = [&](Vec2 c, double r) {
    if ((c - o).squared_norm() <= (reach + r) * (reach + r)) {
      centre[n] = c;
      radius[n++] = r;
    }
  };
  for (std::size_t j = 0; j < model_.robots.size(); ++j) {
    if (j != self.value) consider(now.robots[j].pose.position(), occlusion_radius_m_[j]);
  }
  consider(now.ball.position, model_.ball.radius_m);
  const std::vector<Vec2>& offsets = ray_offsets_[self.value];
  for (int k = 0; k < rs.ray_count; ++k) {
    const Vec2 off = offsets[static_cast<std::size_t>(k)];  // (cos, sin) of the ray's angle
    const Vec2 dir{heading.x * off.x - heading.y * off.y, heading.x * off.y + heading.y * off.x};
    double hit = std::numeric_limits<double>::infinity();
    for (std::size_t j = 0; j < n; ++j) hit = std::min(hit, ray_disc(o, dir, centre[j], radius[j]));
    // the barrier's inner faces
    if (dir.x > 0) hit = std::min(hit, (bx - o.x) / dir.x);
    if (dir.x < 0) hit = std::min(hit, (-bx - o.x) / dir.x);
    if (dir.y > 0) hit = std::min(hit, (by - o.y) / dir.y);
    if (dir.y < 0) hit = std::min(hit, (-by - o.y) / dir.y);
    const double reading = std::clamp(hit - edge + rs.sigma_m * rng.normal(), 0.0, rs.range_m);
    out.ranges_m[static_cast<std::size_t>(k)] = reading;
  }
}

}  // namespace midsize::sim::detail
