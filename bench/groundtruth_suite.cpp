// The groundtruth suite: render and detect every camera's frame of a match
// in progress (the default match: two cameras, default realism), timed per
// camera cycle on one core.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "midsize/groundtruth/groundtruth.hpp"
#include "midsize/sim/match_loader.hpp"
#include "midsize/sim/testing/scripts.hpp"
#include "midsize/sim/simulation.hpp"
#include "suites.hpp"

namespace midsize::bench {
namespace {

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size())));
  return v[std::min(v.size() - 1, rank == 0 ? 0 : rank - 1)];
}

}  // namespace

nlohmann::json run_groundtruth_suite(const GroundTruthSuiteSettings& s) {
  const sim::LoadResult loaded = sim::load_match_file(s.match_file);
  if (!loaded) throw std::runtime_error(loaded.error().message());
  const sim::MatchModel& model = *loaded;
  Result<std::unique_ptr<groundtruth::System>> created = groundtruth::System::create(model);
  if (!created) throw std::runtime_error(created.error().message());
  std::unique_ptr<groundtruth::System>& system = *created;
  sim::Simulation sim(model);
  sim::ScriptedPlayers players(model, sim::ScriptKind::kChase);
  std::vector<double> pair_ms, render_ms, detect_ms;
  std::vector<cv::Mat> images(system->cameras().size());
  std::uint64_t frame = 0;
  using Clock = std::chrono::steady_clock;
  const auto cycles = static_cast<std::uint64_t>(s.sim_seconds / model.rates.control_cycle_s);
  std::size_t robots_seen = 0;
  for (std::uint64_t c = 0; c < cycles; ++c) {
    players.command_all(sim);
    sim.advance_cycle();
    if (sim.state().time_s + 1e-9 < system->capture_time(frame)) continue;
    // render and detect separately, then the whole capture as the server runs it
    double r = 0, d = 0;
    for (std::size_t k = 0; k < images.size(); ++k) {
      const auto t0 = Clock::now();
      system->render(static_cast<int>(k), sim.state(), frame, images[k]);
      const auto t1 = Clock::now();
      const groundtruth::CameraFrame f = system->detect(static_cast<int>(k), images[k]);
      const auto t2 = Clock::now();
      r += std::chrono::duration<double, std::milli>(t1 - t0).count();
      d += std::chrono::duration<double, std::milli>(t2 - t1).count();
      robots_seen += f.robots.size();
    }
    render_ms.push_back(r);
    detect_ms.push_back(d);
    const auto t0 = Clock::now();
    const groundtruth::Frame f = system->capture(sim.state(), frame);
    pair_ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
    ++frame;
  }
  nlohmann::json out;
  out["suite"] = "groundtruth";
  out["settings"] = {
      {"match_file", s.match_file},
      {"field", model.field.preset},
      {"cameras", system->cameras().size()},
      {"image", {model.groundtruth.image_width_px, model.groundtruth.image_height_px}},
      {"robots", model.robots.size()},
      {"noise_sigma", model.groundtruth.noise_sigma},
      {"illumination_variation", model.groundtruth.illumination_variation},
      {"exposure_s", model.groundtruth.exposure_s},
      {"scene", "chase script: every robot at full speed after the ball"},
      {"sim_seconds", s.sim_seconds},
      {"statistic", "median and p99 over the camera cycles, one core"}};
  out["gt_frame_pair_ms"] = quantile(pair_ms, 0.5);
  out["gt_frame_pair_p99_ms"] = quantile(pair_ms, 0.99);
  out["gt_render_ms"] = quantile(render_ms, 0.5);
  out["gt_detect_ms"] = quantile(detect_ms, 0.5);
  out["frames"] = pair_ms.size();
  out["robot_detections_per_frame"] =
      pair_ms.empty() ? 0.0
                      : static_cast<double>(robots_seen) / static_cast<double>(pair_ms.size());
  return out;
}

}  // namespace midsize::bench
