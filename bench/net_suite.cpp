// The net suite: a real MatchServer (in this process) and one benchmark
// client process per robot on loopback.

#include <utility>  // before Boost 1.74 Asio, which uses std::exchange without it

#include <boost/asio.hpp>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "midsize/server/match_server.hpp"
#include "midsize/sim/match_loader.hpp"
#include "suites.hpp"

namespace midsize::bench {
namespace {

namespace ms = midsize::sim;

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(std::min<double>(v.size() - 1, std::ceil(q * v.size()) - 1))];
}

std::string client_binary() {
  return (std::filesystem::read_symlink("/proc/self/exe").parent_path() / "midsize-bench-client")
      .string();
}

struct NetRun {
  server::ServerStats stats;
  double sim_s = 0.0;
};

NetRun run_match(const ms::MatchModel& model, ms::MatchMode mode, double speed) {
  boost::asio::io_context io;
  server::ServerOptions opt;
  opt.port = 0;
  opt.mode = mode;
  opt.speed = speed;
  opt.team_tokens[0] = "bench-token-0";
  opt.team_tokens[1] = "bench-token-1";
  opt.max_connections = 64;
  server::MatchServer srv(io, model, opt);
  if (auto err = srv.listen()) throw std::runtime_error(*err);
  const std::string bin = client_binary();
  const std::string port = std::to_string(srv.port());
  std::vector<pid_t> clients;
  for (const ms::RobotDef& r : model.robots) {
    std::vector<std::string> args = {bin,
                                     "--port",
                                     port,
                                     "--team",
                                     model.teams[r.team.value].name,
                                     "--number",
                                     std::to_string(r.number),
                                     "--token",
                                     opt.team_tokens[r.team.value]};
    const pid_t pid = ::fork();
    if (pid == 0) {
      std::vector<char*> argv;
      for (auto& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      ::execv(argv[0], argv.data());
      std::_Exit(127);
    }
    clients.push_back(pid);
  }
  io.run();
  for (pid_t pid : clients) {
    int status = 0;
    ::waitpid(pid, &status, 0);
  }
  NetRun run;
  run.stats = srv.stats();
  run.sim_s = static_cast<double>(run.stats.cycles) * model.rates.control_cycle_s;
  return run;
}

}  // namespace

nlohmann::json run_net_suite(const NetSuiteSettings& s) {
  const ms::LoadResult loaded = ms::load_match_file(s.match_file);
  if (!loaded) throw std::runtime_error(loaded.error->message());
  ms::MatchModel model = *loaded.model;
  nlohmann::json out;
  out["suite"] = "net";
  out["settings"] = {{"match_file", s.match_file},
                     {"field", model.field.preset},
                     {"robots", model.robots.size()},
                     {"clients", "one process per robot, answering at once, loopback"},
                     {"control_cycle_s", model.rates.control_cycle_s},
                     {"perception", true},
                     {"radio", "on (the benchmark clients send no payload)"},
                     {"groundtruth", false},
                     {"recording", false},
                     {"sync_sim_seconds", s.sim_seconds},
                     {"realtime_cycles", s.realtime_cycles},
                     {"runs", s.runs},
                     {"statistic", "median over runs"}};
  std::vector<double> rtf, rtt;
  model.duration_s = s.sim_seconds;
  for (int k = 0; k < s.runs; ++k) {
    const NetRun r = run_match(model, ms::MatchMode::kSync, 1.0);
    rtf.push_back(r.sim_s / r.stats.running_wall_s);
    rtt.push_back(median(r.stats.percept_to_command_us));
  }
  out["sync_loopback_rtf"] = median(rtf);
  out["sync_cycles_per_s"] = median(rtf) / model.rates.control_cycle_s;
  out["percept_to_command_rtt_us"] = median(rtt);
  out["sync_rtf_runs"] = rtf;
  if (s.realtime_cycles > 0) {
    std::vector<double> p99, p50;
    model.duration_s = static_cast<double>(s.realtime_cycles + 1) * model.rates.control_cycle_s;
    for (int k = 0; k < s.realtime_runs; ++k) {
      const NetRun r = run_match(model, ms::MatchMode::kRealtime, 1.0);
      p99.push_back(percentile(r.stats.realtime_lateness_ms, 0.99));
      p50.push_back(percentile(r.stats.realtime_lateness_ms, 0.5));
    }
    out["realtime_jitter_p99_ms"] = median(p99);
    out["realtime_jitter_p50_ms"] = median(p50);
    out["realtime_runs"] = s.realtime_runs;
  }
  return out;
}

}  // namespace midsize::bench
