#include "midsize/sim/model_codec.hpp"

#include "detail/model_checks.hpp"
#include "midsize/sim/percept.hpp"
#include "midsize/sim/radio.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <type_traits>

namespace midsize::sim {
namespace {

// bumped whenever a field is added, removed or reordered below; versions 1
// (before the ground-truth cameras), 2 (before the distance-dependent ball
// error), 3 (before the teams' goalie rule) and 4 (before the active ball
// handler's grip) are still read
constexpr std::uint32_t kModelCodecVersion = 5;
constexpr std::size_t kMaxString = 4096;
constexpr std::size_t kMaxList = 256;

/// Appends values little-endian with their exact bits.
struct Writer {
  std::string out;
  template <typename T>
  void raw(T v) {
    static_assert(std::is_trivially_copyable_v<T>);
    char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    if constexpr (std::endian::native == std::endian::big) std::reverse(b, b + sizeof(T));
    out.append(b, sizeof(T));
  }
  void operator()(double& v) { raw(v); }
  void operator()(int& v) { raw(static_cast<std::int32_t>(v)); }
  void operator()(std::uint64_t& v) { raw(v); }
  void operator()(std::uint8_t& v) { raw(v); }
  void operator()(bool& v) { raw(static_cast<std::uint8_t>(v ? 1 : 0)); }
  void operator()(std::string& s) {
    raw(static_cast<std::uint32_t>(s.size()));
    out.append(s);
  }
  template <typename E>
  requires std::is_enum_v<E>
  void operator()(E& e) { raw(static_cast<std::uint8_t>(e)); }
  template <typename T, typename F>
  void list(std::vector<T>& v, F each) {
    raw(static_cast<std::uint32_t>(v.size()));
    for (T& x : v) each(x);
  }
  bool ok() const { return true; }
};

/// Reads them back, bounds-checked: any shortfall marks the whole read bad.
struct Reader {
  std::string_view in;
  std::size_t at = 0;
  bool bad = false;
  template <typename T>
  T raw() {
    T v{};
    if (bad || in.size() - at < sizeof(T)) {
      bad = true;
      return v;
    }
    char b[sizeof(T)];
    std::memcpy(b, in.data() + at, sizeof(T));
    if constexpr (std::endian::native == std::endian::big) std::reverse(b, b + sizeof(T));
    std::memcpy(&v, b, sizeof(T));
    at += sizeof(T);
    return v;
  }
  void operator()(double& v) { v = raw<double>(); }
  void operator()(int& v) { v = raw<std::int32_t>(); }
  void operator()(std::uint64_t& v) { v = raw<std::uint64_t>(); }
  void operator()(std::uint8_t& v) { v = raw<std::uint8_t>(); }
  void operator()(bool& v) {
    const auto b = raw<std::uint8_t>();
    if (b > 1) bad = true;
    v = b == 1;
  }
  void operator()(std::string& s) {
    const auto n = raw<std::uint32_t>();
    if (bad || n > kMaxString || in.size() - at < n) {
      bad = true;
      return;
    }
    s.assign(in.data() + at, n);
    at += n;
  }
  template <typename E>
  requires std::is_enum_v<E>
  void operator()(E& e) { e = static_cast<E>(raw<std::uint8_t>()); }
  template <typename T, typename F>
  void list(std::vector<T>& v, F each) {
    const auto n = raw<std::uint32_t>();
    if (bad || n > kMaxList) {
      bad = true;
      return;
    }
    v.resize(n);
    for (T& x : v) {
      each(x);
      if (bad) return;
    }
  }
  bool ok() const { return !bad; }
};

template <typename V>
void visit(V& v, PerceptionDef& p, std::uint32_t version) {
  v(p.fov_deg), v(p.range_m), v(p.own_position_sigma_m), v(p.own_heading_sigma_rad);
  v(p.teammate_sigma_m), v(p.opponent_sigma_m), v(p.ball_sigma_m), v(p.correlation_time_s);
  v(p.false_negative_rate), v(p.delay_s), v(p.odometry_sigma_rel);
  if (version >= 3) v(p.ball_sigma_per_m);
}

template <typename V>
void visit(V& v, RobotTypeDef& t, std::uint32_t version) {
  v(t.name), v(t.length_m), v(t.width_m), v(t.chamfer_m), v(t.height_m), v(t.mass_kg);
  v(t.handler), v(t.handler_depth_m), v(t.handler_mouth_m), v(t.handler_throat_m);
  v(t.max_speed_mps), v(t.max_reverse_speed_mps), v(t.max_accel_mps2), v(t.max_decel_mps2);
  v(t.max_omega_radps), v(t.max_alpha_radps2), v(t.response_lag_s), v(t.lateral_grip_mps2);
  v(t.command_noise_rel), v(t.kick_max_speed_mps), v(t.kick_reload_s), v(t.kick_reach_m);
  v(t.pan_limit_rad), v(t.pan_speed_radps);
  visit(v, t.perception, version);
  v(t.range_sensors.ray_count), v(t.range_sensors.range_m), v(t.range_sensors.spread_deg);
  v(t.range_sensors.sigma_m);
  if (version >= 5) v(t.handler_grip_mps2);
}

/// Every field of the model once, in one order, for writing and reading alike.
template <typename V>
void visit(V& v, MatchModel& m, std::uint32_t version) {
  v(m.name), v(m.source_file), v(m.seed), v(m.mode), v(m.duration_s);
  FieldDef& f = m.field;
  v(f.preset), v(f.length_m), v(f.width_m), v(f.line_width_m), v(f.centre_circle_radius_m);
  v(f.goal_width_m), v(f.goal_depth_m), v(f.goal_height_m), v(f.post_size_m);
  v(f.goal_area_depth_m), v(f.goal_area_width_m), v(f.penalty_area_depth_m);
  v(f.penalty_area_width_m), v(f.penalty_mark_distance_m), v(f.corner_arc_radius_m);
  v(f.boundary_m);
  BallDef& b = m.ball;
  v(b.radius_m), v(b.mass_kg), v(b.restitution), v(b.friction), v(b.rolling_resistance);
  v(b.spin_damping_per_s);
  v(m.rates.physics_step_s), v(m.rates.control_cycle_s), v(m.rates.velocity_iterations);
  v(m.rates.position_iterations);
  RadioDef& r = m.radio;
  v(r.latency_s), v(r.latency_jitter_s), v(r.quality), v(r.burstiness), v(r.mean_outage_s);
  v(r.max_payload_bytes), v(r.min_interval_s), v(r.inbox_capacity);
  v.list(m.robot_types, [&](RobotTypeDef& t) { visit(v, t, version); });
  for (TeamDef& t : m.teams) {
    v(t.name), v(t.color);
    v.list(t.robots, [&](RobotId& id) { v(id.value); });
  }
  v.list(m.robots, [&](RobotDef& rd) {
    v(rd.id.value), v(rd.team.value), v(rd.number), v(rd.type_index);
    v(rd.start.x), v(rd.start.y), v(rd.start.theta);
    visit(v, rd.perception, version);
  });
  RefereeDef& ref = m.referee;
  v(ref.mode), v(ref.half_duration_s), v(ref.half_time_break_s), v(ref.restart_delay_s);
  v(ref.prepare_timeout_s), v(ref.kick_timeout_s), v(ref.opponent_distance_m);
  v(ref.teammate_distance_m), v(ref.dropped_ball_distance_m), v(ref.dropped_ball_inset_m);
  v(ref.min_kick_travel_m), v(ref.stuck_time_s), v(ref.stuck_radius_m), v(ref.holding_radius_m);
  v(ref.possession_gap_s), v(ref.refbox_port[0]), v(ref.refbox_port[1]);
  v(ref.refbox_team_id[0]), v(ref.refbox_team_id[1]);
  if (version < 2) return;
  GroundTruthDef& g = m.groundtruth;
  v(g.preset), v(g.live), v(g.global_state), v(g.rate_hz), v(g.image_width_px);
  v(g.image_height_px), v(g.noise_sigma), v(g.illumination_variation), v(g.exposure_s);
  v.list(g.cameras, [&](CameraDef& c) {
    v(c.x_m), v(c.y_m), v(c.height_m), v(c.yaw_deg), v(c.fov_deg), v(c.k1), v(c.k2);
  });
  if (version < 4) return;
  for (TeamDef& t : m.teams) v(t.goalie);
}

/// The invariants the simulation relies on; the broken one in words.
std::optional<std::string> check(const MatchModel& m) {
  if (m.robot_types.empty() && !m.robots.empty()) return "robots without robot types";
  if (m.robots.size() > 22) return "more than 22 robots";
  if (static_cast<int>(m.mode) > 1) return "unknown match mode";
  if (static_cast<int>(m.referee.mode) > 2) return "unknown referee mode";
  // the loader's ranges, so a damaged log cannot build a world the core refuses
  if (!(m.rates.physics_step_s >= 0.0005 && m.rates.physics_step_s <= 0.01) ||
      !(m.rates.control_cycle_s >= m.rates.physics_step_s && m.rates.control_cycle_s <= 1.0)) {
    return "bad physics step or control cycle";
  }
  if (m.rates.velocity_iterations < 1 || m.rates.velocity_iterations > 100 ||
      m.rates.position_iterations < 1 || m.rates.position_iterations > 100) {
    return "bad solver iterations";
  }
  const FieldDef& f = m.field;
  for (double v : {f.length_m, f.width_m, f.line_width_m, f.centre_circle_radius_m, f.goal_width_m,
                   f.goal_depth_m, f.goal_height_m, f.post_size_m, f.goal_area_depth_m,
                   f.goal_area_width_m, f.penalty_area_depth_m, f.penalty_area_width_m,
                   f.penalty_mark_distance_m, f.corner_arc_radius_m, f.boundary_m}) {
    if (!(v > 0.0 && v < 200.0)) return "a field dimension is out of range";
  }
  if (m.radio.max_payload_bytes < 1 ||
      m.radio.max_payload_bytes > static_cast<int>(kMaxRadioPayloadBytes) ||
      m.radio.inbox_capacity < 1 || m.radio.inbox_capacity > 4096) {
    return "bad radio limits";
  }
  for (std::size_t k = 0; k < m.robots.size(); ++k) {
    const RobotDef& r = m.robots[k];
    if (r.id.value != k) return "robot ids are not dense";
    if (r.team.value > 1) return "a robot's team is not 0 or 1";
    if (r.type_index < 0 || static_cast<std::size_t>(r.type_index) >= m.robot_types.size()) {
      return "a robot's type index is out of range";
    }
  }
  for (const TeamDef& t : m.teams) {
    if (static_cast<int>(t.color) > 1) return "unknown team colour";
    if (static_cast<int>(t.goalie) > 1) return "unknown goalie rule";
    for (RobotId id : t.robots) {
      if (id.value >= m.robots.size()) return "a team lists a robot that does not exist";
    }
  }
  const double bx = 0.5 * f.length_m + f.boundary_m, by = 0.5 * f.width_m + f.boundary_m;
  auto in_range = [](double v, double lo, double hi) { return v >= lo && v <= hi; };  // NaN: false
  for (const RobotDef& r : m.robots) {
    if (!in_range(r.start.x, -bx, bx) || !in_range(r.start.y, -by, by) ||
        !in_range(r.start.theta, -10.0, 10.0)) {
      return "a robot's start pose is outside the barrier or not finite";
    }
    for (double v :
         {r.perception.range_m, r.perception.own_position_sigma_m,
          r.perception.own_heading_sigma_rad, r.perception.teammate_sigma_m,
          r.perception.opponent_sigma_m, r.perception.ball_sigma_m, r.perception.ball_sigma_per_m,
          r.perception.correlation_time_s, r.perception.odometry_sigma_rel}) {
      if (!in_range(v, 0.0, 1e3)) return "a robot's perception parameter is out of range";
    }
    if (!in_range(r.perception.fov_deg, 0.0, 360.0) ||
        !in_range(r.perception.false_negative_rate, 0.0, 1.0) ||
        !in_range(r.perception.delay_s, 0.0, 2.0)) {
      return "a robot's perception parameter is out of range";
    }
  }
  for (const RobotTypeDef& t : m.robot_types) {
    if (!in_range(t.handler_grip_mps2, 0.0, 1e3)) return "a robot type's handler grip is out of range";
  }
  const BallDef& b = m.ball;
  if (!in_range(b.radius_m, 0.05, 0.3) || !in_range(b.restitution, 0.0, 1.0) ||
      !in_range(b.friction, 0.0, 1e3) || !in_range(b.rolling_resistance, 0.0, 1.0) ||
      !in_range(b.spin_damping_per_s, 0.0, 1e3) || !in_range(b.mass_kg, 1e-3, 1e3)) {
    return "a ball parameter is out of range";
  }
  const RadioDef& rd = m.radio;
  if (!in_range(rd.latency_s, 0.0, 5.0) || !in_range(rd.latency_jitter_s, 0.0, 5.0) ||
      !in_range(rd.quality, 0.0, 1.0) || !in_range(rd.burstiness, 0.0, 1.0) ||
      !in_range(rd.mean_outage_s, 1e-6, 1e6) || !in_range(rd.min_interval_s, 0.0, 1e6)) {
    return "a radio parameter is out of range";
  }
  if (auto problem = detail::field_problem(f)) return "field: " + *problem;
  const GroundTruthDef& g = m.groundtruth;
  if (!in_range(g.rate_hz, 0.1, 200.0) || g.image_width_px < 64 || g.image_width_px > 4096 ||
      g.image_height_px < 48 || g.image_height_px > 4096 || !in_range(g.noise_sigma, 0.0, 64.0) ||
      !in_range(g.illumination_variation, 0.0, 0.9) || !in_range(g.exposure_s, 0.0, 0.1) ||
      g.cameras.size() > 16) {
    return "a ground-truth parameter is out of range";
  }
  for (const CameraDef& c : g.cameras) {
    if (!in_range(c.x_m, -100.0, 100.0) || !in_range(c.y_m, -100.0, 100.0) ||
        !in_range(c.height_m, 1.0, 30.0) || !in_range(c.yaw_deg, -360.0, 360.0) ||
        !in_range(c.fov_deg, 10.0, 150.0) || !in_range(c.k1, -0.5, 0.5) ||
        !in_range(c.k2, -0.5, 0.5)) {
      return "a ground-truth camera is out of range";
    }
  }
  for (const RobotTypeDef& t : m.robot_types) {
    if (static_cast<int>(t.handler) > 1) return "unknown ball handler";
    // the loader's ranges for the geometry Box2D is built from
    if (!in_range(t.length_m, 0.1, 1.0) || !in_range(t.width_m, 0.1, 1.0) ||
        !in_range(t.height_m, 0.1, 1.5) || !in_range(t.chamfer_m, 0.0, 1.0) ||
        !in_range(t.handler_depth_m, 0.0, 0.3) || !in_range(t.handler_mouth_m, 1e-6, 1.0) ||
        !in_range(t.handler_throat_m, 1e-6, 1.0) || !in_range(t.kick_reach_m, 0.0, 0.3) ||
        !in_range(t.perception.fov_deg, 0.0, 360.0) || !in_range(t.pan_limit_rad, 0.0, 3.15) ||
        !in_range(t.range_sensors.spread_deg, 0.0, 360.0) ||
        !in_range(t.range_sensors.range_m, 1e-6, 1e3) ||
        !in_range(t.range_sensors.sigma_m, 0.0, 1e3)) {
      return "robot type '" + t.name + "': a body, handler or sensor size is out of range";
    }
    if (auto problem = detail::robot_type_problem(t)) {
      return "robot type '" + t.name + "': " + *problem;
    }
    for (double v : {t.length_m, t.width_m, t.height_m, t.mass_kg}) {
      if (!(v > 0.0 && v < 100.0)) return "a robot type's body is out of range";
    }
    for (double v : {t.chamfer_m, t.handler_depth_m, t.handler_mouth_m, t.handler_throat_m,
                     t.max_speed_mps, t.max_reverse_speed_mps, t.max_accel_mps2, t.max_decel_mps2,
                     t.max_omega_radps, t.max_alpha_radps2, t.response_lag_s, t.lateral_grip_mps2,
                     t.command_noise_rel, t.kick_max_speed_mps, t.kick_reload_s, t.kick_reach_m,
                     t.pan_limit_rad, t.pan_speed_radps}) {
      if (!(v >= 0.0 && v < 1e6)) return "a robot type's parameter is out of range";
    }
    if (t.range_sensors.ray_count < 0 || t.range_sensors.ray_count > kMaxRangeRays) {
      return "bad range-sensor ray count";
    }
  }
  return std::nullopt;
}

}  // namespace

std::string encode_model(const MatchModel& model) {
  MatchModel copy = model;  // visit() takes references; the writer only reads them
  Writer w;
  w.raw(kModelCodecVersion);
  visit(w, copy, kModelCodecVersion);
  return std::move(w.out);
}

Result<MatchModel> decode_model(std::string_view bytes) {
  Reader r{bytes};
  const auto version = r.raw<std::uint32_t>();
  if (!r.ok()) {
    return Result<MatchModel>::failure("match model truncated");
  }
  if (version < 1 || version > kModelCodecVersion) {
    return Result<MatchModel>::failure("match model codec version " + std::to_string(version) + " unknown");
  }
  MatchModel m;
  visit(r, m, version);
  if (!r.ok()) {
    return Result<MatchModel>::failure("match model truncated or malformed");
  }
  if (auto broken = check(m)) {
    return Result<MatchModel>::failure("match model invalid: " + *broken);
  }
  return m;
}

}  // namespace midsize::sim
