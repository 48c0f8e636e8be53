// midsize-bench: performance suites. Figures are medians over repeated runs,
// never assertions: the machines are shared and noisy.

#include <spdlog/spdlog.h>

#include <filesystem>
#include <optional>
#include <iostream>

#include "midsize/cli/cli.hpp"
#include "midsize/cli/progress.hpp"
#include "midsize/sim/match_loader.hpp"
#include "suites.hpp"

namespace {
std::optional<midsize::cli::Progress> g_progress;  // the runs of the suite being measured
}  // namespace

void midsize::bench::plan_runs(int runs) {
  if (g_progress && runs > 0) g_progress->add_to_total(static_cast<std::uint64_t>(runs));
}
void midsize::bench::run_measured() {
  if (g_progress) g_progress->advance();
}

int main(int argc, char** argv) {
  CLI::App app{"midsize-bench: measure midsize"};
  midsize::cli::follow_convention(app, "midsize-bench");
  std::string suite = "sim";
  bool json = false;
  midsize::bench::SimSuiteSettings sim;
  sim.match_file = midsize::sim::default_config_dir() + "/matches/msl-5v5.yaml";
  midsize::bench::NetSuiteSettings net;
  net.match_file = sim.match_file;
  app.add_option("--suite", suite, "suite to run: sim, net, web, replay, groundtruth, bots, learn or planning")
      ->check(CLI::IsMember({"sim", "net", "web", "replay", "groundtruth", "bots", "learn", "planning"}));
  app.add_option("--realtime-cycles", net.realtime_cycles, "net: cycles per realtime run (0: skip)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--realtime-runs", net.realtime_runs, "net: realtime runs")
      ->check(CLI::Range(1, 100));
  app.add_flag("--json", json, "print the result as one JSON object (default: indented JSON)");
  app.add_option("--config", sim.match_file, "sim, net, web, replay: match file (default: matches/msl-5v5.yaml of the config folder)");
  app.add_option("--sim-seconds", sim.sim_seconds, "sim: simulated seconds per run")
      ->check(CLI::PositiveNumber);
  app.add_option("--runs", sim.runs, "sim: runs per script (median reported)")
      ->check(CLI::Range(1, 100));
  bool quiet = false;
  midsize::cli::add_quiet_flag(app, quiet);
  if (auto exit_code = midsize::cli::parse(app, argc, argv)) return *exit_code;
  g_progress.emplace("midsize-bench: " + suite, 0, "runs", quiet);
  spdlog::set_level(spdlog::level::warn);  // the server's per-event log is not the output

  net.match_file = sim.match_file;
  net.sim_seconds = sim.sim_seconds;
  net.runs = sim.runs;
  nlohmann::json out;
  try {
    midsize::bench::GroundTruthSuiteSettings gt;
    gt.match_file = midsize::sim::default_config_dir() + "/matches/default.yaml";
    midsize::bench::BotsSuiteSettings bots;
    bots.match_file = midsize::sim::default_config_dir() + "/matches/mixed-vs-agilo.yaml";
    bots.bin_dir = std::filesystem::canonical("/proc/self/exe").parent_path().string();
    if (suite == "bots" && sim.runs != 5) bots.runs = sim.runs;
    midsize::bench::LearnSuiteSettings learn;
    learn.match_file = midsize::sim::default_config_dir() + "/matches/msl-5v5.yaml";
    if (suite == "learn" && sim.runs != 5) learn.runs = sim.runs;
    midsize::bench::PlanningSuiteSettings planning;
    if (suite == "planning" && sim.runs != 5) planning.runs = sim.runs;
    out = suite == "planning"      ? midsize::bench::run_planning_suite(planning)
          : suite == "learn"       ? midsize::bench::run_learn_suite(learn)
          : suite == "bots"        ? midsize::bench::run_bots_suite(bots)
          : suite == "net"         ? midsize::bench::run_net_suite(net)
          : suite == "web"         ? midsize::bench::run_web_suite(net)
          : suite == "replay"      ? midsize::bench::run_replay_suite(net)
          : suite == "groundtruth" ? midsize::bench::run_groundtruth_suite(gt)
                                   : midsize::bench::run_sim_suite(sim);
  } catch (const std::exception& e) {
    std::cerr << "midsize-bench: " << e.what() << "\n";
    return 2;
  }
  g_progress.reset();  // its last line, before the result
  std::cout << (json ? out.dump() : out.dump(2)) << std::endl;
  return 0;
}
