// midsize-sim: runs a match file in-process with scripted players on the
// match core (simulation, referee, inputs in robot-id order), and says what
// happened. The networked server and the bots come in their own programs.

#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <string>

#include "midsize/cli/cli.hpp"
#include "midsize/match/match_core.hpp"
#include "midsize/sim/match_loader.hpp"
#include "midsize/sim/testing/scripts.hpp"
#include "midsize/wire/convert.hpp"
#include "midsize/sim/simulation.hpp"

namespace ms = midsize::sim;

namespace {

/// A scripted start placement as an operator's input.
midsize::v1::InputRecord place_robot(const ms::MatchModel& model, ms::RobotId id, ms::Pose2 pose) {
  midsize::v1::InputRecord in;
  midsize::wire::to_input(model, id, in);
  in.mutable_place_robot()->set_x(pose.x);
  in.mutable_place_robot()->set_y(pose.y);
  in.mutable_place_robot()->set_theta(pose.theta);
  return in;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"midsize-sim: run a match in-process with scripted players"};
  midsize::cli::follow_convention(app, "midsize-sim");
  std::string match_path = std::string(ms::default_config_dir()) + "/matches/default.yaml";
  std::string script = "chase";
  double duration_s = 0.0;
  app.add_option("--config", match_path, "match file (YAML); default: matches/default.yaml of the config folder");
  app.add_option("--script", script, "players: chase, spread or contested");
  app.add_option("--duration", duration_s, "sim seconds to run (default: the match file's)");
  if (auto exit_code = midsize::cli::parse(app, argc, argv)) return *exit_code;

  ms::ScriptKind kind;
  if (!ms::parse_script_kind(script, kind)) {
    std::cerr << "midsize-sim: unknown --script '" << script << "' (chase, spread, contested)\n";
    return 2;
  }
  const ms::LoadResult loaded = ms::load_match_file(match_path);
  if (!loaded) {
    std::cerr << "midsize-sim: " << loaded.error().message() << "\n";
    return 2;
  }
  const ms::MatchModel& model = *loaded;
  if (duration_s <= 0.0) duration_s = model.duration_s;

  midsize::match::MatchCore core(model);
  core.start();
  const ms::Simulation& sim = core.simulation();
  ms::ScriptedPlayers players(model, kind);
  const ms::PlayerOutputs to_core{
      [&](ms::RobotId id, const ms::Command& c) { core.apply_command(id, c); },
      [&](ms::RobotId id, ms::Pose2 pose) { core.apply(place_robot(model, id, pose)); }};
  const auto cycles =
      static_cast<std::uint64_t>(std::llround(duration_s / model.rates.control_cycle_s));
  const ms::FieldDef& f = model.field;
  std::uint64_t ball_seen = 0, percepts = 0;
  std::map<std::string, int> decisions;  // referee commands given, by name

  const auto t0 = std::chrono::steady_clock::now();
  for (std::uint64_t c = 0; c < cycles; ++c) {
    players.command_all(sim, to_core);
    core.advance_cycle();
    for (const ms::RobotDef& r : model.robots) {
      ++percepts;
      ball_seen += sim.percept(r.id).ball_seen ? 1 : 0;
    }
    for (const midsize::referee::Event& e : core.take_referee_events()) {
      if (e.command != midsize::referee::Command::kNone && !e.proposal) {
        ++decisions[std::string(midsize::referee::command_name(e.command))];
      }
    }
    if (core.game_over()) break;
  }
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  const ms::WorldState& s = sim.state();
  std::printf("midsize-sim: %s on %s (%.1f m x %.1f m), %zu robots, script %s, seed %llu\n",
              model.name.c_str(), f.preset.c_str(), f.length_m, f.width_m, model.robots.size(),
              script.c_str(), static_cast<unsigned long long>(model.seed));
  std::printf("  simulated %.1f s in %llu steps of %.0f ms (%.3f s wall, %.0fx real time)\n",
              s.time_s, static_cast<unsigned long long>(s.step),
              model.rates.physics_step_s * 1000.0, wall_s, s.time_s / wall_s);
  const midsize::referee::State& rs = core.referee().state();
  std::printf("  score %s %d:%d %s (%s)\n", model.teams[0].name.c_str(), rs.score[0], rs.score[1],
              model.teams[1].name.c_str(),
              std::string(midsize::referee::phase_name(rs.phase)).c_str());
  std::string given;
  for (const auto& [name, count] : decisions) {
    given += (given.empty() ? "" : ", ") + name + " " + std::to_string(count);
  }
  std::printf("  referee: %s\n", given.c_str());
  std::printf(
      "  kicks %llu, ball touches %llu, steps with a contact %.1f%%, commands clamped %llu\n",
      static_cast<unsigned long long>(s.counters.kicks),
      static_cast<unsigned long long>(s.counters.ball_touches),
      100.0 * static_cast<double>(s.counters.steps_with_contact) / static_cast<double>(s.step),
      static_cast<unsigned long long>(s.counters.commands_clamped));
  std::printf("  ball in view in %.1f%% of percepts\n",
              100.0 * static_cast<double>(ball_seen) / static_cast<double>(percepts));
  for (std::uint8_t t = 0; t < 2; ++t) {
    const ms::RadioStats& r = sim.radio_stats(ms::TeamId{t});
    std::printf("  radio %s: %llu messages, %.0f B/s sent, %llu deliveries, %llu lost\n",
                model.teams[t].name.c_str(), static_cast<unsigned long long>(r.messages_sent),
                static_cast<double>(r.bytes_sent) / s.time_s,
                static_cast<unsigned long long>(r.deliveries),
                static_cast<unsigned long long>(r.lost_in_outage + r.lost_independent));
  }
  std::printf("  world hash %016llx\n", static_cast<unsigned long long>(sim.hash()));
  return 0;
}
