// The learn suite: what the action-model experiments hammer — restoring a
// world snapshot, gathering episodes, training a model tree — and how long
// a restored run stays equal to the uninterrupted one.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <vector>

#include "detail/physics_world.hpp"
#include "midsize/experiments/episodes.hpp"
#include "midsize/models/model_tree.hpp"
#include "midsize/sim/match_loader.hpp"
#include "midsize/sim/simulation.hpp"
#include "midsize/sim/testing/scripts.hpp"
#include "suites.hpp"

namespace midsize::bench {
namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// commands that depend on the world and the cycle only (no state of their
// own): every robot circles in its own cell of a grid over the field, so
// contacts are rare and a restored run can stay equal to the reference
void roam(sim::Simulation& sim, int cycle) {
  const sim::MatchModel& m = sim.model();
  const std::size_t n = m.robots.size();
  const std::size_t cols = std::max<std::size_t>(1, (n + 1) / 2);
  const double cw = m.field.length_m / static_cast<double>(cols), ch = m.field.width_m / 2;
  for (std::size_t i = 0; i < n; ++i) {
    const double cx = -m.field.half_length() + cw * (static_cast<double>(i % cols) + 0.5);
    const double cy = -m.field.half_width() + ch * (static_cast<double>(i / cols) + 0.5);
    const double a = 0.04 * cycle + static_cast<double>(i);
    const double tx = cx + 0.2 * cw * std::cos(a), ty = cy + 0.2 * ch * std::sin(a);
    const sim::RobotState& r = sim.state().robots[i];
    const double bearing = std::atan2(ty - r.pose.y, tx - r.pose.x);
    const double err = std::remainder(bearing - r.pose.theta, 6.283185307179586);
    sim::Command c;
    c.v_mps = std::clamp(std::hypot(tx - r.pose.x, ty - r.pose.y), 0.0, 1.2) * std::max(0.0, std::cos(err));
    c.omega_radps = 2.0 * err;
    sim.submit(sim::RobotId{static_cast<std::uint8_t>(i)}, c);
  }
}

}  // namespace

nlohmann::json run_learn_suite(const LearnSuiteSettings& s) {
  nlohmann::json out;
  out["suite"] = "learn";
  out["runs"] = s.runs;
  const sim::LoadResult loaded = sim::load_match_file(s.match_file);
  if (!loaded) throw std::runtime_error(loaded.error().message());
  out["match"] = s.match_file;
  out["robots"] = loaded->robots.size();
  // restore: a 5 v 5 world mid-play, restored again and again
  {
    sim::Simulation sim(*loaded);
    sim::ScriptedPlayers players(*loaded, sim::ScriptKind::kContested);
    for (int c = 0; c < 200; ++c) {
      players.command_all(sim);
      sim.advance_cycle();
    }
    const sim::SimulationSnapshot snap = sim.snapshot();
    std::vector<double> restore_us, snapshot_us;
    plan_runs(s.runs);
    for (int run = 0; run < s.runs; ++run) {
      const MeasuredRun measured;
      const int n = 2000;
      auto t0 = std::chrono::steady_clock::now();
      for (int k = 0; k < n; ++k) sim.restore(snap);
      restore_us.push_back(seconds_since(t0) / n * 1e6);
      t0 = std::chrono::steady_clock::now();
      for (int k = 0; k < n; ++k) (void)sim.snapshot();
      snapshot_us.push_back(seconds_since(t0) / n * 1e6);
    }
    // the floor of a restore that must not depend on the world's past: a fresh Box2D world
    std::vector<double> floor_us;
    plan_runs(s.runs);
    for (int run = 0; run < s.runs; ++run) {
      const MeasuredRun measured;
      const int n = 2000;
      const auto t0 = std::chrono::steady_clock::now();
      for (int k = 0; k < n; ++k) (void)sim::detail::build_physics_world(*loaded);
      floor_us.push_back(seconds_since(t0) / n * 1e6);
    }
    out["sim_restore_us"] = median(restore_us);
    out["sim_snapshot_us"] = median(snapshot_us);
    out["sim_fresh_world_us"] = median(floor_us);
    out["sim_restore_over_fresh_world"] = median(restore_us) / std::max(1e-9, median(floor_us));
  }
  // restore-then-run against the uninterrupted run: a snapshot every 3
  // cycles is restored into a fork that runs beside the reference with the
  // same stateless commands until their hashes differ (or 100 cycles pass)
  {
    const int horizon = 100;
    sim::Simulation reference(*loaded);
    struct Fork {
      std::unique_ptr<sim::Simulation> sim;
      int equal = 0;
    };
    std::vector<Fork> forks;
    std::vector<double> equal_cycles;
    int never_diverged = 0, taken = 0;
    for (int cycle = 0; taken < s.snapshots || !forks.empty(); ++cycle) {
      if (cycle % 3 == 0 && taken < s.snapshots) {
        Fork f{std::make_unique<sim::Simulation>(*loaded), 0};
        f.sim->restore(reference.snapshot());
        forks.push_back(std::move(f));
        ++taken;
      }
      roam(reference, cycle);
      reference.advance_cycle();
      for (Fork& f : forks) {
        roam(*f.sim, cycle);
        f.sim->advance_cycle();
        if (f.sim->hash() == reference.hash() && f.equal < horizon) {
          ++f.equal;
          if (f.equal < horizon) continue;
          ++never_diverged;
        }
        equal_cycles.push_back(f.equal);
        f.sim.reset();
      }
      std::erase_if(forks, [](const Fork& f) { return f.sim == nullptr; });
    }
    std::sort(equal_cycles.begin(), equal_cycles.end());
    out["uninterrupted_snapshots"] = s.snapshots;
    out["uninterrupted_equal_cycles_median"] = median(equal_cycles);
    out["uninterrupted_equal_cycles_p10"] = equal_cycles.empty() ? 0 : equal_cycles[equal_cycles.size() / 10];
    out["uninterrupted_equal_cycles_p90"] = equal_cycles.empty() ? 0 : equal_cycles[equal_cycles.size() * 9 / 10];
    out["uninterrupted_share_equal_for_100_cycles"] =
        static_cast<double>(never_diverged) / std::max(1, s.snapshots);
    out["uninterrupted_contact_steps"] = reference.state().counters.steps_with_contact;
  }
  // gathering 1000 goToPose episodes, and training on them
  {
    std::vector<double> gather_s, train_s;
    std::size_t examples = 0;
    plan_runs(s.runs);
    for (int run = 0; run < s.runs; ++run) {
      const MeasuredRun measured;
      experiments::GatherOptions o;
      o.episodes = 1000;
      o.jobs = s.jobs;
      o.seed = 1 + static_cast<std::uint64_t>(run);
      auto t0 = std::chrono::steady_clock::now();
      auto g = experiments::gather(o);
      gather_s.push_back(seconds_since(t0));
      if (!g) throw std::runtime_error(g.error().message());
      const models::Dataset d = experiments::examples(g->episodes, o.action, 20);
      examples = d.size();
      t0 = std::chrono::steady_clock::now();
      (void)models::ModelTree::train(d);
      train_s.push_back(seconds_since(t0));
    }
    out["jobs"] = s.jobs;
    out["gather_1000_gotopose_s"] = median(gather_s);
    out["train_model_tree_s"] = median(train_s);
    out["train_examples"] = examples;
  }
  return out;
}

}  // namespace midsize::bench
