#include "midsize/sim/match_loader.hpp"

#include "detail/model_checks.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <numbers>
#include <set>
#include <sstream>
#include <string_view>
#include <vector>

#include "midsize/sim/percept.hpp"
#include "midsize/sim/radio.hpp"

#ifndef MIDSIZE_CONFIG_DIR
#define MIDSIZE_CONFIG_DIR "config"
#endif

namespace midsize::sim {
namespace {

// Internal failure carrier: thrown inside the loader, turned into a
// LoadResult at the public boundary, never seen by callers.
struct LoadFailure {
  Error error;
};

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kDeg = std::numbers::pi / 180.0;

/// The file a node came from, for error messages.
struct Source {
  std::string file;
  [[noreturn]] void fail(const YAML::Mark& mark, std::string reason) const {
    Error e;
    e.file = file;
    if (mark.line >= 0) {
      e.line = mark.line + 1;
      e.column = mark.column + 1;
    }
    e.reason = std::move(reason);
    throw LoadFailure{std::move(e)};
  }
  [[noreturn]] void fail(const YAML::Node& node, std::string reason) const {
    fail(node.Mark(), std::move(reason));
  }
};

/// A YAML mapping whose keys are checked against a fixed set.
class Section {
 public:
  Section(const Source& src, YAML::Node node, std::string path)
      : src_(src), node_(std::move(node)), path_(std::move(path)) {
    if (node_ && !node_.IsNull() && !node_.IsMap()) {
      src_.fail(node_, "'" + path_ + "' must be a mapping of keys to values");
    }
  }

  bool present() const { return node_ && node_.IsMap(); }
  const YAML::Node& node() const { return node_; }
  const std::string& path() const { return path_; }
  const Source& source() const { return src_; }

  /// Refuses any key not in `allowed`, naming it and its line.
  void allow_only(std::initializer_list<std::string_view> allowed) const {
    allow_only(std::vector<std::string_view>(allowed));
  }
  void allow_only(const std::vector<std::string_view>& allowed) const {
    if (!present()) return;
    for (auto it = node_.begin(); it != node_.end(); ++it) {
      const std::string key = it->first.as<std::string>();
      if (std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
        std::string list;
        for (auto a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
        src_.fail(it->first,
                  "unknown key '" + key + "' in '" + path_ + "' (allowed: " + list + ")");
      }
    }
  }

  /// The value under `key`; an undefined node (false) when absent.
  YAML::Node get(const std::string& key) const {
    if (!present()) return YAML::Node(YAML::NodeType::Undefined);
    const YAML::Node& map = node_;  // const lookup never inserts
    return map[key];
  }

  Section child(const std::string& key) const { return Section(src_, get(key), path_ + "." + key); }

  /// Reads one of the named values under `key` (the names in the order a
  /// refusal lists them: "a, b or c").
  template <typename E>
  bool choice(const std::string& key, std::initializer_list<std::pair<std::string_view, E>> names, E& out) const {
    std::string name;
    if (!text(key, name)) return false;
    for (const auto& [n, value] : names)
      if (n == name) {
        out = value;
        return true;
      }
    std::string list;
    std::size_t k = 0;
    for (const auto& [n, value] : names)
      list += (k++ == 0 ? "" : k == names.size() ? " or " : ", ") + std::string(n);
    // the match file's own sections by their names ('match.mode', not '<match file>.match.mode')
    const std::string_view top = "<match file>.";
    const std::string shown = path_.rfind(top, 0) == 0 ? path_.substr(top.size()) : path_;
    src_.fail(get(key), "'" + shown + "." + key + "' is '" + name + "', must be " + list);
    return false;
  }

  /// Reads a finite number in [lo, hi] (open at an end when `*_open`).
  bool number(const std::string& key, double& out, double lo, double hi, bool lo_open = false,
              bool hi_open = false) const {
    const YAML::Node n = get(key);
    if (!n) return false;
    double v = 0.0;
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      src_.fail(n, "'" + path_ + "." + key + "' must be a number");
    }
    if (!std::isfinite(v)) src_.fail(n, "'" + path_ + "." + key + "' must be finite");
    const bool below = lo_open ? v <= lo : v < lo;
    const bool above = hi_open ? v >= hi : v > hi;
    if (below || above) {
      std::ostringstream os;
      os << "'" << path_ << "." << key << "' is " << v << ", must be " << (lo_open ? "> " : ">= ")
         << lo;
      if (hi != kInf) os << " and " << (hi_open ? "< " : "<= ") << hi;
      src_.fail(n, os.str());
    }
    out = v;
    return true;
  }
  /// Positive number (> 0).
  bool positive(const std::string& key, double& out) const {
    return number(key, out, 0.0, kInf, true);
  }
  bool non_negative(const std::string& key, double& out) const {
    return number(key, out, 0.0, kInf);
  }
  bool integer(const std::string& key, int& out, int lo, int hi) const {
    const YAML::Node n = get(key);
    if (!n) return false;
    long long v = 0;
    try {
      v = n.as<long long>();
    } catch (const YAML::Exception&) {
      src_.fail(n, "'" + path_ + "." + key + "' must be an integer");
    }
    if (v < lo || v > hi) {
      src_.fail(n, "'" + path_ + "." + key + "' is " + std::to_string(v) + ", must be in [" +
                       std::to_string(lo) + ", " + std::to_string(hi) + "]");
    }
    out = static_cast<int>(v);
    return true;
  }
  bool text(const std::string& key, std::string& out) const {
    const YAML::Node n = get(key);
    if (!n) return false;
    if (!n.IsScalar()) src_.fail(n, "'" + path_ + "." + key + "' must be a string");
    out = n.as<std::string>();
    return true;
  }

 private:
  const Source& src_;
  YAML::Node node_;
  std::string path_;
};

/// Preset and type names become file names: letters, digits, '-' and '_' only.
bool is_plain_name(const std::string& name) {
  if (name.empty() || name.size() > 64) return false;
  return std::all_of(name.begin(), name.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '-' ||
           c == '_';
  });
}

bool file_exists(const std::string& path) {
  std::error_code ec;
  return std::filesystem::is_regular_file(path, ec);
}

/// yaml-cpp keeps both entries of a key given twice in one mapping and
/// reads the first: a later edit would pass unnoticed. Refused, with both lines.
void refuse_duplicate_keys(const YAML::Node& node, const std::string& file) {
  if (node.IsMap()) {
    std::map<std::string, int> first_line;
    for (const auto& kv : node) {
      if (kv.first.IsScalar()) {
        const std::string key = kv.first.Scalar();
        const int line = kv.first.Mark().line + 1;
        if (auto [it, fresh] = first_line.emplace(key, line); !fresh) {
          throw LoadFailure{Error{"key '" + key + "' is given twice in one mapping (first at line " +
                                      std::to_string(it->second) + ")",
                                  file, line, kv.first.Mark().column + 1}};
        }
      }
      refuse_duplicate_keys(kv.second, file);
    }
  } else if (node.IsSequence()) {
    for (const auto& item : node) refuse_duplicate_keys(item, file);
  }
}

YAML::Node parse_yaml_file(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw LoadFailure{Error{"is a folder, not a file", path}};
  errno = 0;
  std::ifstream in(path);
  if (!in) {  // the system's reason: no such file, permission denied, …
    const int why = errno;
    throw LoadFailure{Error{std::string("cannot open file: ") + (why != 0 ? std::strerror(why) : "unreadable"), path}};
  }
  std::stringstream buf;
  buf << in.rdbuf();
  YAML::Node root;
  try {
    root = YAML::Load(buf.str());
  } catch (const YAML::ParserException& e) {
    throw LoadFailure{Error{"YAML syntax: " + e.msg, path, e.mark.line + 1, e.mark.column + 1}};
  }
  refuse_duplicate_keys(root, path);
  return root;
}

/// Reads field keys; a match file's `field:` may also name a preset, a
/// preset file its own name and description.
void read_field(const Section& s, FieldDef& f, bool in_match_file) {
  const std::initializer_list<std::string_view> dims = {"length_m",
                                                        "width_m",
                                                        "line_width_m",
                                                        "centre_circle_radius_m",
                                                        "goal_width_m",
                                                        "goal_depth_m",
                                                        "goal_height_m",
                                                        "post_size_m",
                                                        "goal_area_depth_m",
                                                        "goal_area_width_m",
                                                        "penalty_area_depth_m",
                                                        "penalty_area_width_m",
                                                        "penalty_mark_distance_m",
                                                        "corner_arc_radius_m",
                                                        "boundary_m"};
  std::vector<std::string_view> allowed(dims);
  if (in_match_file) {
    allowed.push_back("preset");
  } else {
    allowed.push_back("name");
    allowed.push_back("description");
  }
  s.allow_only(allowed);
  s.positive("length_m", f.length_m);
  s.positive("width_m", f.width_m);
  s.positive("line_width_m", f.line_width_m);
  s.positive("centre_circle_radius_m", f.centre_circle_radius_m);
  s.positive("goal_width_m", f.goal_width_m);
  s.positive("goal_depth_m", f.goal_depth_m);
  s.positive("goal_height_m", f.goal_height_m);
  s.positive("post_size_m", f.post_size_m);
  s.positive("goal_area_depth_m", f.goal_area_depth_m);
  s.positive("goal_area_width_m", f.goal_area_width_m);
  s.positive("penalty_area_depth_m", f.penalty_area_depth_m);
  s.positive("penalty_area_width_m", f.penalty_area_width_m);
  s.positive("penalty_mark_distance_m", f.penalty_mark_distance_m);
  s.positive("corner_arc_radius_m", f.corner_arc_radius_m);
  s.positive("boundary_m", f.boundary_m);
}

void validate_field(const Source& src, const YAML::Node& where, const FieldDef& f) {
  if (auto problem = detail::field_problem(f)) src.fail(where, "field: " + *problem);
}

void read_perception(const Section& s, PerceptionDef& p) {
  s.allow_only({"fov_deg", "range_m", "own_position_sigma_m", "own_heading_sigma_rad",
                "teammate_sigma_m", "opponent_sigma_m", "ball_sigma_m", "ball_sigma_per_m",
                "correlation_time_s", "false_negative_rate", "delay_s", "odometry_sigma_rel"});
  s.number("fov_deg", p.fov_deg, 0.0, 360.0);
  s.number("range_m", p.range_m, 0.0, 50.0);
  s.number("own_position_sigma_m", p.own_position_sigma_m, 0.0, 5.0);
  s.number("own_heading_sigma_rad", p.own_heading_sigma_rad, 0.0, 3.15);
  s.number("teammate_sigma_m", p.teammate_sigma_m, 0.0, 5.0);
  s.number("opponent_sigma_m", p.opponent_sigma_m, 0.0, 5.0);
  s.number("ball_sigma_m", p.ball_sigma_m, 0.0, 5.0);
  s.number("ball_sigma_per_m", p.ball_sigma_per_m, 0.0, 1.0);
  s.number("correlation_time_s", p.correlation_time_s, 0.0, 60.0);
  s.number("false_negative_rate", p.false_negative_rate, 0.0, 1.0);
  s.number("delay_s", p.delay_s, 0.0, 2.0);
  s.number("odometry_sigma_rel", p.odometry_sigma_rel, 0.0, 1.0);
}

/// Reads a robot type's sections onto `t` (which may already hold a base type).
void read_robot_type(const Section& s, RobotTypeDef& t) {
  s.allow_only({"name", "description", "base", "body", "handler", "drive", "kicker", "camera",
                "perception", "range_sensors"});
  s.text("name", t.name);

  const Section body = s.child("body");
  body.allow_only({"length_m", "width_m", "chamfer_m", "height_m", "mass_kg"});
  body.number("length_m", t.length_m, 0.1, 1.0);
  body.number("width_m", t.width_m, 0.1, 1.0);
  body.number("chamfer_m", t.chamfer_m, 0.0, 0.3);
  body.number("height_m", t.height_m, 0.1, 1.5);
  body.number("mass_kg", t.mass_kg, 0.0, 80.0, true);  // MSL: at most 40 kg

  const Section handler = s.child("handler");
  handler.allow_only({"kind", "depth_m", "mouth_m", "throat_m", "grip_mps2"});
  handler.choice("kind", {{"guide_rail", BallHandler::kGuideRail}, {"front_pocket", BallHandler::kFrontPocket}},
                 t.handler);
  handler.number("depth_m", t.handler_depth_m, 0.0, 0.3);
  handler.number("mouth_m", t.handler_mouth_m, 0.0, 0.5, true);
  handler.number("throat_m", t.handler_throat_m, 0.0, 0.5, true);
  handler.number("grip_mps2", t.handler_grip_mps2, 0.0, 20.0);

  const Section drive = s.child("drive");
  drive.allow_only({"max_speed_mps", "max_reverse_speed_mps", "max_accel_mps2", "max_decel_mps2",
                    "max_omega_radps", "max_alpha_radps2", "response_lag_s", "lateral_grip_mps2",
                    "command_noise_rel"});
  drive.number("max_speed_mps", t.max_speed_mps, 0.0, 10.0, true);
  drive.number("max_reverse_speed_mps", t.max_reverse_speed_mps, 0.0, 10.0);
  drive.number("max_accel_mps2", t.max_accel_mps2, 0.0, 30.0, true);
  drive.number("max_decel_mps2", t.max_decel_mps2, 0.0, 30.0, true);
  drive.number("max_omega_radps", t.max_omega_radps, 0.0, 30.0, true);
  drive.number("max_alpha_radps2", t.max_alpha_radps2, 0.0, 200.0, true);
  drive.number("response_lag_s", t.response_lag_s, 0.0, 2.0);
  drive.number("lateral_grip_mps2", t.lateral_grip_mps2, 0.0, 100.0, true);
  drive.number("command_noise_rel", t.command_noise_rel, 0.0, 1.0);

  const Section kicker = s.child("kicker");
  kicker.allow_only({"max_speed_mps", "reload_s", "reach_m"});
  kicker.number("max_speed_mps", t.kick_max_speed_mps, 0.0, 20.0);
  kicker.number("reload_s", t.kick_reload_s, 0.0, 60.0);
  kicker.number("reach_m", t.kick_reach_m, 0.0, 0.3);

  const Section camera = s.child("camera");
  camera.allow_only({"fov_deg", "range_m", "pan_limit_deg", "pan_speed_dps"});
  camera.number("fov_deg", t.perception.fov_deg, 0.0, 360.0);
  camera.number("range_m", t.perception.range_m, 0.0, 50.0);
  double pan_limit_deg = t.pan_limit_rad / kDeg;
  if (camera.number("pan_limit_deg", pan_limit_deg, 0.0, 180.0))
    t.pan_limit_rad = pan_limit_deg * kDeg;
  double pan_speed_dps = t.pan_speed_radps / kDeg;
  if (camera.number("pan_speed_dps", pan_speed_dps, 0.0, 3600.0)) t.pan_speed_radps = pan_speed_dps * kDeg;

  const Section perception = s.child("perception");
  if (perception.get("fov_deg") || perception.get("range_m")) {
    s.source().fail(perception.node(),
                    "'" + perception.path() + "': a type sets fov_deg and range_m under camera");
  }
  read_perception(perception, t.perception);

  const Section rs = s.child("range_sensors");
  rs.allow_only({"ray_count", "range_m", "spread_deg", "sigma_m"});
  rs.integer("ray_count", t.range_sensors.ray_count, 0, kMaxRangeRays);
  rs.number("range_m", t.range_sensors.range_m, 0.0, 20.0, true);
  rs.number("spread_deg", t.range_sensors.spread_deg, 0.0, 360.0);
  rs.number("sigma_m", t.range_sensors.sigma_m, 0.0, 1.0);
}

void validate_robot_type(const Source& src, const YAML::Node& where, const RobotTypeDef& t) {
  if (auto problem = detail::robot_type_problem(t)) {
    src.fail(where, "robot type '" + t.name + "': " + *problem);
  }
}

/// Finds robot types by name: the match file's own robot_types first, then
/// the type files shipped in <config>/robots/.
class TypeResolver {
 public:
  TypeResolver(const Source& match_src, YAML::Node inline_types, std::string config_dir)
      : match_src_(match_src), inline_(std::move(inline_types)), dir_(std::move(config_dir)) {
    if (inline_ && !inline_.IsNull() && !inline_.IsMap()) {
      match_src_.fail(inline_, "'robot_types' must map type names to definitions");
    }
  }

  int resolve(const std::string& name, const YAML::Node& where, std::vector<RobotTypeDef>& out) {
    for (std::size_t i = 0; i < out.size(); ++i) {
      if (out[i].name == name) return static_cast<int>(i);
    }
    if (!resolving_.insert(name).second) {
      match_src_.fail(where, "robot type '" + name + "' is defined in terms of itself");
    }
    RobotTypeDef t = load(name, where, out);
    resolving_.erase(name);
    out.push_back(std::move(t));
    return static_cast<int>(out.size() - 1);
  }

 private:
  RobotTypeDef load(const std::string& name, const YAML::Node& where,
                    std::vector<RobotTypeDef>& out) {
    const YAML::Node& defined = inline_;  // const lookup never inserts
    if (defined && defined.IsMap() && defined[name]) {
      return from_section(Section(match_src_, defined[name], "robot_types." + name), name, out);
    }
    const std::string path = dir_ + "/robots/" + name + ".yaml";
    if (!is_plain_name(name) || !file_exists(path)) {
      match_src_.fail(where,
                      "unknown robot type '" + name + "' (not in robot_types, no " + path + ")");
    }
    files_.push_back(std::make_unique<Source>(Source{path}));
    return from_section(Section(*files_.back(), parse_yaml_file(path), name), name, out);
  }

  /// A type from its definition, on top of its `base` type when it names one.
  RobotTypeDef from_section(const Section& s, const std::string& name,
                            std::vector<RobotTypeDef>& out) {
    RobotTypeDef t;
    std::string base;
    if (s.text("base", base)) t = out[static_cast<std::size_t>(resolve(base, s.get("base"), out))];
    read_robot_type(s, t);
    t.name = name;
    validate_robot_type(s.source(), s.node(), t);
    return t;
  }

  const Source& match_src_;
  YAML::Node inline_;
  std::string dir_;
  std::set<std::string> resolving_;
  std::vector<std::unique_ptr<Source>> files_;
};

/// Default start poses: a goalie (if the team has one) on its goal line, the
/// others spread over the own half.
Pose2 default_start(const FieldDef& f, TeamId team, int slot, int team_size, bool goalie) {
  const double sign = team.value == 0 ? -1.0 : 1.0;  // team 0 defends the -x goal
  const double heading = team.value == 0 ? 0.0 : std::numbers::pi;
  if (goalie && slot == 0) return {sign * (f.half_length() - 0.5), 0.0, normalize_angle(heading)};
  if (!goalie) {
    ++slot;  // field players take slots 1..n
    ++team_size;
  }
  const int field_players = team_size - 1;
  const double depth = 0.25 + 0.45 * static_cast<double>(slot % 2);  // alternate rows
  const double y =
      f.half_width() * (2.0 * static_cast<double>(slot) / (field_players + 1) - 1.0) * 0.8;
  return {sign * f.half_length() * depth, y, normalize_angle(heading)};
}

/// A list of `n` numbers at `node`, or a failure naming `what`.
std::vector<double> numbers_at(const Source& src, const YAML::Node& node, std::size_t n,
                               const std::string& what) {
  if (!node.IsSequence() || node.size() != n) {
    src.fail(node, "'" + what + "' must be a list of " + std::to_string(n) + " numbers");
  }
  std::vector<double> v(n);
  for (std::size_t k = 0; k < n; ++k) {
    try {
      v[k] = node[k].as<double>();
    } catch (const YAML::Exception&) {
      src.fail(node[k], "'" + what + "' must hold numbers");
    }
    if (!std::isfinite(v[k])) src.fail(node[k], "'" + what + "' must hold finite numbers");
  }
  return v;
}

/// The camera set-up and realism of a ground-truth section (a preset file or
/// the match's overrides) onto `g`.
void read_groundtruth(const Section& s, GroundTruthDef& g, bool in_match_file) {
  std::vector<std::string_view> allowed = {"rate_hz", "image_size", "cameras", "realism"};
  if (in_match_file) {
    allowed.insert(allowed.end(), {"preset", "live", "global_state"});
  } else {
    allowed.insert(allowed.end(), {"name", "description"});
  }
  s.allow_only(allowed);
  const Source& src = s.source();
  if (const YAML::Node n = s.get("live")) {
    if (!n.IsScalar()) src.fail(n, "'" + s.path() + ".live' must be true or false");
    g.live = n.as<bool>();
  }
  if (const YAML::Node n = s.get("global_state")) {
    if (!n.IsScalar()) src.fail(n, "'" + s.path() + ".global_state' must be true or false");
    g.global_state = n.as<bool>();
  }
  s.number("rate_hz", g.rate_hz, 0.1, 200.0);
  if (const YAML::Node n = s.get("image_size")) {
    const std::vector<double> v = numbers_at(src, n, 2, s.path() + ".image_size");
    if (v[0] < 64 || v[0] > 4096 || v[1] < 48 || v[1] > 4096 || v[0] != std::floor(v[0]) ||
        v[1] != std::floor(v[1])) {
      src.fail(n, "'" + s.path() +
                      ".image_size' must be [width, height] in whole pixels, "
                      "64..4096 by 48..4096");
    }
    g.image_width_px = static_cast<int>(v[0]);
    g.image_height_px = static_cast<int>(v[1]);
  }
  if (const YAML::Node cams = s.get("cameras")) {
    if (!cams.IsSequence() || cams.size() == 0 || cams.size() > 16) {
      src.fail(cams, "'" + s.path() + ".cameras' must be a list of 1 to 16 cameras");
    }
    g.cameras.clear();
    for (std::size_t k = 0; k < cams.size(); ++k) {
      const Section c(src, cams[k], s.path() + ".cameras[" + std::to_string(k) + "]");
      c.allow_only({"position", "yaw_deg", "fov_deg", "k1", "k2"});
      CameraDef cam;
      const YAML::Node pos = c.get("position");
      if (!pos) src.fail(cams[k], "'" + c.path() + "' has no position [x_m, y_m, height_m]");
      const std::vector<double> p = numbers_at(src, pos, 3, c.path() + ".position");
      if (p[2] < 1.0 || p[2] > 30.0) {
        src.fail(pos, "'" + c.path() + ".position' height must be 1 to 30 m above the floor");
      }
      cam.x_m = p[0];
      cam.y_m = p[1];
      cam.height_m = p[2];
      c.number("yaw_deg", cam.yaw_deg, -360.0, 360.0);
      c.number("fov_deg", cam.fov_deg, 10.0, 150.0);
      c.number("k1", cam.k1, -0.5, 0.5);
      c.number("k2", cam.k2, -0.5, 0.5);
      g.cameras.push_back(cam);
    }
  }
  const Section realism = s.child("realism");
  realism.allow_only({"noise_sigma", "illumination_variation", "exposure_s"});
  realism.number("noise_sigma", g.noise_sigma, 0.0, 64.0);
  realism.number("illumination_variation", g.illumination_variation, 0.0, 0.9);
  realism.number("exposure_s", g.exposure_s, 0.0, 0.1);
}

MatchModel build(const Source& src, const YAML::Node& root, const std::string& config_dir) {
  if (!root || !root.IsMap()) src.fail(root, "a match file must be a YAML mapping");
  const Section top(src, root, "<match file>");
  top.allow_only({"match", "field", "ball", "physics", "control", "radio", "perception",
                  "robot_types", "teams", "server", "referee", "groundtruth"});
  MatchModel m;
  m.source_file = src.file;

  const Section match = top.child("match");
  match.allow_only({"name", "seed", "mode", "duration_s"});
  match.text("name", m.name);
  if (const YAML::Node n = match.get("seed")) {
    try {
      m.seed = n.as<std::uint64_t>();
    } catch (const YAML::Exception&) {
      src.fail(n, "'match.seed' must be a non-negative integer below 2^64");
    }
  }
  match.choice("mode", {{"sync", MatchMode::kSync}, {"realtime", MatchMode::kRealtime}}, m.mode);
  match.positive("duration_s", m.duration_s);

  // field: a preset file, then the match's overrides
  const Section field = top.child("field");
  std::string preset = "seed-lab";
  field.text("preset", preset);
  {
    const std::string path = config_dir + "/fields/" + preset + ".yaml";
    if (!is_plain_name(preset) || !file_exists(path)) {
      src.fail(field.present() ? field.get("preset") : root,
               "unknown field preset '" + preset + "' (no " + path + ")");
    }
    const Source psrc{path};
    read_field(Section(psrc, parse_yaml_file(path), "field preset " + preset), m.field, false);
    m.field.preset = preset;
  }
  read_field(field, m.field, true);
  validate_field(src, field.present() ? field.node() : root, m.field);

  // ground truth: the cameras of a preset (by default the field's), then the match's overrides
  {
    const Section gt = top.child("groundtruth");
    std::string gpreset = m.field.preset;
    const bool named = gt.text("preset", gpreset);
    const std::string path = config_dir + "/groundtruth/" + gpreset + ".yaml";
    if (is_plain_name(gpreset) && file_exists(path)) {
      const Source gsrc{path};
      read_groundtruth(Section(gsrc, parse_yaml_file(path), "groundtruth preset " + gpreset),
                       m.groundtruth, false);
      m.groundtruth.preset = gpreset;
    } else if (named) {
      src.fail(gt.get("preset"), "unknown groundtruth preset '" + gpreset + "' (no " + path + ")");
    }
    read_groundtruth(gt, m.groundtruth, true);
  }

  const Section server = top.child("server");
  server.allow_only({"control_token", "referee_token"});
  server.text("control_token", m.control_token);
  server.text("referee_token", m.referee_token);

  const Section referee = top.child("referee");
  referee.allow_only({"mode", "half_duration_s", "half_time_break_s", "restart_delay_s",
                      "prepare_timeout_s", "kick_timeout_s", "opponent_distance_m",
                      "teammate_distance_m", "dropped_ball_distance_m", "dropped_ball_inset_m",
                      "min_kick_travel_m", "stuck_time_s", "stuck_radius_m", "holding_radius_m",
                      "possession_gap_s", "refbox_ports", "refbox_team_ids"});
  {
    RefereeDef& r = m.referee;
    referee.choice("mode", {{"active", RefereeMode::kActive}, {"passive", RefereeMode::kPassive}, {"off", RefereeMode::kOff}},
                   r.mode);
    referee.positive("half_duration_s", r.half_duration_s);
    referee.non_negative("half_time_break_s", r.half_time_break_s);
    referee.non_negative("restart_delay_s", r.restart_delay_s);
    referee.positive("prepare_timeout_s", r.prepare_timeout_s);
    referee.positive("kick_timeout_s", r.kick_timeout_s);
    referee.non_negative("opponent_distance_m", r.opponent_distance_m);
    referee.non_negative("teammate_distance_m", r.teammate_distance_m);
    referee.non_negative("dropped_ball_distance_m", r.dropped_ball_distance_m);
    referee.non_negative("dropped_ball_inset_m", r.dropped_ball_inset_m);
    referee.non_negative("min_kick_travel_m", r.min_kick_travel_m);
    referee.positive("stuck_time_s", r.stuck_time_s);
    referee.positive("stuck_radius_m", r.stuck_radius_m);
    referee.positive("holding_radius_m", r.holding_radius_m);
    referee.non_negative("possession_gap_s", r.possession_gap_s);
    for (const char* key : {"refbox_ports", "refbox_team_ids"}) {
      const YAML::Node n = referee.get(key);
      if (n && (!n.IsSequence() || n.size() != 2)) {
        src.fail(n, std::string("'referee.") + key + "' must be a list of two, one per team");
      }
    }
    if (const YAML::Node n = referee.get("refbox_ports")) {
      for (int t = 0; t < 2; ++t) {
        try {
          r.refbox_port[t] = n[t].as<int>();
        } catch (const YAML::Exception&) {
          r.refbox_port[t] = -1;
        }
        if (r.refbox_port[t] < 0 || r.refbox_port[t] > 65535) {
          src.fail(n[t], "'referee.refbox_ports' must hold ports 0..65535 (0: any free port)");
        }
      }
      if (r.refbox_port[0] == r.refbox_port[1] && r.refbox_port[0] != 0) {
        src.fail(n, "'referee.refbox_ports': each team needs its own port");
      }
    }
    if (const YAML::Node n = referee.get("refbox_team_ids")) {
      for (int t = 0; t < 2; ++t) {
        if (!n[t].IsScalar()) src.fail(n[t], "'referee.refbox_team_ids' must hold strings");
        r.refbox_team_id[t] = n[t].as<std::string>();
        if (r.refbox_team_id[t].empty()) {
          src.fail(n[t], "'referee.refbox_team_ids' entries must not be empty (\"\" is "
                         "targetTeam for both teams)");
        }
      }
      if (r.refbox_team_id[0] == r.refbox_team_id[1]) {
        src.fail(n, "'referee.refbox_team_ids': each team needs its own id");
      }
    }
    // with a referee the match lasts two halves and the break, unless the file says otherwise
    if (r.mode != RefereeMode::kOff && !match.get("duration_s")) {
      m.duration_s = 2.0 * r.half_duration_s + r.half_time_break_s + 1.0;
    }
  }

  const Section ball = top.child("ball");
  ball.allow_only({"radius_m", "mass_kg", "restitution", "friction", "rolling_resistance",
                   "spin_damping_per_s"});
  ball.number("radius_m", m.ball.radius_m, 0.05, 0.3);
  ball.positive("mass_kg", m.ball.mass_kg);
  ball.number("restitution", m.ball.restitution, 0.0, 1.0);
  ball.non_negative("friction", m.ball.friction);
  ball.number("rolling_resistance", m.ball.rolling_resistance, 0.0, 1.0, true);
  ball.non_negative("spin_damping_per_s", m.ball.spin_damping_per_s);

  const Section physics = top.child("physics");
  physics.allow_only({"step_s", "velocity_iterations", "position_iterations"});
  physics.number("step_s", m.rates.physics_step_s, 0.0005, 0.01, true);
  physics.integer("velocity_iterations", m.rates.velocity_iterations, 1, 100);
  physics.integer("position_iterations", m.rates.position_iterations, 1, 100);

  const Section control = top.child("control");
  control.allow_only({"cycle_s"});
  control.number("cycle_s", m.rates.control_cycle_s, 0.001, 1.0);
  {
    const double ratio = m.rates.control_cycle_s / m.rates.physics_step_s;
    if (std::abs(ratio - std::round(ratio)) > 1e-6 || std::round(ratio) < 1.0) {
      src.fail(control.present() ? control.get("cycle_s") : root,
               "'control.cycle_s' must be a whole multiple of 'physics.step_s'");
    }
  }

  const Section radio = top.child("radio");
  radio.allow_only({"latency_s", "latency_jitter_s", "quality", "burstiness", "mean_outage_s",
                    "max_payload_bytes", "min_interval_s", "inbox_capacity"});
  radio.number("latency_s", m.radio.latency_s, 0.0, 5.0);
  radio.number("latency_jitter_s", m.radio.latency_jitter_s, 0.0, 5.0);
  radio.number("quality", m.radio.quality, 0.0, 1.0);
  radio.number("burstiness", m.radio.burstiness, 0.0, 1.0);
  radio.positive("mean_outage_s", m.radio.mean_outage_s);
  radio.integer("max_payload_bytes", m.radio.max_payload_bytes, 1,
                static_cast<int>(kMaxRadioPayloadBytes));
  radio.non_negative("min_interval_s", m.radio.min_interval_s);
  radio.integer("inbox_capacity", m.radio.inbox_capacity, 1, 4096);

  // robots and teams
  const YAML::Node teams = root["teams"];
  if (!teams) src.fail(root, "the match file has no 'teams' (two are needed)");
  if (!teams.IsSequence() || teams.size() != 2) {
    src.fail(teams, "'teams' must be a list of exactly two teams");
  }
  TypeResolver types(src, root["robot_types"], config_dir);
  const Section all_perception = top.child("perception");
  {
    PerceptionDef checked;  // refuse a bad 'perception' even in a match without robots
    read_perception(all_perception, checked);
  }
  for (std::uint8_t ti = 0; ti < 2; ++ti) {
    const Section team(src, teams[ti], "teams[" + std::to_string(ti) + "]");
    team.allow_only({"name", "color", "token", "goalie", "robots"});
    TeamDef& td = m.teams[ti];
    td.name = ti == 0 ? "cyan" : "magenta";
    td.color = ti == 0 ? TeamColor::kCyan : TeamColor::kMagenta;
    team.text("name", td.name);
    team.text("token", td.token);
    team.choice("color", {{"cyan", TeamColor::kCyan}, {"magenta", TeamColor::kMagenta}}, td.color);
    team.choice("goalie", {{"lowest", GoalieRule::kLowestNumber}, {"none", GoalieRule::kNone}}, td.goalie);
    if (ti == 1 && td.color == m.teams[0].color) {
      // named from the colour itself: a team may have its colour by default
      src.fail(team.get("color") ? team.get("color") : team.node(),
               std::string("both teams have the colour ") + (td.color == TeamColor::kCyan ? "cyan" : "magenta"));
    }
    if (ti == 1 && td.name == m.teams[0].name) {
      src.fail(team.get("name") ? team.get("name") : team.node(),
               "both teams are named '" + td.name + "' (agents join by team name)");
    }
    const YAML::Node robots = team.get("robots");
    if (!robots || !robots.IsSequence()) {
      src.fail(team.node(), "'" + team.path() + ".robots' must be a list");
    }
    if (robots.size() > 11)
      src.fail(robots, "'" + team.path() + ".robots' lists more than 11 robots");
    std::map<int, YAML::Node> numbers;
    std::vector<RobotDef> team_robots;
    for (std::size_t ri = 0; ri < robots.size(); ++ri) {
      const Section r(src, robots[ri], team.path() + ".robots[" + std::to_string(ri) + "]");
      r.allow_only({"number", "type", "start", "perception"});
      RobotDef rd;
      rd.team = TeamId{ti};
      if (!r.integer("number", rd.number, 1, 99))
        src.fail(r.node(), "'" + r.path() + "' has no number");
      // the cameras run in this match (live, or a realtime match): their top
      // marker must be able to say the number
      const bool cameras_run = !m.groundtruth.cameras.empty() && (m.groundtruth.live || m.mode == MatchMode::kRealtime);
      if (cameras_run && rd.number > kMaxGroundTruthMarkerNumber) {
        src.fail(r.get("number"), "player " + std::to_string(rd.number) + " of '" + td.name +
                                      "': the ground-truth cameras run in this match and their top marker "
                                      "encodes numbers 1 to " + std::to_string(kMaxGroundTruthMarkerNumber));
      }
      if (auto [it, fresh] = numbers.emplace(rd.number, r.get("number")); !fresh) {
        src.fail(r.get("number"), "two robots of team '" + td.name + "' have number " +
                                      std::to_string(rd.number) + " (first at line " +
                                      std::to_string(it->second.Mark().line + 1) + ")");
      }
      std::string type;
      if (!r.text("type", type)) src.fail(r.node(), "'" + r.path() + "' has no type");
      rd.type_index = types.resolve(type, r.get("type"), m.robot_types);
      rd.perception = m.robot_types[static_cast<std::size_t>(rd.type_index)].perception;
      read_perception(all_perception, rd.perception);
      read_perception(r.child("perception"), rd.perception);
      if (const YAML::Node start = r.get("start")) {
        if (!start.IsSequence() || start.size() != 3) {
          src.fail(start, "'" + r.path() + ".start' must be [x_m, y_m, heading_deg]");
        }
        double v[3];
        for (std::size_t k = 0; k < 3; ++k) {
          try {
            v[k] = start[k].as<double>();
          } catch (const YAML::Exception&) {
            src.fail(start[k], "'" + r.path() + ".start' must hold numbers");
          }
          if (!std::isfinite(v[k])) src.fail(start[k], "'" + r.path() + ".start' must be finite");
        }
        if (std::abs(v[0]) > m.field.half_length() + m.field.boundary_m - 0.3 ||
            std::abs(v[1]) > m.field.half_width() + m.field.boundary_m - 0.3) {
          src.fail(start, "'" + r.path() + ".start' lies outside the safety barrier");
        }
        rd.start = {v[0], v[1], normalize_angle(v[2] * kDeg)};
      } else {
        rd.start.theta = 1e9;  // marks "use the default formation"
      }
      team_robots.push_back(std::move(rd));
    }
    std::sort(team_robots.begin(), team_robots.end(),
              [](const RobotDef& a, const RobotDef& b) { return a.number < b.number; });
    for (std::size_t k = 0; k < team_robots.size(); ++k) {
      RobotDef& rd = team_robots[k];
      if (rd.start.theta > 100.0) {
        rd.start = default_start(m.field, rd.team, static_cast<int>(k),
                                 static_cast<int>(team_robots.size()),
                                 td.goalie == GoalieRule::kLowestNumber && team_robots.size() >= 2);
      }
      rd.id = RobotId{static_cast<std::uint8_t>(m.robots.size())};
      td.robots.push_back(rd.id);
      m.robots.push_back(std::move(rd));
    }
  }
  // a type the match file defines but no robot uses is checked all the same:
  // a mistake in it must not wait for the day a robot is given that type
  if (const YAML::Node inline_types = top.get("robot_types"); inline_types && inline_types.IsMap()) {
    for (const auto& kv : inline_types) {
      const std::string name = kv.first.as<std::string>();
      const bool used = std::any_of(m.robot_types.begin(), m.robot_types.end(),
                                    [&](const RobotTypeDef& t) { return t.name == name; });
      if (used) continue;
      std::vector<RobotTypeDef> scratch = m.robot_types;  // read and validated, then dropped
      types.resolve(name, kv.first, scratch);
    }
  }
  // bodies that start inside each other would be thrown apart by the first step
  auto core_radius = [&](const RobotDef& r) {
    const RobotTypeDef& t = m.robot_types[static_cast<std::size_t>(r.type_index)];
    return 0.5 * std::min(t.length_m, t.width_m);
  };
  for (std::size_t a = 0; a < m.robots.size(); ++a) {
    const RobotDef& ra = m.robots[a];
    const auto name = [&](const RobotDef& r) {
      return m.teams[r.team.value].name + " " + std::to_string(r.number);
    };
    for (std::size_t b = a + 1; b < m.robots.size(); ++b) {
      const RobotDef& rb = m.robots[b];
      if ((ra.start.position() - rb.start.position()).norm() < core_radius(ra) + core_radius(rb)) {
        src.fail(teams, "robots " + name(ra) + " and " + name(rb) + " start inside each other");
      }
    }
  }
  return m;
}

LoadResult run_loader(const std::string& file, const std::function<YAML::Node()>& parse,
                      const LoadOptions& options) {
  try {
    const Source src{file};
    const std::string dir = options.config_dir.empty() ? default_config_dir() : options.config_dir;
    return build(src, parse(), dir);
  } catch (const LoadFailure& f) {
    return f.error;
  } catch (const YAML::Exception& e) {
    // yaml-cpp reports structural problems (e.g. a scalar used as a map) this way.
    return Error{e.msg, file, e.mark.line + 1, e.mark.column + 1};
  }
}

}  // namespace

int RatesDef::steps_per_cycle() const {
  return static_cast<int>(std::lround(control_cycle_s / physics_step_s));
}

std::string default_config_dir() {
  if (const char* env = std::getenv("MIDSIZE_CONFIG_DIR"); env != nullptr && *env != '\0') {
    return env;
  }
  // an installed program: PREFIX/bin/program finds PREFIX/share/midsize/config
  static const std::string installed = [] {
    std::error_code ec;
    const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
    if (ec) return std::string();
    const std::filesystem::path dir = exe.parent_path().parent_path() / "share" / "midsize" / "config";
    return std::filesystem::is_directory(dir / "matches", ec) ? dir.string() : std::string();
  }();
  if (!installed.empty()) return installed;
  return MIDSIZE_CONFIG_DIR;  // the source tree's, for programs run from the build
}

LoadResult load_match_file(const std::string& path, const LoadOptions& options) {
  return run_loader(
      path, [&] { return parse_yaml_file(path); }, options);
}

LoadResult load_match_string(const std::string& yaml_text, const LoadOptions& options) {
  return run_loader(
      "<string>",
      [&] {
        YAML::Node root;
        try {
          root = YAML::Load(yaml_text);
        } catch (const YAML::ParserException& e) {
          throw LoadFailure{
              Error{"YAML syntax: " + e.msg, "<string>", e.mark.line + 1, e.mark.column + 1}};
        }
        refuse_duplicate_keys(root, "<string>");
        return root;
      },
      options);
}

}  // namespace midsize::sim
