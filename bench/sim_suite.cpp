// The sim suite: in-process real-time factor of the full core and its
// overhead over bare Box2D, for a spread and a contested script.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "detail/perception.hpp"
#include "detail/random.hpp"
#include "midsize/sim/match_loader.hpp"
#include "midsize/sim/testing/physics_replay.hpp"
#include "midsize/sim/testing/scripts.hpp"
#include "midsize/sim/simulation.hpp"
#include "suites.hpp"

namespace midsize::bench {
namespace {

using Clock = std::chrono::steady_clock;
namespace ms = midsize::sim;

/// Keeps every step's body inputs, flat.
class InputRecorder : public ms::BodyInputSink {
 public:
  void on_step_inputs(std::uint64_t, const std::vector<ms::BodyInput>& in) override {
    per_step = in.size();
    data.insert(data.end(), in.begin(), in.end());
  }
  std::vector<ms::BodyInput> data;
  std::size_t per_step = 0;
};

struct RunResult {
  double wall_s = 0.0;
  double replay_wall_s = 0.0;
  bool replay_identical = false;
  double contact_share = 0.0;
  std::uint64_t steps = 0;
  double radio_bytes_per_s_per_team = 0.0;
};

std::uint64_t cycles_for(const ms::MatchModel& m, double sim_s) {
  return static_cast<std::uint64_t>(std::llround(sim_s / m.rates.control_cycle_s));
}

RunResult run_once(const ms::MatchModel& model, ms::ScriptKind kind, double sim_s) {
  RunResult r;
  const std::uint64_t cycles = cycles_for(model, sim_s);
  {
    // the timed run: everything a match does in-process
    ms::Simulation sim(model);
    ms::ScriptedPlayers players(model, kind);
    const auto t0 = Clock::now();
    for (std::uint64_t c = 0; c < cycles; ++c) {
      players.command_all(sim);
      sim.advance_cycle();
    }
    r.wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
    r.steps = sim.state().step;
    r.contact_share =
        static_cast<double>(sim.state().counters.steps_with_contact) / static_cast<double>(r.steps);
    const double bytes = static_cast<double>(sim.radio_stats(ms::TeamId{0}).bytes_sent +
                                             sim.radio_stats(ms::TeamId{1}).bytes_sent);
    r.radio_bytes_per_s_per_team = bytes / 2.0 / sim.state().time_s;
  }
  // the same run again, untimed, recording what reached Box2D
  InputRecorder rec;
  rec.data.reserve(static_cast<std::size_t>(r.steps) * (model.robots.size() + 1));
  ms::Simulation sim(model);
  ms::ScriptedPlayers players(model, kind);
  players.command_all(sim);  // may place robots before the first step
  const ms::WorldState start = sim.state();
  sim.set_body_input_sink(&rec);
  for (std::uint64_t c = 0; c < cycles; ++c) {
    if (c > 0) players.command_all(sim);
    sim.advance_cycle();
  }
  // the bare physics: the same world, the same inputs, nothing else
  ms::PhysicsReplay replay(model, start);
  const auto t0 = Clock::now();
  for (std::size_t k = 0; k + rec.per_step <= rec.data.size(); k += rec.per_step) {
    replay.step(rec.data.data() + k, rec.per_step);
  }
  r.replay_wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
  r.replay_identical = replay.matches(sim.state());
  return r;
}

/// Nanoseconds to make one robot's percept, on a mid-run world.
double perception_ns_per_robot(const ms::MatchModel& model) {
  ms::Simulation sim(model);
  ms::ScriptedPlayers players(model, ms::ScriptKind::kSpread);
  for (int c = 0; c < 400; ++c) {
    players.command_all(sim);
    sim.advance_cycle();
  }
  const ms::WorldState& world = sim.state();
  ms::detail::Snapshot snap;
  snap.time_s = world.time_s;
  snap.ball = world.ball.position;
  for (std::size_t i = 0; i < world.robots.size(); ++i) snap.robots[i] = world.robots[i].pose;
  ms::detail::Perception perception(model);
  std::vector<ms::detail::PerceptionNoise> noise;
  std::vector<ms::Percept> out(model.robots.size());
  for (std::size_t i = 0; i < model.robots.size(); ++i) noise.push_back(perception.make_noise());
  ms::detail::Rng rng(model.seed, ms::Stream::kBenchmark);
  std::vector<double> samples;
  constexpr int kRepeats = 2000;
  for (int s = 0; s < 7; ++s) {
    const auto t0 = Clock::now();
    for (int k = 0; k < kRepeats; ++k) {
      const double t = world.time_s + 0.05 * k;
      for (std::size_t i = 0; i < model.robots.size(); ++i) {
        perception.make(ms::RobotId{static_cast<std::uint8_t>(i)}, snap, world, t, rng, noise[i],
                        out[i]);
      }
    }
    const double ns = std::chrono::duration<double, std::nano>(Clock::now() - t0).count();
    samples.push_back(ns / kRepeats / static_cast<double>(model.robots.size()));
  }
  return median(samples);
}

nlohmann::json script_result(const ms::MatchModel& model, ms::ScriptKind kind,
                             const SimSuiteSettings& s) {
  std::vector<double> rtf, overhead, physics_us, full_us;
  double contact = 0.0, radio = 0.0;
  bool identical = true;
  plan_runs(s.runs);
  for (int k = 0; k < s.runs; ++k) {
    const MeasuredRun measured;
    const RunResult r = run_once(model, kind, s.sim_seconds);
    const double sim_s = static_cast<double>(r.steps) * model.rates.physics_step_s;
    rtf.push_back(sim_s / r.wall_s);
    overhead.push_back(r.wall_s / r.replay_wall_s);
    physics_us.push_back(1e6 * r.replay_wall_s / static_cast<double>(r.steps));
    full_us.push_back(1e6 * r.wall_s / static_cast<double>(r.steps));
    contact = r.contact_share;
    radio = r.radio_bytes_per_s_per_team;
    identical = identical && r.replay_identical;
  }
  return {{"sim_inprocess_rtf", median(rtf)},
          {"sim_overhead_vs_physics", median(overhead)},
          {"physics_us_per_step", median(physics_us)},
          {"full_us_per_step", median(full_us)},
          {"contact_step_share", contact},
          {"radio_bytes_per_s_per_team", radio},
          {"replay_identical", identical},
          {"rtf_runs", rtf},
          {"overhead_runs", overhead}};
}

}  // namespace

nlohmann::json run_sim_suite(const SimSuiteSettings& s) {
  const ms::LoadResult loaded = ms::load_match_file(s.match_file);
  if (!loaded) throw std::runtime_error(loaded.error().message());
  const ms::MatchModel& m = *loaded;
  nlohmann::json settings = {{"match_file", s.match_file},
                             {"field", m.field.preset},
                             {"field_size_m", {m.field.length_m, m.field.width_m}},
                             {"robots", m.robots.size()},
                             {"physics_step_s", m.rates.physics_step_s},
                             {"velocity_iterations", m.rates.velocity_iterations},
                             {"position_iterations", m.rates.position_iterations},
                             {"control_cycle_s", m.rates.control_cycle_s},
                             {"radio_hz_per_robot", 10},
                             {"perception", "all robots, every cycle"},
                             {"sim_seconds", s.sim_seconds},
                             {"runs", s.runs},
                             {"statistic", "median"}};
  nlohmann::json out;
  out["suite"] = "sim";
  out["settings"] = settings;
  const nlohmann::json spread = script_result(m, ms::ScriptKind::kSpread, s);
  const nlohmann::json contested = script_result(m, ms::ScriptKind::kContested, s);
  out["spread"] = spread;
  out["contested"] = contested;
  // the headline figures are the spread script's
  out["sim_inprocess_rtf"] = spread["sim_inprocess_rtf"];
  out["sim_overhead_vs_physics"] = spread["sim_overhead_vs_physics"];
  out["physics_us_per_step"] = spread["physics_us_per_step"];
  out["perception_ns_per_robot"] = perception_ns_per_robot(m);
  return out;
}

}  // namespace midsize::bench
