// midsize-match: plays a whole match — one midsize-server and one bot
// process per robot of the match file — and reports the result from the
// match log the server wrote, with the oracle's "chose the quickest"; or a
// series of matches over seeds (--seeds), optionally under two sets of bot
// options (--compare A B), with pooled figures, 95 % intervals and a
// Mann–Whitney test (docs/experiments.md, "Match series"). Exits 0 when
// every process ended well, 1 when one failed (naming it), 2 when the match
// file, an option or the set-up is refused.

#include <algorithm>
#include <atomic>
#include <boost/process.hpp>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "midsize/cli/cli.hpp"
#include "midsize/cli/progress.hpp"
#include "midsize/agents/action_models.hpp"
#include "midsize/agents/match.hpp"
#include "midsize/agents/team.hpp"
#include "midsize/experiments/oracle.hpp"
#include "midsize/experiments/series.hpp"
#include "midsize/net/monitor.hpp"
#include "midsize/replay/analysis.hpp"
#include "midsize/replay/eval.hpp"
#include "midsize/sim/match_loader.hpp"
#include "midsize/wire/log.hpp"

namespace bp = boost::process;
namespace fs = std::filesystem;
namespace ag = midsize::agents;
namespace mx = midsize::experiments;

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

/// What the bots are told: one set of options (a series compares two).
struct BotSettings {
  std::string time_model = "learned";
  std::string coordination = "common-ground";
  bool no_radio = false;
  bool record_strategies = false;
  std::string refine = "off";  // the AGILOs' refined approach
  std::string assert_subgoals = "off";  // the AGILOs' asserted approach
};

void add_bot_options(CLI::App& app, BotSettings& b) {
  app.add_flag("--no-radio", b.no_radio, "bots neither send nor hear the team radio");
  app.add_option("--coordination", b.coordination,
                 "who goes for the ball: common-ground, explicit, implicit-no-comm or implicit-shared-belief")
      ->capture_default_str();
  app.add_option("--time-model", b.time_model,
                 "the coordination's utility: learned, analytic, distance-over-speed or distance")
      ->capture_default_str();
  app.add_flag("--record-strategies", b.record_strategies,
               "every bot records, each cycle, whom each strategy with each time model would send "
               "(telemetry would_go)");
  app.add_option("--refine", b.refine,
                 "on: the AGILOs choose their heading and speed at the ball by subgoal refinement (docs/bots.md)")
      ->check(CLI::IsMember({"on", "off"}))
      ->capture_default_str();
  app.add_option("--assert", b.assert_subgoals,
                 "on: the AGILOs assert a subgoal where their collision tree predicts the approach bumps the ball "
                 "(docs/bots.md)")
      ->check(CLI::IsMember({"on", "off"}))
      ->capture_default_str();
}

/// The problem in words, or nothing.
std::optional<std::string> check(const BotSettings& b) {
  const auto& models = ag::time_model_names();
  if (std::find(models.begin(), models.end(), b.time_model) == models.end())
    return "--time-model must be learned, analytic, distance-over-speed or distance, not '" + b.time_model + "'";
  if (!ag::strategy_named(b.coordination))
    return "--coordination must be common-ground, explicit, implicit-no-comm or implicit-shared-belief, not '" +
           b.coordination + "'";
  return std::nullopt;
}

/// A series' option set, as given to --compare ("--time-model distance"):
/// the bot options above, nothing else.
std::optional<std::string> parse_settings(const std::string& text, BotSettings& b) {
  CLI::App variant{"a --compare option set"};
  add_bot_options(variant, b);
  std::vector<std::string> words;
  std::istringstream in(text);
  for (std::string w; in >> w;) words.push_back(w);
  std::reverse(words.begin(), words.end());  // CLI11 takes them last first
  try {
    variant.parse(words);
  } catch (const CLI::ParseError& e) {
    return "--compare '" + text + "': " + e.what() +
           " (an option set holds --time-model, --coordination, --no-radio, --record-strategies, --refine, --assert)";
  }
  return check(b);
}

/// "1-10", "3", "1,4,9" or "1-3,7": the seeds, in order, each once.
std::optional<std::vector<std::uint64_t>> parse_seeds(const std::string& text, std::string& why) {
  std::vector<std::uint64_t> out;
  std::istringstream in(text);
  for (std::string part; std::getline(in, part, ',');) {
    try {
      const auto dash = part.find('-');
      std::size_t used = 0;
      if (dash == std::string::npos) {
        out.push_back(std::stoull(part, &used));
        if (used != part.size()) throw std::invalid_argument(part);
        continue;
      }
      std::size_t used_to = 0;
      const std::uint64_t from = std::stoull(part.substr(0, dash), &used);
      const std::uint64_t to = std::stoull(part.substr(dash + 1), &used_to);
      if (used != dash || used_to != part.size() - dash - 1) throw std::invalid_argument(part);
      if (to < from) {
        why = "--seeds: the range '" + part + "' runs backwards";
        return std::nullopt;
      }
      if (to - from >= 10000) {
        why = "--seeds: the range '" + part + "' holds more than 10000 seeds";
        return std::nullopt;
      }
      for (std::uint64_t s = from; s <= to; ++s) out.push_back(s);
    } catch (const std::exception&) {
      why = "--seeds: '" + part + "' is not a seed nor a range of seeds (e.g. 1-10, 1,4,9)";
      return std::nullopt;
    }
  }
  if (out.empty()) {
    why = "--seeds: no seed given";
    return std::nullopt;
  }
  std::vector<std::uint64_t> sorted = out;
  std::sort(sorted.begin(), sorted.end());
  if (std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end()) {
    why = "--seeds: a seed is given twice";
    return std::nullopt;
  }
  return out;
}

struct Setup {
  std::string config, bin_dir;
  const midsize::sim::MatchModel* model = nullptr;
  std::vector<ag::BotKind> kinds;
  std::optional<double> half;
  double join_timeout_s = 20;
  bool watch = false;    // realtime, with the web monitor on its default port (or a free one)
  bool monitor = false;  // the web monitor, in the match's own mode
  int wait_for_viewers = 0;
  /// The match's sim time as the server reports it; empty: no progress.
  std::function<void(double sim_s)> sim_time;
};

struct Played {
  int failures = 0;
  std::string log_path;
  double wall_s = 0;
};

/// One match: the server and a bot process per robot; failures said on stderr.
Played play_match(const Setup& setup, std::optional<std::uint64_t> seed, const BotSettings& bots_told,
                  const std::string& record_dir) {
  Played out;
  const midsize::sim::MatchModel& model = *setup.model;
  const std::string& config = setup.config;
  const std::string& bin_dir = setup.bin_dir;
  const std::optional<double>& half = setup.half;
  const double join_timeout_s = setup.join_timeout_s;
  const std::vector<ag::BotKind>& kinds = setup.kinds;
  const bool no_radio = bots_told.no_radio, record_strategies = bots_told.record_strategies;
  const std::string& time_model = bots_told.time_model;
  const std::string& coordination = bots_told.coordination;
  const std::string& refine = bots_told.refine;
  const std::string& assert_subgoals = bots_told.assert_subgoals;
  int failures = 0;
  std::error_code ec;
  fs::create_directories(record_dir, ec);
  const fs::path logs = fs::path(record_dir) / "processes";
  fs::create_directories(logs, ec);
  if (ec) {
    std::cerr << "midsize-match: cannot create " << logs << ": " << ec.message() << "\n";
    out.failures = 1;
    return out;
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
  if (setup.watch || setup.monitor) {
    // the monitor's usual address when it is free, so a browser tab left open finds it again
    server_args.insert(server_args.end(),
                       {"--http-port", std::to_string(midsize::net::kDefaultMonitorPort),
                        "--http-any-if-busy"});
    if (setup.watch) server_args.insert(server_args.end(), {"--mode", "realtime"});
    if (setup.wait_for_viewers > 0) {
      server_args.insert(server_args.end(),
                         {"--wait-for-viewers", std::to_string(setup.wait_for_viewers)});
    }
  } else {
    server_args.push_back("--no-http");
  }
  if (seed) server_args.insert(server_args.end(), {"--seed", std::to_string(*seed)});
  if (setup.sim_time) server_args.insert(server_args.end(), {"--progress", "0.5"});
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
    out.failures = 1;
    return out;
  }
  const std::string listen = field(ready, "listen=");
  const std::string port = listen.substr(listen.rfind(':') + 1);
  const std::string tokens[2] = {field(ready, "token0="), field(ready, "token1=")};
  if (setup.watch || setup.monitor) {
    const std::string url = field(ready, "http=");
    const std::string control = field(ready, "control_token=");
    std::printf("midsize-match: watch it at %s (server %s, control token %s: paste it in the "
                "page, open %s#token=%s, or use midsize-control --server %s --token %s)\n",
                url.c_str(), listen.c_str(), control.c_str(), url.c_str(), control.c_str(),
                listen.c_str(), control.c_str());
    std::fflush(stdout);
  }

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
    if (kinds[r.id.value] == ag::BotKind::kAgilo)
      args.insert(args.end(), {"--refine", refine, "--assert", assert_subgoals});
    const fs::path log =
        logs / ("team" + std::to_string(t) + "_" + std::to_string(r.number) + ".log");
    bots.push_back({name, log,
                    bp::child((fs::path(bin_dir) / program).string(), bp::args(args),
                              bp::std_out > bp::null, bp::std_err > log.string())});
  }

  // the server ends the match; its last lines are the summary and the log's final name
  std::string log_path = field(ready, "log=");
  constexpr std::string_view kProgress = "midsize-server progress: sim_s=";
  for (std::string line; std::getline(server_out, line);) {
    if (line.rfind("midsize-server: log ", 0) == 0) log_path = line.substr(20);
    if (setup.sim_time && line.rfind(kProgress, 0) == 0) setup.sim_time(std::atof(line.c_str() + kProgress.size()));
  }
  server.wait();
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
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  out.failures = failures;
  out.log_path = log_path;
  return out;
}

/// The recording read back: its evaluation with the oracle's report joined
/// in (written beside the log), or why not.
struct Judged {
  std::optional<midsize::replay::MatchEvaluation> eval;
  std::optional<midsize::wire::LogReader> log;
  std::string problem;
};
Judged judge(const std::string& log_path, bool oracle, int jobs, bool quiet = true) {
  Judged j;
  auto reader = midsize::wire::LogReader::open(log_path);
  if (!reader) {
    j.problem = "cannot read the match log: " + reader.error().message();
    return j;
  }
  j.eval = midsize::replay::evaluate(*reader);
  if (oracle && j.eval->summary.ended) {
    mx::OracleOptions o;
    o.jobs = jobs;
    std::optional<midsize::cli::Progress> progress;
    o.roll_outs = [&](std::size_t done, std::size_t total) {
      if (!progress) progress.emplace("midsize-match: oracle", total, "roll-outs", quiet);
      progress->update(done);
    };
    const auto report = mx::judge_recording(*reader, o);
    if (progress) progress->finish();
    if (!report) {
      j.problem = "the oracle cannot judge " + log_path + ": " + report.error().message();
    } else {
      std::ofstream(midsize::replay::oracle_report_path(log_path)) << report->dump(1) << "\n";
      if (auto why = midsize::replay::add_oracle(*j.eval, *report, midsize::replay::recording_identity(*reader)))
        j.problem = *why;
    }
  }
  j.log = std::move(*reader);
  return j;
}

std::string slug(const std::string& label) {
  std::string s;
  for (char c : label) {
    if (std::isalnum(static_cast<unsigned char>(c))) s += c;
    else if (!s.empty() && s.back() != '_') s += '_';
  }
  while (!s.empty() && s.back() == '_') s.pop_back();
  return s.empty() ? "base" : s;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"midsize-match: a match (or a series) of midsize-server and one bot process per robot"};
  midsize::cli::follow_convention(app, "midsize-match");
  std::string config = midsize::sim::default_config_dir() + "/matches/mixed-vs-agilo.yaml";
  std::string record_dir = "matches", bin_dir;
  std::optional<double> half;
  std::optional<std::uint64_t> seed;
  bool eval = false, no_oracle = false;
  double join_timeout_s = 20;
  BotSettings base;
  std::string seeds_text, report_path;
  std::vector<std::string> compare;
  int jobs = 1;
  app.add_option("--config", config, "match file (YAML)");
  app.add_option("--record-dir", record_dir, "folder for the match logs")->capture_default_str();
  app.add_option("--half", half, "sim seconds per half (default: the match file's)");
  app.add_option("--seed", seed, "master seed (default: the match file's)");
  add_bot_options(app, base);
  app.add_flag("--eval", eval, "print the midsize-replay eval report of the match");
  bool watch = false;
  app.add_flag("--watch", watch,
               "play in realtime and print the web monitor's address (docs/monitor.md)");
  bool monitor = false;
  int wait_for_viewers = 0;
  app.add_flag("--monitor", monitor,
               "the web monitor in the match's own mode (sync: as fast as the bots answer)");
  app.add_option("--wait-for-viewers", wait_for_viewers,
                 "with --watch or --monitor: the match starts once this many pages watch")
      ->check(CLI::Range(0, 32));
  app.add_flag("--no-oracle", no_oracle,
               "do not judge the decisions with the oracle's roll-outs (\"chose the quickest\")");
  app.add_option("--seeds", seeds_text, "a series: one match per seed (1-10, 1,4,9, 1-3,7)");
  // --compare A B: its two values begin with "--", so they are taken from
  // the command line before the parser, which would read them as options
  std::vector<std::string> args(argv + 1, argv + argc);
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (args[i] != "--compare") continue;
    if (i + 2 >= args.size()) {
      std::cerr << "midsize-match: --compare needs two option sets, e.g. --compare \"--time-model learned\" "
                   "\"--time-model distance\"\n";
      return 2;
    }
    if (!compare.empty()) {
      std::cerr << "midsize-match: --compare is given twice\n";
      return 2;
    }
    compare = {args[i + 1], args[i + 2]};
    args.erase(args.begin() + static_cast<std::ptrdiff_t>(i), args.begin() + static_cast<std::ptrdiff_t>(i) + 3);
    --i;
  }
  app.add_flag("--compare", [](std::int64_t) {},
               "A B: a series twice, under option set A and under B (e.g. \"--time-model learned\" "
               "\"--time-model distance\"), compared with a Mann-Whitney test");
  app.add_option("--jobs", jobs, "a series: matches played at once (and the oracle's threads)")
      ->capture_default_str();
  app.add_option("--report", report_path, "a series: its JSON report (default: RECORD_DIR/series.json)");
  app.add_option("--join-timeout", join_timeout_s,
                 "wall seconds the server waits for every bot to join")
      ->capture_default_str();
  bool quiet = false;
  midsize::cli::add_quiet_flag(app, quiet);
  app.add_option("--bin-dir", bin_dir,
                 "folder of midsize-server, midsize-agilo and midsize-sparrow (default: this program's)");
  if (auto exit_code = midsize::cli::parse(app, args)) return *exit_code;
  if (auto why = check(base)) {
    std::cerr << "midsize-match: " << *why << "\n";
    return 2;
  }
  if (jobs < 1 || jobs > 64) {
    std::cerr << "midsize-match: --jobs must be 1 to 64, not " << jobs << "\n";
    return 2;
  }
  std::vector<std::string> labels;
  std::vector<BotSettings> variants;
  if (!compare.empty()) {
    for (const std::string& text : compare) {
      BotSettings b = base;
      if (auto why = parse_settings(text, b)) {
        std::cerr << "midsize-match: " << *why << "\n";
        return 2;
      }
      labels.push_back(text);
      variants.push_back(b);
    }
    if (labels[0] == labels[1]) {
      std::cerr << "midsize-match: --compare needs two different option sets, not '" << labels[0] << "' twice\n";
      return 2;
    }
  }
  std::vector<std::uint64_t> seeds;
  if (!seeds_text.empty()) {
    std::string why;
    auto parsed = parse_seeds(seeds_text, why);
    if (!parsed) {
      std::cerr << "midsize-match: " << why << "\n";
      return 2;
    }
    seeds = *parsed;
    if (seed) {
      std::cerr << "midsize-match: --seed and --seeds exclude each other (a series takes its seeds from --seeds)\n";
      return 2;
    }
  } else if (!compare.empty()) {
    std::cerr << "midsize-match: --compare plays a series: give its seeds with --seeds (e.g. 1-10)\n";
    return 2;
  }

  // the whole match file is checked before anything starts
  const midsize::sim::LoadResult loaded = midsize::sim::load_match_file(config);
  if (!loaded) {
    std::cerr << "midsize-match: " << loaded.error().message() << "\n";
    return 2;
  }
  Setup setup;
  setup.config = config;
  setup.model = &*loaded;
  setup.kinds = ag::bots_of(*loaded);
  setup.half = half;
  setup.join_timeout_s = join_timeout_s;
  setup.watch = watch;
  setup.monitor = monitor;
  setup.wait_for_viewers = wait_for_viewers;
  if (bin_dir.empty()) bin_dir = fs::canonical("/proc/self/exe").parent_path().string();
  setup.bin_dir = bin_dir;
  for (const char* exe : {"midsize-server", "midsize-agilo", "midsize-sparrow"}) {
    if (!fs::exists(fs::path(bin_dir) / exe)) {
      std::cerr << "midsize-match: " << exe << " not found in " << bin_dir << "\n";
      return 2;
    }
  }
  const midsize::sim::MatchModel& model = *loaded;

  if (!seeds.empty()) {
    if (variants.empty()) {
      labels.push_back("base");
      variants.push_back(base);
    }
    struct Task {
      std::size_t variant;
      std::uint64_t seed;
    };
    std::vector<Task> tasks;
    for (std::size_t v = 0; v < variants.size(); ++v)
      for (std::uint64_t s : seeds) tasks.push_back({v, s});
    std::vector<std::optional<mx::MatchFigures>> figures(tasks.size());
    std::atomic<std::size_t> next{0}, done{0};
    std::atomic<int> failures{0};
    midsize::cli::Progress progress("midsize-match", tasks.size(), "matches", quiet);
    auto work = [&] {
      for (std::size_t k; (k = next.fetch_add(1)) < tasks.size();) {
        const Task& task = tasks[k];
        const std::string dir = (fs::path(record_dir) / "series" / slug(labels[task.variant]) /
                                 ("seed" + std::to_string(task.seed))).string();
        const Played played = play_match(setup, task.seed, variants[task.variant], dir);
        std::string line;
        if (played.failures == 0 && !played.log_path.empty()) {
          Judged j = judge(played.log_path, !no_oracle, 1);
          if (!j.problem.empty()) std::cerr << "midsize-match: " << j.problem << "\n";
          if (j.eval && j.eval->summary.ended) {
            figures[k] = mx::match_figures(*j.log, *j.eval, task.seed);
            figures[k]->log_path = played.log_path;
            line = j.eval->summary.teams[0] + " " + std::to_string(j.eval->summary.score[0]) + " : " +
                   std::to_string(j.eval->summary.score[1]) + " " + j.eval->summary.teams[1];
          }
        }
        if (!figures[k]) {
          failures += 1;
          line = "failed (its processes' logs: " + dir + "/processes)";
        }
        progress.note(labels[task.variant] + ", seed " + std::to_string(task.seed) + ": " + line);
        progress.update(done.fetch_add(1) + 1);
      }
    };
    std::vector<std::thread> threads;
    for (int j = 1; j < jobs; ++j) threads.emplace_back(work);
    work();
    for (std::thread& t : threads) t.join();
    progress.finish();
    std::vector<std::vector<mx::MatchFigures>> series(variants.size());
    for (std::size_t k = 0; k < tasks.size(); ++k)
      if (figures[k]) series[tasks[k].variant].push_back(*figures[k]);  // in seed order
    const nlohmann::json report = mx::series_json(labels, series);
    if (report_path.empty()) report_path = (fs::path(record_dir) / "series.json").string();
    std::ofstream(report_path) << report.dump(1) << "\n";
    std::printf("midsize-match: a series of %zu matches of %s (%zu seeds%s)\n", tasks.size(),
                model.name.c_str(), seeds.size(), variants.size() == 2 ? ", two option sets" : "");
    std::fputs(mx::series_text(report).c_str(), stdout);
    std::printf("report: %s\n", report_path.c_str());
    if (failures > 0)
      std::fprintf(stderr, "midsize-match: %d match(es) failed; the report holds the others\n", failures.load());
    return failures > 0 ? 1 : 0;
  }

  Setup single = setup;
  const double half_s = half.value_or(model.referee.half_duration_s);
  const auto planned_s = static_cast<std::uint64_t>(std::llround(2 * half_s + model.referee.half_time_break_s));
  midsize::cli::Progress progress("midsize-match", planned_s, "sim s", quiet);
  single.sim_time = [&progress](double sim_s) { progress.update(static_cast<std::uint64_t>(sim_s)); };
  const Played played = play_match(single, seed, base, record_dir);
  if (played.failures == 0) progress.update(planned_s);  // the server reports until just before the end
  progress.finish();
  int failures = played.failures;
  if (played.log_path.empty()) return 1;
  const std::string& log_path = played.log_path;
  const fs::path logs = fs::path(record_dir) / "processes";
  Judged j = judge(log_path, !no_oracle, std::max(2, jobs), quiet);
  if (!j.eval) {
    std::cerr << "midsize-match: " << j.problem << "\n";
    return 1;
  }
  if (!j.problem.empty()) {
    ++failures;
    std::cerr << "midsize-match: " << j.problem << "\n";
  }
  const midsize::replay::MatchEvaluation& e = *j.eval;
  const double wall_s = played.wall_s;
  if (!e.summary.ended) {  // the server said why on its stderr (server.log)
    ++failures;
    std::fprintf(stderr, "midsize-match: the match log %s is incomplete: it ends at %.2f s without "
                 "an end record\n", log_path.c_str(), e.summary.duration_s);
  }
  std::printf("midsize-match: %s, %zu robots (%zu processes), %.1f s sim in %.1f s\n",
              e.summary.match_name.c_str(), model.robots.size(), model.robots.size() + 1,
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
  for (int t = 0; t < 2; ++t) {
    const auto& team = e.teams[t];
    if (team.quickest_rate >= 0)
      std::printf("%s: chose the quickest in %.1f %% of %llu decisions (the oracle's roll-outs)\n", team.name.c_str(),
                  100.0 * team.quickest_rate, static_cast<unsigned long long>(team.quickest_decisions));
  }
  std::printf("log: %s\n", log_path.c_str());
  if (eval) std::printf("%s", midsize::replay::to_text(e).c_str());
  if (failures)
    std::fprintf(stderr, "midsize-match: %d process(es) failed; their logs are in %s\n", failures,
                 logs.c_str());
  return failures ? 1 : 0;
}
