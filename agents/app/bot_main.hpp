#pragma once
// The command line both bot programs share: where the server is, which
// robot to claim, radio on or off, and a fixed goal for calibration runs.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "midsize/cli/cli.hpp"
#include "midsize/agents/action_models.hpp"
#include "midsize/agents/bot.hpp"

namespace midsize::agents::app {

/// Parses "a,b[,c]" into numbers; empty when it is not that.
inline std::vector<double> numbers(const std::string& text) {
  std::vector<double> v;
  std::stringstream in(text);
  std::string part;
  while (std::getline(in, part, ',')) {
    try {
      std::size_t used = 0;
      v.push_back(std::stod(part, &used));
      if (used != part.size()) return {};
    } catch (const std::exception&) {
      return {};
    }
  }
  return v;
}

/// `make_factory(goto_numbers)` gives the brain; it returns nothing when the
/// goal is malformed. `add_own_options` adds a program's own options (read
/// in make_factory, which runs after parsing).
inline int bot_main(
    int argc, char** argv, const std::string& program,
    const std::function<std::optional<Bot::BrainFactory>(const std::vector<double>&)>& make_factory,
    const std::string& goto_help, const std::function<void(CLI::App&)>& add_own_options = {}) {
  CLI::App app{program + ": a midsize bot that plays one robot of a match"};
  midsize::cli::follow_convention(app, program);
  midsize::cli::ServerAddress server;
  std::string go_to;
  RunOptions options;
  options.who.client_name = program;
  bool no_radio = false, no_telemetry = false;
  midsize::cli::add_server_option(app, server, "midsize-server's address");
  app.add_option("--team", options.who.team, "team name as in the match file")->required();
  app.add_option("--number", options.who.number, "player number")
      ->required()
      ->check(CLI::Range(1, 99));
  app.add_option("--token", options.who.token, "the team's token (midsize-server's ready line)");
  app.add_option("--robot-type", options.who.robot_type, "refuse to play any other robot type");
  app.add_flag("--no-radio", no_radio, "neither send nor hear the team radio");
  app.add_flag("--no-telemetry", no_telemetry, "attach no telemetry to commands");
  app.add_option("--radio-interval", options.bot.radio_interval_s, "seconds between radio messages")
      ->check(CLI::Range(0.0, 10.0))
      ->capture_default_str();
  app.add_option("--attempts", options.max_connect_attempts, "connection attempts before giving up")
      ->check(CLI::Range(1, 100))
      ->capture_default_str();
  double percept_timeout_s = 30.0;
  app.add_option("--percept-timeout", percept_timeout_s,
                 "seconds without a percept or a server heartbeat before the bot reconnects")
      ->check(CLI::Range(0.1, 3600.0))
      ->capture_default_str();
  app.add_option("--time-model", options.bot.time_model,
                 "the coordination's utility: learned (config/models/), analytic, distance-over-speed or distance")
      ->capture_default_str();
  app.add_option("--coordination", options.bot.coordination,
                 "who goes for the ball: common-ground, explicit, implicit-no-comm or implicit-shared-belief")
      ->capture_default_str();
  app.add_flag("--record-strategies", options.bot.record_strategies,
               "record in the telemetry what every coordination strategy and time model would do");
  std::string failure_tree;
  app.add_option("--failure-tree", failure_tree,
                 "a coordination-failure tree (JSON, e.g. results/ch7/fig_7_10_homogeneous.json): where it "
                 "predicts failure, the higher number of the two best goes");
  app.add_option("--goto", go_to, goto_help);
  if (add_own_options) add_own_options(app);
  if (auto exit_code = midsize::cli::parse(app, argc, argv)) return *exit_code;
  if (!failure_tree.empty()) {
    auto predictor = FailurePredictor::from_file(failure_tree);
    if (!predictor) {
      std::cerr << program << ": --failure-tree: " << predictor.error().message() << "\n";
      return 2;
    }
    options.bot.failure_prediction = std::make_shared<const FailurePredictor>(std::move(*predictor));
  }
  if (!strategy_named(options.bot.coordination)) {
    std::cerr << program
              << ": --coordination must be common-ground, explicit, implicit-no-comm or implicit-shared-belief, not '"
              << options.bot.coordination << "'\n";
    return 2;
  }
  const auto& models = time_model_names();
  if (std::find(models.begin(), models.end(), options.bot.time_model) == models.end()) {
    std::cerr << program << ": --time-model must be learned, analytic, distance-over-speed or distance, not '"
              << options.bot.time_model << "'\n";
    return 2;
  }
  options.percept_timeout = std::chrono::milliseconds(std::llround(percept_timeout_s * 1000.0));
  options.bot.radio = !no_radio;
  options.bot.telemetry = !no_telemetry;
  std::vector<double> goal;
  if (!go_to.empty() && (goal = numbers(go_to)).empty()) {
    std::cerr << program << ": --goto must be numbers separated by commas, not '" << go_to << "'\n";
    return 2;
  }
  const auto factory = make_factory(goal);
  if (!factory) {
    std::cerr << program << ": --goto: " << goto_help << ", not '" << go_to << "'\n";
    return 2;
  }
  options.report = [&program](const std::string& line) {
    std::fprintf(stderr, "%s: %s\n", program.c_str(), line.c_str());
  };
  client::AgentSession session(server.host, server.port);
  const RunResult r = run(session, *factory, options);
  std::fprintf(stderr,
               "%s: %s #%u: %s (reconnects %llu, radio accepted %llu garbage %llu stale %llu)\n",
               program.c_str(), options.who.team.c_str(), options.who.number, r.message.c_str(),
               static_cast<unsigned long long>(r.reconnects),
               static_cast<unsigned long long>(r.radio.accepted),
               static_cast<unsigned long long>(r.radio.garbage),
               static_cast<unsigned long long>(r.radio.stale));
  return r.exit_code;
}

}  // namespace midsize::agents::app
