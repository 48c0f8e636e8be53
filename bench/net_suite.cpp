// The net suite: a real MatchServer (in this process) and one benchmark
// client process per robot on loopback.

#include <utility>  // before Boost 1.74 Asio, which uses std::exchange without it

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <signal.h>
#include <sys/epoll.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "midsize/replay/eval.hpp"
#include "midsize/server/match_server.hpp"
#include "midsize/sim/match_loader.hpp"
#include "suites.hpp"

namespace midsize::bench {
namespace {

namespace ms = midsize::sim;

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
  std::string log_path;  // when recorded
};

/// Sends a RefBox world state to a team's port every 100 ms (wall) until
/// `stop`: the traffic a team base station makes.
void refbox_talker(std::uint16_t port, std::string team, const std::atomic<bool>& stop) {
  const int s = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = htons(port);
  if (s < 0 || ::connect(s, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    if (s >= 0) ::close(s);
    return;
  }
  const nlohmann::json w = {{"type", "worldstate"},
                            {"teamName", team},
                            {"intention", "attack"},
                            {"ageMs", 20},
                            {"robots",
                             {{{"id", 1},
                               {"pose", {-3.0, 0.0, 0.0}},
                               {"targetPose", {-2.0, 0.0, 0.0}},
                               {"velocity", {0.0, 0.0, 0.0}},
                               {"intention", "approach ball"},
                               {"batteryLevel", 90},
                               {"ballEngaged", 0}}}},
                            {"balls", {{{"position", {0.0, 0.0, 0.0}}, {"confidence", 0.9}}}},
                            {"obstacles", nlohmann::json::array()}};
  const std::string message = w.dump() + std::string(1, '\0');
  while (!stop) {
    if (::send(s, message.data(), message.size(), MSG_NOSIGNAL) < 0) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  ::close(s);
}

/// What a benchmark match runs besides the server and its plain clients.
struct MatchExtras {
  std::string record_dir;    // non-empty: record the match there
  bool telemetry = false;    // clients report telemetry and send shared beliefs
  bool refbox = false;       // both RefBox ports open, a base station on each
  bool groundtruth = false;  // the ground-truth cameras run and record their detections
  int viewers = 0;           // > 0: the web monitor, with this many WebSocket viewers from the start
  std::vector<double>* frame_latency_ms = nullptr;  // where the viewers put each frame's latency
};

/// A monitor viewer as a tool would be: reads every message, acknowledges
/// every frame at once, notes how long each frame took to arrive.
void monitor_viewer(std::uint16_t port, std::vector<double>& latency_ms, std::mutex& lock) {
  namespace beast = boost::beast;
  boost::asio::io_context io;
  beast::websocket::stream<boost::asio::ip::tcp::socket> ws(io);
  beast::error_code ec;
  ws.next_layer().connect({boost::asio::ip::address_v4::loopback(), port}, ec);
  if (!ec) ws.handshake("127.0.0.1:" + std::to_string(port), "/ws", ec);
  if (ec) return;
  beast::flat_buffer buffer;
  std::vector<double> mine;
  while (!ec) {
    ws.read(buffer, ec);
    if (ec) break;
    const double now_ms = std::chrono::duration<double, std::milli>(
                              std::chrono::system_clock::now().time_since_epoch())
                              .count();
    // a frame begins {"type":"frame","seq":N,"unix_ms":T,… (net/monitor.hpp): read
    // what the ack and the latency need, as a tool would, not the whole frame
    const std::string text = beast::buffers_to_string(buffer.data());
    buffer.consume(buffer.size());
    static const std::string kFrame = "{\"type\":\"frame\",\"seq\":";
    if (text.rfind(kFrame, 0) != 0) continue;
    const std::size_t comma = text.find(',', kFrame.size());
    const std::string seq = text.substr(kFrame.size(), comma - kFrame.size());
    const std::size_t stamp = text.find("\"unix_ms\":", comma) + 10;
    mine.push_back(now_ms - std::strtod(text.c_str() + stamp, nullptr));
    ws.text(true);
    ws.write(boost::asio::buffer("{\"ack\":" + seq + "}"), ec);
  }
  std::lock_guard guard(lock);
  latency_ms.insert(latency_ms.end(), mine.begin(), mine.end());
}

/// One match with a benchmark client per robot.
NetRun run_match(const ms::MatchModel& model, ms::MatchMode mode, double speed,
                 const MatchExtras& extras = {}) {
  const std::string& record_dir = extras.record_dir;
  boost::asio::io_context io;
  server::ServerOptions opt;
  opt.port = 0;
  opt.mode = mode;
  opt.speed = speed;
  opt.team_tokens[0] = "bench-token-0";
  opt.team_tokens[1] = "bench-token-1";
  opt.refbox = extras.refbox;  // team base stations only where the run asks for them
  opt.groundtruth = extras.groundtruth ? server::ServerOptions::GroundTruth::kOn
                                       : server::ServerOptions::GroundTruth::kOff;
  opt.ssl_vision.reset();
  opt.refbox_ports[0] = 0;
  opt.refbox_ports[1] = 0;
  opt.record = !record_dir.empty();  // the net suite's setting: off (the replay suite measures it)
  opt.record_dir = record_dir;
  opt.max_connections = 64;
  opt.http = extras.viewers > 0;  // the web monitor only where the run asks for it
  opt.http_port = 0;
  opt.wait_for_viewers = extras.viewers;  // every viewer watches from the first cycle
  server::MatchServer srv(io, model, opt);
  if (auto err = srv.listen()) throw std::runtime_error(*err);
  std::vector<double> latencies;
  std::mutex latencies_lock;
  std::vector<std::thread> viewers;
  if (extras.viewers > 0) {
    const std::string url = srv.monitor_url();
    const auto http_port = static_cast<std::uint16_t>(std::stoi(url.substr(url.rfind(':') + 1)));
    for (int v = 0; v < extras.viewers; ++v) {
      viewers.emplace_back(monitor_viewer, http_port, std::ref(latencies), std::ref(latencies_lock));
    }
  }
  const std::string bin = client_binary();
  const std::string server = "127.0.0.1:" + std::to_string(srv.port());
  std::vector<pid_t> clients;
  for (const ms::RobotDef& r : model.robots) {
    std::vector<std::string> args = {bin,
                                     "--server",
                                     server,
                                     "--team",
                                     model.teams[r.team.value].name,
                                     "--number",
                                     std::to_string(r.number),
                                     "--token",
                                     opt.team_tokens[r.team.value]};
    if (extras.telemetry) args.push_back("--telemetry");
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
  std::atomic<bool> stop_talking{false};
  std::vector<std::thread> talkers;
  if (extras.refbox) {
    for (int t = 0; t < 2; ++t) {
      talkers.emplace_back(refbox_talker, srv.refbox_port(t), model.teams[t].name,
                           std::cref(stop_talking));
    }
  }
  io.run();
  for (std::thread& v : viewers) v.join();  // the monitor closed their streams at the end
  if (extras.frame_latency_ms) {
    extras.frame_latency_ms->insert(extras.frame_latency_ms->end(), latencies.begin(), latencies.end());
  }
  stop_talking = true;
  for (std::thread& t : talkers) t.join();
  for (pid_t pid : clients) {
    int status = 0;
    ::waitpid(pid, &status, 0);
  }
  NetRun run;
  run.stats = srv.stats();
  run.sim_s = static_cast<double>(run.stats.cycles) * model.rates.control_cycle_s;
  run.log_path = srv.record_path();
  return run;
}

/// The floor under any lockstep server on this machine: one process writes a
/// percept-sized message to each of `clients` forked processes over loopback
/// TCP and waits for every command-sized answer, with nothing else to do.
/// Returns cycles per second.
double lockstep_floor(int clients, int cycles, std::size_t percept_bytes,
                      std::size_t command_bytes) {
  const int listener = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t len = sizeof addr;
  if (listener < 0 || ::bind(listener, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 ||
      ::listen(listener, clients) != 0 ||
      ::getsockname(listener, reinterpret_cast<sockaddr*>(&addr), &len) != 0) {
    throw std::runtime_error("lockstep floor: cannot listen on loopback");
  }
  const int one = 1;
  std::vector<pid_t> children;
  for (int k = 0; k < clients; ++k) {
    const pid_t pid = ::fork();
    if (pid == 0) {
      const int s = ::socket(AF_INET, SOCK_STREAM, 0);
      if (::connect(s, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) std::_Exit(1);
      ::setsockopt(s, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
      std::vector<char> in(percept_bytes), out(command_bytes, 'c');
      while (::recv(s, in.data(), in.size(), MSG_WAITALL) == static_cast<ssize_t>(in.size())) {
        if (::send(s, out.data(), out.size(), 0) != static_cast<ssize_t>(out.size())) break;
      }
      std::_Exit(0);
    }
    children.push_back(pid);
  }
  std::vector<int> peers;
  const int ep = ::epoll_create1(0);
  for (int k = 0; k < clients; ++k) {
    const int c = ::accept(listener, nullptr, nullptr);
    ::setsockopt(c, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    epoll_event ev{};
    ev.events = EPOLLIN;
    ev.data.fd = c;
    ::epoll_ctl(ep, EPOLL_CTL_ADD, c, &ev);
    peers.push_back(c);
  }
  const std::vector<char> percept(percept_bytes, 'p');
  std::vector<char> buf(64 * 1024);
  const auto t0 = std::chrono::steady_clock::now();
  for (int cycle = 0; cycle < cycles; ++cycle) {
    for (int c : peers) {
      if (::send(c, percept.data(), percept.size(), 0) < 0) throw std::runtime_error("floor send");
    }
    std::size_t answered = 0;
    while (answered < peers.size() * command_bytes) {
      epoll_event ready[64];
      const int n = ::epoll_wait(ep, ready, 64, -1);
      for (int i = 0; i < n; ++i) {
        const ssize_t got = ::recv(ready[i].data.fd, buf.data(), buf.size(), 0);
        if (got <= 0) throw std::runtime_error("lockstep floor: a client went away");
        answered += static_cast<std::size_t>(got);
      }
    }
  }
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  for (int c : peers) ::close(c);
  ::close(ep);
  ::close(listener);
  for (pid_t pid : children) ::waitpid(pid, nullptr, 0);
  return cycles / wall_s;
}

/// The floor under realtime jitter on this machine: one thread that does
/// nothing but sleep until `lead` before each deadline and spin to it, the way
/// the server waits for a cycle. Returns |woken - deadline| per cycle, ms.
std::vector<double> deadline_floor(int cycles, double period_s, double lead_s) {
  using Clock = std::chrono::steady_clock;
  const auto period =
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(period_s));
  const auto lead =
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(lead_s));
  std::vector<double> late_ms;
  const Clock::time_point t0 = Clock::now();
  for (int k = 1; k <= cycles; ++k) {
    const Clock::time_point due = t0 + k * period;
    std::this_thread::sleep_until(due - lead);
    while (Clock::now() < due) {
    }
    late_ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - due).count());
  }
  return late_ms;
}

}  // namespace

nlohmann::json run_replay_suite(const NetSuiteSettings& s) {
  const ms::LoadResult loaded = ms::load_match_file(s.match_file);
  if (!loaded) throw std::runtime_error(loaded.error().message());
  ms::MatchModel model = *loaded;
  model.duration_s = s.sim_seconds;
  model.referee.half_duration_s = s.sim_seconds;
  const std::string dir = (std::filesystem::temp_directory_path() /
                           ("midsize_bench_logs_" + std::to_string(::getpid())))
                              .string();
  nlohmann::json out;
  out["suite"] = "replay";
  out["settings"] = {{"match_file", s.match_file},
                     {"field", model.field.preset},
                     {"robots", model.robots.size()},
                     {"clients", "one process per robot, answering at once, loopback"},
                     {"mode", "sync"},
                     {"sim_seconds", s.sim_seconds},
                     {"runs", s.runs},
                     {"records", "world, percepts, inputs, events, radio, index"},
                     {"statistic", "median over runs; off and on alternate, overhead per pair"}};
  std::vector<double> off, on, mb_per_min, loss;
  plan_runs(s.runs);
  for (int k = 0; k < s.runs; ++k) {
    const MeasuredRun measured;
    const NetRun a = run_match(model, ms::MatchMode::kSync, 1.0);
    off.push_back(a.sim_s / a.stats.running_wall_s);
    const NetRun b = run_match(model, ms::MatchMode::kSync, 1.0, {.record_dir = dir});
    on.push_back(b.sim_s / b.stats.running_wall_s);
    // each pair runs back to back, so a machine that drifts moves both alike
    loss.push_back(100.0 * (1.0 - on.back() / off.back()));
    const double bytes = static_cast<double>(std::filesystem::file_size(b.log_path));
    mb_per_min.push_back(bytes / 1e6 / (b.sim_s / 60.0));
    std::filesystem::remove(b.log_path);
  }
  // eval: a 10-minute match with every record kind the server writes today
  ms::MatchModel ten = model;
  ten.duration_s = 600.0;
  ten.referee.half_duration_s = 600.0;
  const NetRun full =
      run_match(ten, ms::MatchMode::kSync, 1.0,
                {.record_dir = dir, .telemetry = true, .refbox = true, .groundtruth = true});
  std::vector<double> eval_s;
  replay::MatchEvaluation evaluation;
  plan_runs(s.runs);
  for (int k = 0; k < s.runs; ++k) {
    const MeasuredRun measured;
    const auto t0 = std::chrono::steady_clock::now();
    auto log = wire::LogReader::open(full.log_path);
    if (!log) throw std::runtime_error(log.error().message());
    evaluation = replay::evaluate(*log);
    eval_s.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  const double ten_mb = static_cast<double>(std::filesystem::file_size(full.log_path)) / 1e6;
  std::filesystem::remove_all(dir);
  out["eval_10min_match_s"] = median(eval_s);
  out["eval_runs_s"] = eval_s;
  out["eval_log"] = {{"sim_seconds", evaluation.summary.duration_s},
                     {"mb", ten_mb},
                     {"mb_per_sim_minute", ten_mb / (evaluation.summary.duration_s / 60.0)},
                     {"records", evaluation.summary.read.records},
                     {"record_kinds", evaluation.summary.records},
                     {"groundtruth_frames", evaluation.detection_frames},
                     {"cyan_single_interceptor_rate", evaluation.teams[0].single_interceptor_rate}};
  out["sync_rtf_record_off"] = median(off);
  out["sync_rtf_record_on"] = median(on);
  out["record_overhead_pct"] = median(loss);
  out["record_overhead_pct_runs"] = loss;
  out["log_mb_per_sim_minute"] = median(mb_per_min);
  out["rtf_runs_off"] = off;
  out["rtf_runs_on"] = on;
  return out;
}

nlohmann::json run_web_suite(const NetSuiteSettings& s) {
  const ms::LoadResult loaded = ms::load_match_file(s.match_file);
  if (!loaded) throw std::runtime_error(loaded.error().message());
  ms::MatchModel model = *loaded;
  constexpr int kViewers = 8;
  nlohmann::json out;
  out["suite"] = "web";
  out["settings"] = {{"match_file", s.match_file},
                     {"robots", model.robots.size()},
                     {"clients", "one benchmark process per robot, answering at once, loopback"},
                     {"viewers", std::to_string(kViewers) +
                                     " WebSocket clients of the monitor, reading every message "
                                     "and acknowledging every frame at once"},
                     {"sync_sim_seconds", s.sim_seconds},
                     {"runs", s.runs},
                     {"realtime_cycles", s.realtime_cycles},
                     {"statistic", "median over runs; ratios of runs side by side"}};
  model.duration_s = s.sim_seconds;
  model.referee.half_duration_s = s.sim_seconds;
  std::vector<double> none, watched, ratio, sync_latency;
  plan_runs(s.runs);
  for (int k = 0; k < s.runs; ++k) {  // alternating: a machine that drifts moves both alike
    const MeasuredRun measured;
    const NetRun a = run_match(model, ms::MatchMode::kSync, 1.0);
    MatchExtras with;
    with.viewers = kViewers;
    with.frame_latency_ms = &sync_latency;
    const NetRun b = run_match(model, ms::MatchMode::kSync, 1.0, with);
    none.push_back(a.sim_s / a.stats.running_wall_s);
    watched.push_back(b.sim_s / b.stats.running_wall_s);
    ratio.push_back(watched.back() / none.back());
  }
  out["sync_rtf_no_viewers"] = median(none);
  out["sync_rtf_8_viewers"] = median(watched);
  out["web_viewers_sync_rtf_ratio"] = median(ratio);
  out["web_viewers_sync_rtf_ratio_runs"] = ratio;
  out["sync_frames_per_viewer_per_wall_s"] =
      static_cast<double>(sync_latency.size()) / kViewers /
      (s.sim_seconds / median(watched) * s.runs);
  if (s.realtime_cycles > 0) {
    model.duration_s = static_cast<double>(s.realtime_cycles + 1) * model.rates.control_cycle_s;
    model.referee.half_duration_s = model.duration_s;
    std::vector<double> latency;
    MatchExtras with;
    with.viewers = kViewers;
    with.frame_latency_ms = &latency;
    run_match(model, ms::MatchMode::kRealtime, 1.0, with);
    out["web_frame_latency_ms"] = median(latency);
    out["web_frame_latency_p99_ms"] = percentile(latency, 0.99);
    out["web_frames_received"] = latency.size();
  }
  return out;
}

nlohmann::json run_net_suite(const NetSuiteSettings& s) {
  const ms::LoadResult loaded = ms::load_match_file(s.match_file);
  if (!loaded) throw std::runtime_error(loaded.error().message());
  ms::MatchModel model = *loaded;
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
  std::vector<double> rtf, rtt, floor, share;
  model.duration_s = s.sim_seconds;
  model.referee.half_duration_s = s.sim_seconds;  // the referee runs, one half covers the run
  const int cycles = static_cast<int>(std::llround(s.sim_seconds / model.rates.control_cycle_s));
  // floor and match alternate, so a machine that gets slower or faster during
  // the suite moves both alike
  plan_runs(s.runs);
  for (int k = 0; k < s.runs; ++k) {
    const MeasuredRun measured;
    // 100-byte percepts and 14-byte commands: the sizes the benchmark match sends
    floor.push_back(lockstep_floor(static_cast<int>(model.robots.size()), cycles, 100, 14));
    const NetRun r = run_match(model, ms::MatchMode::kSync, 1.0);
    rtf.push_back(r.sim_s / r.stats.running_wall_s);
    rtt.push_back(median(r.stats.percept_to_command_us));
    share.push_back(rtf.back() / model.rates.control_cycle_s / floor.back());
  }
  out["sync_loopback_rtf"] = median(rtf);
  out["sync_cycles_per_s"] = median(rtf) / model.rates.control_cycle_s;
  out["percept_to_command_rtt_us"] = median(rtt);
  out["sync_rtf_runs"] = rtf;
  out["lockstep_floor_cycles_per_s"] = median(floor);
  out["lockstep_floor_us_per_cycle"] = 1e6 / median(floor);
  out["sync_share_of_floor"] = median(share);
  if (s.realtime_cycles > 0) {
    std::vector<double> p99, p50;
    model.duration_s = static_cast<double>(s.realtime_cycles + 1) * model.rates.control_cycle_s;
    model.referee.half_duration_s = model.duration_s;
    plan_runs(s.realtime_runs);
    for (int k = 0; k < s.realtime_runs; ++k) {
      const MeasuredRun measured;
      const NetRun r = run_match(model, ms::MatchMode::kRealtime, 1.0);
      p99.push_back(percentile(r.stats.realtime_lateness_ms, 0.99));
      p50.push_back(percentile(r.stats.realtime_lateness_ms, 0.5));
    }
    out["realtime_jitter_p99_ms"] = median(p99);
    out["realtime_jitter_p50_ms"] = median(p50);
    out["realtime_runs"] = s.realtime_runs;
    // one run as long as a realtime run, with the server's 3 ms lead
    const std::vector<double> idle =
        deadline_floor(s.realtime_cycles, model.rates.control_cycle_s, 0.003);
    out["deadline_floor_p99_ms"] = percentile(idle, 0.99);
    out["deadline_floor_p50_ms"] = percentile(idle, 0.5);
  }
  return out;
}

}  // namespace midsize::bench
