// midsize-match: plays a whole match — one midsize-server and one bot
// process per robot of the match file — and reports the result from the
// match log the server wrote. Exits 0 when every process ended well, 1 when
// one failed (naming it), 2 when the match file or the set-up is refused.

#include <CLI/CLI.hpp>
#include <algorithm>
#include <boost/process.hpp>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "midsize/agents/action_models.hpp"
#include "midsize/agents/match.hpp"
#include "midsize/agents/team.hpp"
#include "midsize/replay/eval.hpp"
#include "midsize/wire/log.hpp"
#include "midsize/sim/match_loader.hpp"

namespace bp = boost::process;
namespace fs = std::filesystem;
namespace ag = midsize::agents;

namespace {

/// The value of `key=` in a line of `key=value` words.
std::string field(const std::string& line, const std::string& key) {
  const auto at = line.find(" " + key);
  if (at == std::string::npos) return "";
  const auto from = at + 1 + key.size();
  return line.substr(from, line.find(' ', from) - from);
}

std::string tail(const fs::path& file, std::size_t lines) {
  std::ifstream in(file);
  std::vector<std::string> all;
  for (std::string l; std::getline(in, l);) all.push_back(l);
  std::string out;
  for (std::size_t i = all.size() > lines ? all.size() - lines : 0; i < all.size(); ++i)
    out += "    " + all[i] + "\n";
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"midsize-match: a match of midsize-server and one bot process per robot"};
  std::string config = midsize::sim::default_config_dir() + "/matches/mixed-vs-agilo.yaml";
  std::string record_dir = "matches", bin_dir;
  std::optional<double> half;
  std::optional<std::uint64_t> seed;
  bool no_radio = false, eval = false;
  double join_timeout_s = 20;
  app.add_option("--config", config, "match file (YAML)")->capture_default_str();
  app.add_option("--record-dir", record_dir, "folder for the match log")->capture_default_str();
  app.add_option("--half", half, "sim seconds per half (default: the match file's)")
      ->check(CLI::PositiveNumber);
  app.add_option("--seed", seed, "master seed (default: the match file's)");
  app.add_flag("--no-radio", no_radio, "bots neither send nor hear the team radio");
  std::string time_model = "learned", coordination = "common-ground";
  app.add_option("--coordination", coordination,
                 "who goes for the ball: common-ground, explicit, implicit-no-comm or implicit-shared-belief")
      ->capture_default_str();
  app.add_option("--time-model", time_model,
                 "the bots' coordination utility: learned, analytic, distance-over-speed or distance")
      ->capture_default_str();
  bool record_strategies = false;
  app.add_flag("--record-strategies", record_strategies,
               "every bot records, each cycle, whom each strategy with each time model would send "
               "(Telemetry.would_go; costs the bots' CPU)");
  app.add_flag("--eval", eval, "print the midsize-replay eval report of the match");
  app.add_option("--join-timeout", join_timeout_s,
                 "wall seconds the server waits for every bot to join")
      ->check(CLI::Range(0.1, 600.0))
      ->capture_default_str();
  app.add_option("--bin-dir", bin_dir,
                 "folder of midsize-server and the bots (default: this program's)");
  CLI11_PARSE(app, argc, argv);
  const auto& models = ag::time_model_names();
  if (std::find(models.begin(), models.end(), time_model) == models.end()) {
    std::cerr << "midsize-match: --time-model must be learned, analytic, distance-over-speed or distance, not '"
              << time_model << "'\n";
    return 2;
  }
  if (!ag::strategy_named(coordination)) {
    std::cerr << "midsize-match: --coordination must be common-ground, explicit, implicit-no-comm or "
                 "implicit-shared-belief, not '"
              << coordination << "'\n";
    return 2;
  }

  // the whole match file is checked before anything starts
  const midsize::sim::LoadResult loaded = midsize::sim::load_match_file(config);
  if (!loaded) {
    std::cerr << "midsize-match: " << loaded.error().message() << "\n";
    return 2;
  }
  const midsize::sim::MatchModel& model = *loaded;
  const std::vector<ag::BotKind> kinds = ag::bots_of(model);
  if (bin_dir.empty()) bin_dir = fs::canonical("/proc/self/exe").parent_path().string();
  for (const char* exe : {"midsize-server", "midsize-agilo", "midsize-sparrow"}) {
    if (!fs::exists(fs::path(bin_dir) / exe)) {
      std::cerr << "midsize-match: " << exe << " not found in " << bin_dir << "\n";
      return 2;
    }
  }
  std::error_code ec;
  fs::create_directories(record_dir, ec);
  const fs::path logs = fs::path(record_dir) / "processes";
  fs::create_directories(logs, ec);
  if (ec) {
    std::cerr << "midsize-match: cannot create " << logs << ": " << ec.message() << "\n";
    return 2;
  }

  std::vector<std::string> server_args = {"--config",
                                          config,
                                          "--port",
                                          "0",
                                          "--refbox-port0",
                                          "0",
                                          "--refbox-port1",
                                          "0",
                                          "--record-dir",
                                          record_dir,
                                          "--no-ssl-vision",
                                          "--join-timeout",
                                          std::to_string(join_timeout_s)};
  if (half) server_args.insert(server_args.end(), {"--half", std::to_string(*half)});
  if (seed) server_args.insert(server_args.end(), {"--seed", std::to_string(*seed)});
  const auto t0 = std::chrono::steady_clock::now();
  bp::ipstream server_out;
  bp::child server((fs::path(bin_dir) / "midsize-server").string(), bp::args(server_args),
                   bp::std_out > server_out, bp::std_err > (logs / "server.log").string());
  std::string ready;
  for (std::string line; std::getline(server_out, line);) {
    if (line.rfind("midsize-server ready:", 0) == 0) {
      ready = line;
      break;
    }
  }
  if (ready.empty()) {
    server.wait();
    std::cerr << "midsize-match: midsize-server did not start (exit " << server.exit_code()
              << "):\n"
              << tail(logs / "server.log", 10);
    return 1;
  }
  const std::string listen = field(ready, "listen=");
  const std::string port = listen.substr(listen.rfind(':') + 1);
  const std::string tokens[2] = {field(ready, "token0="), field(ready, "token1=")};

  struct BotProcess {
    std::string name;
    fs::path log;
    bp::child child;
  };
  std::vector<BotProcess> bots;
  for (const midsize::sim::RobotDef& r : model.robots) {
    const int t = r.team.value;
    const std::string program = ag::bot_program(kinds[r.id.value]);
    const std::string name = program + " " + model.teams[t].name + " #" + std::to_string(r.number);
    std::vector<std::string> args = {
        "--server", "127.0.0.1:" + port,      "--team",  model.teams[t].name,
        "--number", std::to_string(r.number), "--token", tokens[t]};
    if (no_radio) args.push_back("--no-radio");
    args.insert(args.end(), {"--time-model", time_model, "--coordination", coordination});
    if (record_strategies) args.push_back("--record-strategies");
    const fs::path log =
        logs / ("team" + std::to_string(t) + "_" + std::to_string(r.number) + ".log");
    bots.push_back({name, log,
                    bp::child((fs::path(bin_dir) / program).string(), bp::args(args),
                              bp::std_out > bp::null, bp::std_err > log.string())});
  }

  // the server ends the match; its last lines are the summary and the log's final name
  std::string log_path = field(ready, "log=");
  for (std::string line; std::getline(server_out, line);) {
    if (line.rfind("midsize-server: log ", 0) == 0) log_path = line.substr(20);
  }
  server.wait();
  int failures = 0;
  if (server.exit_code() != 0) {
    ++failures;
    std::cerr << "midsize-match: midsize-server failed (exit " << server.exit_code() << "):\n"
              << tail(logs / "server.log", 10);
  }
  for (BotProcess& b : bots) {
    // (polled: boost::process 1.74's wait_for waits out its whole timeout)
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(15);
    while (b.child.running() && std::chrono::steady_clock::now() < deadline)
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    if (b.child.running()) {
      b.child.terminate();
      ++failures;
      std::cerr << "midsize-match: " << b.name << " did not end with the match\n";
      continue;
    }
    b.child.wait();
    if (b.child.exit_code() != 0) {
      ++failures;
      std::cerr << "midsize-match: " << b.name << " failed (exit " << b.child.exit_code() << "):\n"
                << tail(b.log, 5);
    }
  }
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  // the result as the log has it
  auto reader = midsize::wire::LogReader::open(log_path);
  if (!reader) {
    std::cerr << "midsize-match: cannot read the match log: " << reader.error().message() << "\n";
    return 1;
  }
  const midsize::replay::MatchEvaluation e = midsize::replay::evaluate(*reader);
  if (!e.summary.ended) {  // the server said why on its stderr (server.log)
    ++failures;
    std::fprintf(stderr, "midsize-match: the match log %s is incomplete: it ends at %.2f s without "
                 "an end record\n", log_path.c_str(), e.summary.duration_s);
  }
  std::printf("midsize-match: %s, %zu robots (%zu processes), %.1f s sim in %.1f s\n",
              e.summary.match_name.c_str(), model.robots.size(), bots.size() + 1,
              e.summary.duration_s, wall_s);
  std::printf("score: %s %d : %d %s\n", e.summary.teams[0].c_str(), e.summary.score[0],
              e.summary.score[1], e.summary.teams[1].c_str());
  for (const auto& ev : e.events) {
    if (ev.referee_command == "GOAL")
      std::printf("  goal at %.1f s: %s\n", ev.sim_time_s, ev.text.c_str());
  }
  for (int t = 0; t < 2; ++t) {
    const auto& team = e.teams[t];
    std::printf(
        "%s: one interceptor in %.1f %% of %llu free-ball cycles, agreement %.1f %%, radio %.0f "
        "B/s\n",
        team.name.c_str(), 100.0 * team.single_interceptor_rate,
        static_cast<unsigned long long>(team.free_ball_cycles), 100.0 * team.agreement_rate,
        team.radio_bytes_per_s);
  }
  std::printf("log: %s\n", log_path.c_str());
  if (eval) std::printf("%s", midsize::replay::to_text(e).c_str());
  if (failures)
    std::fprintf(stderr, "midsize-match: %d process(es) failed; their logs are in %s\n", failures,
                 logs.c_str());
  return failures ? 1 : 0;
}
