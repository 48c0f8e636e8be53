// midsize-server: serves one match over TCP. When ready it prints one line
// naming the address it listens on and the tokens; tests wait for that line.

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <boost/asio.hpp>
#include <csignal>
#include <cstdio>
#include <iostream>

#include "midsize/cli/cli.hpp"
#include "midsize/server/match_server.hpp"
#include "midsize/sim/match_loader.hpp"

namespace ms = midsize::sim;

int main(int argc, char** argv) {
  CLI::App app{"midsize-server: a RoboCup mid-size match over TCP"};
  midsize::cli::follow_convention(app, "midsize-server");
  std::string config = ms::default_config_dir() + "/matches/default.yaml";
  midsize::server::ServerOptions opt;
  std::string mode;
  std::optional<std::uint64_t> seed;
  std::optional<double> duration;
  std::string log_level = "info";
  app.add_option("--config", config, "match file (YAML); default: the default match");
  app.add_option("--port", opt.port,
                 "TCP port; 0 picks a free one, and free RefBox and monitor ports unless they are named")
      ->capture_default_str();
  app.add_option("--bind", opt.bind_address, "address to listen on")->capture_default_str();
  app.add_option("--mode", mode, "sync or realtime (default: the match file's)")
      ->check(CLI::IsMember({"sync", "realtime"}));
  app.add_option("--speed", opt.speed, "realtime speed factor")->check(CLI::Range(0.1, 100.0));
  app.add_option("--seed", seed, "master seed (default: the match file's)");
  app.add_option("--duration", duration, "sim seconds the match lasts")->check(CLI::PositiveNumber);
  app.add_option("--join-timeout", opt.join_timeout_s,
                 "wall seconds to wait for every robot to be claimed (default: for ever)")
      ->check(CLI::PositiveNumber);
  app.add_option("--cycle-timeout", opt.cycle_timeout_s,
                 "sync: wall seconds to wait for a command (default: for ever)")
      ->check(CLI::PositiveNumber);
  app.add_option("--max-missed", opt.max_missed_cycles, "missed cycles before a robot is inactive")
      ->check(CLI::PositiveNumber);
  app.add_option("--max-connections", opt.max_connections,
                 "observer, control and referee sessions (agents have a slot per robot)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--max-pending", opt.max_pending, "connections that have not yet said Hello")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--hello-timeout", opt.hello_timeout_s,
                 "wall seconds a new connection has to send its Hello")
      ->check(CLI::Range(0.01, 3600.0))
      ->capture_default_str();
  app.add_option("--max-per-address", opt.max_connections_per_address,
                 "sessions of one remote address (not applied on loopback)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  double progress_every_s = 0.0;
  app.add_option("--progress", progress_every_s,
                 "print 'midsize-server progress: sim_s=T end_s=E' on stdout every this many wall "
                 "seconds (midsize-match reads it; default: never)")
      ->check(CLI::Range(0.1, 3600.0));
  app.add_option("--max-frames-per-cycle", opt.max_frames_per_cycle,
                 "frames a session may send in one cycle; extras are dropped with RATE_LIMITED")->check(CLI::PositiveNumber);
  app.add_option("--max-queue-bytes", opt.max_queue_bytes,
                 "outgoing bytes a session may have queued before it is dropped")
      ->check(CLI::Range(1024, 1 << 30));
  app.add_option("--token0", opt.team_tokens[0],
                 "team 0's token (default: match file, else generated)");
  app.add_option("--token1", opt.team_tokens[1], "team 1's token");
  app.add_option("--control-token", opt.control_token, "control role's token");
  app.add_option("--referee-token", opt.referee_token, "manual referee role's token");
  std::string referee_mode;
  app.add_option("--referee", referee_mode, "automatic referee: active, passive or off")
      ->check(CLI::IsMember({"active", "passive", "off"}));
  std::optional<double> half;
  app.add_option("--half", half, "sim seconds per half (default: the match file's)")
      ->check(CLI::PositiveNumber);
  std::optional<std::uint16_t> refbox0, refbox1;
  app.add_option("--refbox-port0", refbox0, "team 0's RefBox port on loopback; 0 picks a free one");
  app.add_option("--refbox-port1", refbox1, "team 1's RefBox port on loopback");
  bool no_record = false;
  app.add_flag("--no-record", no_record, "do not record the match");
  app.add_option("--record-dir", opt.record_dir, "folder for match logs")->capture_default_str();
  std::string on_record_error = "continue";
  app.add_option("--on-record-error", on_record_error,
                 "when the log cannot be written (disk full, I/O error): continue the match "
                 "unrecorded, or stop it; the server exits 1 either way")
      ->check(CLI::IsMember({"continue", "stop"}))
      ->capture_default_str();
  bool no_refbox = false;
  app.add_flag("--no-refbox", no_refbox, "open no RefBox ports");
  std::string groundtruth = "auto";
  app.add_option("--groundtruth", groundtruth,
                 "ground-truth cameras: auto (realtime matches and groundtruth.live), on, off")
      ->check(CLI::IsMember({"auto", "on", "off"}))
      ->capture_default_str();
  std::string ssl_vision = "127.0.0.1:10006";
  bool ssl_multicast = false, no_ssl = false;
  app.add_option("--ssl-vision", ssl_vision, "SSL-Vision datagrams to HOST:PORT (unicast)")
      ->capture_default_str();
  app.add_flag(
      "--ssl-vision-multicast", ssl_multicast,
      "SSL-Vision datagrams to 224.5.23.2 on the loopback interface (port of --ssl-vision)");
  app.add_flag("--no-ssl-vision", no_ssl, "send no SSL-Vision datagrams");
  bool ssl_sim_time = false;
  app.add_flag("--ssl-vision-sim-time", ssl_sim_time,
               "t_capture and t_sent in sim time (default: Unix time, as the SSL-Vision protocol "
               "defines them)");
  std::optional<std::uint16_t> http_port;
  bool no_http = false;
  app.add_option("--http-port", http_port,
                 "the web monitor's port (default 28780, busy: the match runs without it; 0 picks "
                 "a free one, as --port 0 does)");
  app.add_option("--http-bind", opt.http_bind_address,
                 "address the web monitor listens on (default: that of --bind)");
  app.add_flag("--no-http", no_http, "no web monitor");
  app.add_flag("--http-any-if-busy", opt.http_port_fallback,
               "when the monitor's port is busy, take a free one (and say which)");
  app.add_option("--wait-for-viewers", opt.wait_for_viewers,
                 "start the match (once every robot is claimed) when this many monitor pages "
                 "watch")
      ->check(CLI::Range(0, 32));
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error, off")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "off"}));
  if (auto exit_code = midsize::cli::parse(app, argc, argv)) return *exit_code;

  spdlog::set_default_logger(spdlog::stderr_color_mt("midsize-server"));
  spdlog::set_level(spdlog::level::from_str(log_level));

  ms::LoadResult loaded = ms::load_match_file(config);
  if (!loaded) {
    std::cerr << "midsize-server: " << loaded.error().message() << "\n";
    return 2;
  }
  ms::MatchModel model = std::move(*loaded);
  if (seed) model.seed = *seed;
  if (!referee_mode.empty()) {
    model.referee.mode = referee_mode == "active"    ? ms::RefereeMode::kActive
                         : referee_mode == "passive" ? ms::RefereeMode::kPassive
                                                     : ms::RefereeMode::kOff;
  }
  if (half) {
    model.referee.half_duration_s = *half;
    if (!duration) model.duration_s = 2.0 * *half + model.referee.half_time_break_s + 1.0;
  }
  if (duration) model.duration_s = *duration;
  opt.refbox = !no_refbox;
  opt.http = !no_http;
  if (http_port) {
    opt.http_port = *http_port;
    opt.http_port_required = *http_port != 0;
  } else if (opt.port == 0) {
    opt.http_port = 0;  // side by side with other servers: every port a free one
  }
  opt.groundtruth = groundtruth == "on"    ? midsize::server::ServerOptions::GroundTruth::kOn
                    : groundtruth == "off" ? midsize::server::ServerOptions::GroundTruth::kOff
                                           : midsize::server::ServerOptions::GroundTruth::kAuto;
  if (no_ssl) {
    opt.ssl_vision.reset();
  } else {
    std::string why;
    const auto target = midsize::cli::parse_server_address(ssl_vision, &why);
    if (!target) {
      std::cerr << "midsize-server: --ssl-vision " << why << "\n";
      return 2;
    }
    opt.ssl_vision->address = target->host;
    opt.ssl_vision->port = target->port;
    opt.ssl_vision->multicast = ssl_multicast;
    if (ssl_sim_time) opt.ssl_vision->clock = midsize::groundtruth::SslVisionTarget::Clock::kSim;
  }
  opt.record = !no_record;
  opt.on_record_error = on_record_error == "stop"
                            ? midsize::server::ServerOptions::OnRecordError::kStop
                            : midsize::server::ServerOptions::OnRecordError::kContinue;
  // a file size limit (ulimit -f) is a write error to report, not a signal to die of
  std::signal(SIGXFSZ, SIG_IGN);
  opt.refbox_ports[0] = refbox0;
  opt.refbox_ports[1] = refbox1;
  if (opt.port == 0) {
    // side by side with other servers: every port not named a free one
    if (!refbox0) opt.refbox_ports[0] = 0;
    if (!refbox1) opt.refbox_ports[1] = 0;
  }
  opt.mode = model.mode;
  if (mode == "sync") opt.mode = ms::MatchMode::kSync;
  if (mode == "realtime") opt.mode = ms::MatchMode::kRealtime;

  if (progress_every_s > 0) {
    opt.progress_every_s = progress_every_s;
    opt.progress = [](double sim_s, double end_s) {
      std::printf("midsize-server progress: sim_s=%.1f end_s=%.1f\n", sim_s, end_s);
      std::fflush(stdout);
    };
  }
  boost::asio::io_context io;
  midsize::server::MatchServer server(io, model, opt);
  if (auto err = server.listen()) {
    std::cerr << "midsize-server: " << *err << "\n";
    return 2;
  }
  boost::asio::signal_set signals(io, SIGINT, SIGTERM);
  signals.async_wait([&](const boost::system::error_code& ec, int) {
    if (!ec) server.stop();
  });
  const auto& o = server.options();
  std::printf(
      "midsize-server ready: listen=%s:%u mode=%s match=%s token0=%s token1=%s control_token=%s "
      "referee_token=%s refbox0=%u refbox1=%u log=%s groundtruth=%s http=%s\n",
      o.bind_address.c_str(), static_cast<unsigned>(server.port()),
      o.mode == ms::MatchMode::kSync ? "sync" : "realtime", model.name.c_str(),
      o.team_tokens[0].c_str(), o.team_tokens[1].c_str(), o.control_token.c_str(),
      o.referee_token.c_str(), static_cast<unsigned>(server.refbox_port(0)),
      static_cast<unsigned>(server.refbox_port(1)),
      server.record_path().empty() ? "-" : server.record_path().c_str(),
      server.groundtruth_live() ? "on" : "off",
      server.monitor_url().empty() ? "-" : server.monitor_url().c_str());
  std::fflush(stdout);
  io.run();
  std::printf("%s\n", server.summary().c_str());
  if (!server.record_path().empty())
    std::printf("midsize-server: log %s\n", server.record_path().c_str());
  if (const auto& error = server.stats().record_error) {
    std::fprintf(stderr, "midsize-server: the match log is incomplete: %s\n", error->c_str());
    return 1;
  }
  return 0;
}
