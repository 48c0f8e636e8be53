#include "midsize/groundtruth/evaluation.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "midsize/sim/random_streams.hpp"
#include "midsize/sim/testing/scripts.hpp"

namespace midsize::groundtruth {
namespace {

constexpr double kMatchRadiusM = 0.10;      // a robot detection farther than this is false
constexpr double kBallMatchRadiusM = 0.15;  // the same for the ball
constexpr double kBallExpectedShare = 0.5;  // a ball half hidden need not be seen

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size())));
  return v[std::min(v.size() - 1, rank == 0 ? 0 : rank - 1)];
}
double mean(const std::vector<double>& v) {
  if (v.empty()) return 0.0;
  double s = 0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}

/// Whether the segment from p to the camera passes through a robot's box.
bool hidden(const Eigen::Vector3d& p, const Eigen::Vector3d& cam, const sim::WorldState& w,
            const sim::MatchModel& model) {
  const Eigen::Vector3d d = cam - p;
  for (std::size_t i = 0; i < w.robots.size(); ++i) {
    const sim::RobotTypeDef& t =
        model.robot_types[static_cast<std::size_t>(model.robots[i].type_index)];
    const double c = std::cos(w.robots[i].pose.theta), s = std::sin(w.robots[i].pose.theta);
    const double ox = p.x() - w.robots[i].pose.x, oy = p.y() - w.robots[i].pose.y;
    const double lx = c * ox + s * oy, ly = -s * ox + c * oy;
    const double dx = c * d.x() + s * d.y(), dy = -s * d.x() + c * d.y();
    double t0 = 1e-9, t1 = 1.0;
    auto slab = [&](double o, double dd, double lo, double hi) {
      if (std::abs(dd) < 1e-12) return o >= lo && o <= hi;
      double a = (lo - o) / dd, b = (hi - o) / dd;
      if (a > b) std::swap(a, b);
      t0 = std::max(t0, a);
      t1 = std::min(t1, b);
      return t0 <= t1;
    };
    if (slab(lx, dx, -0.5 * t.length_m, 0.5 * t.length_m) &&
        slab(ly, dy, -0.5 * t.width_m, 0.5 * t.width_m) && slab(p.z(), d.z(), 0.0, t.height_m)) {
      return true;
    }
  }
  return false;
}

}  // namespace

bool robot_expected(const std::vector<Camera>& cameras, const sim::WorldState& w,
                    const sim::MatchModel& model, std::size_t robot) {
  const sim::Pose2& p = w.robots[robot].pose;
  const double z =
      model.robot_types[static_cast<std::size_t>(model.robots[robot].type_index)].height_m;
  for (const Camera& c : cameras) {
    bool whole = true;
    for (int k = 0; k < 8 && whole; ++k) {
      const double a = k * std::numbers::pi / 4.0;
      const auto px =
          c.project({p.x + kPatternRadiusM * std::cos(a), p.y + kPatternRadiusM * std::sin(a), z});
      whole = px && c.in_image(*px, 1.0);
    }
    if (whole) return true;
  }
  return false;
}

double ball_visible_share(const std::vector<Camera>& cameras, const sim::WorldState& w,
                          const sim::MatchModel& model) {
  const double r = model.ball.radius_m;
  const Eigen::Vector3d centre{w.ball.position.x, w.ball.position.y, r};
  double best = 0.0;
  for (const Camera& c : cameras) {
    // points of the silhouette and the inside, as the camera sees the ball
    const Eigen::Vector3d view = (c.position() - centre).normalized();
    Eigen::Vector3d e1 = view.cross(Eigen::Vector3d::UnitZ());
    if (e1.norm() < 1e-6) e1 = Eigen::Vector3d::UnitX();
    e1.normalize();
    const Eigen::Vector3d e2 = view.cross(e1);
    int seen = 0, total = 0;
    for (double rr : {0.0, 0.5, 0.9}) {
      const int n = rr == 0.0 ? 1 : 8;
      for (int k = 0; k < n; ++k) {
        const double a = 2.0 * std::numbers::pi * k / n;
        const Eigen::Vector3d p = centre +
                                  r * 0.99 * view * std::sqrt(std::max(0.0, 1.0 - rr * rr)) +
                                  r * rr * (std::cos(a) * e1 + std::sin(a) * e2);
        ++total;
        const auto px = c.project(p);
        if (px && c.in_image(*px) && !hidden(p, c.position(), w, model)) ++seen;
      }
    }
    best = std::max(best, static_cast<double>(seen) / total);
  }
  return best;
}

void Accuracy::add(const Frame& frame, const sim::MatchModel& model, const sim::WorldState& truth,
                   const std::vector<Camera>& cameras) {
  ++frames;
  for (const CameraFrame& c : frame.cameras) {
    counts.blobs += c.counts.blobs;
    counts.rejected_blobs += c.counts.rejected_blobs;
    counts.rejected_groups += c.counts.rejected_groups;
    counts.partial_patterns += c.counts.partial_patterns;
  }
  robot_detections += frame.robots.size();
  ball_detections += frame.balls.size();
  std::vector<bool> found(model.robots.size(), false);
  for (const RobotDetection& d : frame.robots) {
    int who = -1;
    for (std::size_t i = 0; i < model.robots.size(); ++i) {
      if (static_cast<int>(model.robots[i].team.value) == d.team &&
          static_cast<std::uint32_t>(model.robots[i].number) == d.number) {
        who = static_cast<int>(i);
      }
    }
    const bool near =
        who >= 0 &&
        std::hypot(truth.robots[static_cast<std::size_t>(who)].pose.x - d.x_m,
                   truth.robots[static_cast<std::size_t>(who)].pose.y - d.y_m) <= kMatchRadiusM;
    if (!near) {
      ++robot_fp;
      for (const sim::RobotState& r : truth.robots) {
        if (std::hypot(r.pose.x - d.x_m, r.pose.y - d.y_m) <= kMatchRadiusM) ++identity_swaps;
      }
      continue;
    }
    found[static_cast<std::size_t>(who)] = true;
    const sim::Pose2& p = truth.robots[static_cast<std::size_t>(who)].pose;
    pos_err_cm.push_back(100.0 * std::hypot(p.x - d.x_m, p.y - d.y_m));
    orient_err_deg.push_back(
        std::abs(std::remainder(d.theta_rad - p.theta, 2.0 * std::numbers::pi)) * 180.0 /
        std::numbers::pi);
  }
  for (std::size_t i = 0; i < model.robots.size(); ++i) {
    if (!robot_expected(cameras, truth, model, i)) continue;
    ++expected_robots;
    if (!found[i]) ++robot_fn;
  }
  const bool ball_expected = ball_visible_share(cameras, truth, model) >= kBallExpectedShare;
  bool ball_found = false;
  for (const BallDetection& b : frame.balls) {
    const double e = std::hypot(b.x_m - truth.ball.position.x, b.y_m - truth.ball.position.y);
    if (e > kBallMatchRadiusM) {
      ++ball_fp;
      continue;
    }
    ball_found = true;
    ball_err_cm.push_back(100.0 * e);
  }
  if (ball_expected) {
    ++expected_balls;
    if (!ball_found) ++ball_fn;
  }
  expected_objects = expected_robots + expected_balls;
}

nlohmann::json Accuracy::to_json() const {
  auto pct = [](std::uint64_t a, std::uint64_t b) {
    return b == 0 ? 0.0 : 100.0 * static_cast<double>(a) / static_cast<double>(b);
  };
  const double max_pos =
      pos_err_cm.empty() ? 0.0 : *std::max_element(pos_err_cm.begin(), pos_err_cm.end());
  const double max_or = orient_err_deg.empty()
                            ? 0.0
                            : *std::max_element(orient_err_deg.begin(), orient_err_deg.end());
  return {{"pos_err_mean_cm", mean(pos_err_cm)},
          {"pos_err_p95_cm", percentile(pos_err_cm, 0.95)},
          {"pos_err_p99_cm", percentile(pos_err_cm, 0.99)},
          {"pos_err_max_cm", max_pos},
          {"orient_err_mean_deg", mean(orient_err_deg)},
          {"orient_err_p95_deg", percentile(orient_err_deg, 0.95)},
          {"orient_err_p99_deg", percentile(orient_err_deg, 0.99)},
          {"orient_err_max_deg", max_or},
          {"robot_fp_pct", pct(robot_fp, robot_detections)},
          {"robot_fn_pct", pct(robot_fn, expected_robots)},
          {"ball_fp_pct", pct(ball_fp, ball_detections)},
          {"ball_fn_pct", pct(ball_fn, expected_balls)},
          {"ball_err_mean_cm", mean(ball_err_cm)},
          {"ball_err_max_cm",
           ball_err_cm.empty() ? 0.0 : *std::max_element(ball_err_cm.begin(), ball_err_cm.end())},
          {"identity_swaps", identity_swaps},
          {"frames", frames},
          {"expected_objects", expected_objects},
          {"expected_robots", expected_robots},
          {"expected_balls", expected_balls},
          {"robot_detections", robot_detections},
          {"ball_detections", ball_detections},
          {"rejected_groups", counts.rejected_groups},
          {"partial_patterns", counts.partial_patterns}};
}

std::string Accuracy::summary() const {
  const nlohmann::json a = to_json();
  char line[512];
  std::snprintf(line, sizeof line,
                "frames %llu, objects %llu: position mean %.2f / p99 %.2f / max %.2f cm, "
                "orientation mean %.2f / p99 %.2f / max %.2f deg, robot FP %.3f%% FN %.3f%%, ball "
                "FP %.3f%% FN %.3f%%, identity swaps %llu",
                static_cast<unsigned long long>(frames),
                static_cast<unsigned long long>(expected_objects),
                a["pos_err_mean_cm"].get<double>(), a["pos_err_p99_cm"].get<double>(),
                a["pos_err_max_cm"].get<double>(), a["orient_err_mean_deg"].get<double>(),
                a["orient_err_p99_deg"].get<double>(), a["orient_err_max_deg"].get<double>(),
                a["robot_fp_pct"].get<double>(), a["robot_fn_pct"].get<double>(),
                a["ball_fp_pct"].get<double>(), a["ball_fn_pct"].get<double>(),
                static_cast<unsigned long long>(identity_swaps));
  return line;
}

Accuracy evaluate_static(System& system, const sim::MatchModel& model, int frames,
                         const ProgressFn& progress) {
  Accuracy acc;
  sim::WorldState w;
  w.robots.resize(model.robots.size());
  std::uint64_t s = sim::stream_state(model.seed, sim::Stream::kEvaluationPoses);
  auto next = [&]() {
    s ^= s << 13, s ^= s >> 7, s ^= s << 17;
    return static_cast<double>(s >> 11) / 9007199254740992.0;
  };
  const double hx = model.field.half_length(), hy = model.field.half_width();
  for (int k = 0; k < frames; ++k) {
    // every fourth frame puts four robots into the corners, every other
    // fourth five along the overlap of the cameras; the rest anywhere, apart
    std::vector<Eigen::Vector2d> placed;
    for (std::size_t i = 0; i < w.robots.size(); ++i) {
      Eigen::Vector2d p;
      for (int attempt = 0; attempt < 1000; ++attempt) {
        if (k % 4 == 1 && i < 5 && attempt < 100) {
          p = {(next() - 0.5) * 0.6, (2.0 * next() - 1.0) * (hy - 0.3)};  // the overlap
        } else if (k % 4 == 2 && i < 4 && attempt < 100) {
          const double sx = (i & 1) ? 1.0 : -1.0, sy = (i & 2) ? 1.0 : -1.0;
          p = {sx * (hx - 0.3 - 0.4 * next()), sy * (hy - 0.3 - 0.4 * next())};  // a corner
        } else {
          p = {(2.0 * next() - 1.0) * (hx - 0.3), (2.0 * next() - 1.0) * (hy - 0.3)};
        }
        bool free = true;
        for (const auto& q : placed) free = free && (p - q).norm() > 0.75;
        if (free) break;
      }
      placed.push_back(p);
      w.robots[i].pose = {p.x(), p.y(), (2.0 * next() - 1.0) * std::numbers::pi};
      w.robots[i].velocity = {0, 0};
      w.robots[i].omega_radps = 0;
    }
    for (int attempt = 0; attempt < 200; ++attempt) {
      w.ball.position = {(2.0 * next() - 1.0) * hx, (2.0 * next() - 1.0) * hy};
      bool free = true;
      for (const auto& q : placed) {
        free = free && (Eigen::Vector2d{w.ball.position.x, w.ball.position.y} - q).norm() > 0.5;
      }
      if (free) break;
    }
    w.ball.velocity = {0, 0};
    w.time_s = k / model.groundtruth.rate_hz;
    const Frame f = system.capture(w, static_cast<std::uint64_t>(k));
    acc.add(f, model, w, system.cameras());
    if (progress) progress(static_cast<std::uint64_t>(k) + 1, static_cast<std::uint64_t>(frames));
  }
  return acc;
}

Accuracy evaluate_dynamic(System& system, const sim::MatchModel& model, double seconds,
                          const ProgressFn& progress) {
  Accuracy acc;
  sim::Simulation sim(model);
  sim::ScriptedPlayers players(model, sim::ScriptKind::kChase);
  FrameTrigger trigger(system, [&](const sim::WorldState& w, std::uint64_t frame) {
    acc.add(system.capture(w, frame), model, w, system.cameras());
  });
  const auto cycles = static_cast<std::uint64_t>(seconds / model.rates.control_cycle_s);
  for (std::uint64_t c = 0; c < cycles; ++c) {
    players.command_all(sim);
    // the cameras watch every physics step, as match::MatchCore has them do
    for (int k = 0; k < model.rates.steps_per_cycle(); ++k) {
      sim.step();
      trigger.after_step(sim.state());
    }
    sim.close_cycle();
    if (progress) progress(c + 1, cycles);
  }
  return acc;
}

}  // namespace midsize::groundtruth
