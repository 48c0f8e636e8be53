// midsize-replay: reads match logs (docs/recording.md).
//
//   midsize-replay info FILE       teams, types, seed, duration, score, events, reproducible
//   midsize-replay validate FILE   re-simulates and reports the first divergent cycle
//   midsize-replay eval FILE [--json] [--oracle REPORT]
//                                          beliefs, interceptors, agreement, radio (and
//                                          "chose the quickest" from the oracle's report)
//   midsize-replay oracle FILE [--out REPORT] [--every S] [--jobs N]
//                                          who really was quickest: roll-outs at sampled
//                                          free-ball cycles (REPORT: FILE's .oracle.json)
//   midsize-replay groundtruth FILE [--json] [--out NEW.mslog]
//                                          the camera frames the match would have produced
//   midsize-replay play FILE [--speed X] [--from T] [--port P] [--control-token T] [--hold]
//                                          the observer stream again, with pause/step/seek
//   midsize-replay export FILE --csv DIR   one CSV table per record kind
//   midsize-replay render FILE --at T --png OUT [--width PX]   a top-down picture
//   midsize-replay render FILE --video OUT.mp4 [--from T] [--to T] [--width PX]
//
// Exit status: 0 fine (also for a log that ends early, as a killed server's
// does: every whole record reads); 1 the log is damaged (info, eval, export)
// or the re-simulation diverges (validate, oracle); 2 not a readable log or bad arguments
// (an oracle report of another recording included).

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "midsize/cli/cli.hpp"
#include "midsize/cli/progress.hpp"
#include "midsize/experiments/oracle.hpp"
#include "midsize/replay/analysis.hpp"
#include "midsize/replay/eval.hpp"
#include "midsize/replay/groundtruth.hpp"
#include "midsize/replay/player.hpp"
#include "midsize/replay/render.hpp"

namespace mr = midsize::replay;

namespace {

midsize::Result<midsize::wire::LogReader> open_or_say(const std::string& file) {
  auto log = midsize::wire::LogReader::open(file);
  if (!log) std::cerr << "midsize-replay: " << log.error().message() << "\n";
  return log;
}

int info(const std::string& file) {
  auto log = open_or_say(file);
  if (!log) return 2;
  const mr::LogSummary s = mr::summarize(*log);
  std::printf("match      %s (%s, seed %llu, software %s, started %s)\n", s.match_name.c_str(),
              s.mode.c_str(), static_cast<unsigned long long>(s.seed),
              log->header().software_version().c_str(), log->header().started_utc().c_str());
  std::printf("teams      %s vs %s\n", s.teams[0].c_str(), s.teams[1].c_str());
  std::string types;
  for (const auto& [name, count] : s.robot_types) {
    types += (types.empty() ? "" : ", ") + std::to_string(count) + " " + name;
  }
  std::printf("robots     %s\n", types.c_str());
  std::printf("duration   %.2f s sim time, %llu cycles\n", s.duration_s,
              static_cast<unsigned long long>(s.cycles));
  std::printf("score      %s %d:%d %s (%s)\n", s.teams[0].c_str(), s.score[0], s.score[1],
              s.teams[1].c_str(), s.phase.c_str());
  if (s.reproducible()) {
    std::printf("reproducible yes (sync, nothing the wall clock decided changed the match)\n");
  } else {
    std::printf("reproducible no, %zu %s:\n", s.not_reproducible.size(),
                s.not_reproducible.size() == 1 ? "reason" : "reasons");
    for (const std::string& why : s.not_reproducible) std::printf("  %s\n", why.c_str());
  }
  std::string line;
  for (const auto& [kind, count] : s.events) line += " " + kind + "=" + std::to_string(count);
  std::printf("events    %s\n", line.c_str());
  line.clear();
  for (const auto& [cmd, count] : s.referee_commands)
    line += " " + cmd + "=" + std::to_string(count);
  std::printf("referee   %s\n", line.c_str());
  line.clear();
  for (const auto& [kind, count] : s.records) line += " " + kind + "=" + std::to_string(count);
  std::printf("records   %s\n", line.c_str());
  std::printf("file       %s\n", s.read.summary().c_str());
  if (!s.ended) {
    std::printf("end        ended at %.2f s without an end record (the server was killed or "
                "could not write; what is recorded is whole)\n",
                s.duration_s);
  }
  return s.read.damaged_stretches > 0 ? 1 : 0;
}

int export_tables(const std::string& file, const std::string& csv_dir, const std::string& jsonl_dir) {
  if (csv_dir.empty() && jsonl_dir.empty()) {
    std::cerr << "midsize-replay: export needs --csv DIR, --jsonl DIR or both\n";
    return 2;
  }
  auto log = open_or_say(file);
  if (!log) return 2;
  const mr::ExportResult r = mr::export_tables(*log, csv_dir, jsonl_dir);
  if (r.error) {
    std::cerr << "midsize-replay: " << *r.error << "\n";
    return 2;
  }
  for (const std::string& f : r.files) std::printf("%s\n", f.c_str());
  std::printf("file: %s\n", log->report().summary().c_str());
  return log->report().damaged_stretches > 0 ? 1 : 0;
}

int eval(const std::string& file, bool json, std::string oracle) {
  auto log = open_or_say(file);
  if (!log) return 2;
  mr::MatchEvaluation e = mr::evaluate(*log);
  const bool asked = !oracle.empty();
  if (!asked) oracle = mr::oracle_report_path(file);
  if (asked || std::filesystem::exists(oracle)) {
    std::ifstream in(oracle);
    if (!in) {
      std::cerr << "midsize-replay: cannot read the oracle report " << oracle << ": "
                << std::strerror(errno) << "\n";
      return 2;
    }
    const nlohmann::json report = nlohmann::json::parse(in, nullptr, false);
    if (auto why = mr::add_oracle(e, report, mr::recording_identity(*log))) {
      std::cerr << "midsize-replay: " << oracle << ": " << *why << "\n";
      return 2;
    }
  }
  if (json) {
    std::printf("%s\n", mr::to_json(e).dump(2).c_str());
  } else {
    std::fputs(mr::to_text(e).c_str(), stdout);
  }
  return log->report().damaged_stretches > 0 ? 1 : 0;
}

int oracle(const std::string& file, std::string out, midsize::experiments::OracleOptions options, bool quiet) {
  if (!(options.every_s > 0) || !(options.tie_s >= 0) || !(options.approach_timeout_s > 0) ||
      options.jobs < 1 || options.jobs > 256) {
    std::cerr << "midsize-replay: oracle needs --every > 0 s, --tie >= 0 s, --timeout > 0 s and "
                 "--jobs 1 to 256\n";
    return 2;
  }
  auto log = open_or_say(file);
  if (!log) return 2;
  if (out.empty()) out = mr::oracle_report_path(file);
  std::optional<midsize::cli::Progress> progress;
  options.progress = [&](const std::string& line) {
    if (!quiet) std::cerr << "midsize-replay: " << line << "\n";
  };
  options.roll_outs = [&](std::size_t done, std::size_t total) {
    if (!progress) progress.emplace("midsize-replay: oracle", total, "roll-outs", quiet);
    progress->update(done);
  };
  const auto report = midsize::experiments::judge_recording(*log, options);
  if (progress) progress->finish();
  if (!report) {
    std::cerr << "midsize-replay: " << report.error().message() << "\n";
    return 1;
  }
  const std::string tmp = out + ".tmp";
  {
    std::ofstream f(tmp, std::ios::trunc);
    f << report->dump(1) << "\n";
    if (!f.flush()) {
      std::cerr << "midsize-replay: cannot write " << tmp << ": " << std::strerror(errno) << "\n";
      return 1;
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, out, ec);
  if (ec) {
    std::cerr << "midsize-replay: cannot write " << out << ": " << ec.message() << "\n";
    return 1;
  }
  for (const auto& team : (*report)["teams"]) {
    const std::uint64_t n = team["decisions"];
    if (n == 0) {
      std::printf("%s: no decision judged (%llu samples)\n", team["name"].get<std::string>().c_str(),
                  static_cast<unsigned long long>(team["samples"].get<std::uint64_t>()));
      continue;
    }
    std::printf("%s: chose the quickest in %.1f %% of %llu decisions (%llu ties, %llu named nobody) "
                "at %llu samples\n",
                team["name"].get<std::string>().c_str(), 100.0 * team["quickest_rate"].get<double>(),
                static_cast<unsigned long long>(n),
                static_cast<unsigned long long>(team["ties"].get<std::uint64_t>()),
                static_cast<unsigned long long>(team["named_nobody"].get<std::uint64_t>()),
                static_cast<unsigned long long>(team["samples"].get<std::uint64_t>()));
  }
  std::printf("report: %s\n", out.c_str());
  return 0;
}

int play(const std::string& file, const mr::PlayerOptions& options) {
  auto log = open_or_say(file);
  if (!log) return 2;
  try {
    mr::Player player(std::move(*log), options);
    const std::uint16_t port = player.listen();
    // the ready line: what an observer needs to connect
    std::printf(
        "midsize-replay: playing %s (%.2f .. %.2f s) on %s:%u speed=%g control_token=%s http=%s\n",
        file.c_str(), player.first_time_s(), player.last_time_s(), options.bind_address.c_str(),
        port, options.speed, player.control_token().c_str(),
        player.monitor_url().empty() ? "-" : player.monitor_url().c_str());
    std::fflush(stdout);
    const mr::PlayerStats st = player.run();
    std::printf("midsize-replay: played %llu frames to %llu sessions (%llu refused); file: %s\n",
                static_cast<unsigned long long>(st.frames_sent),
                static_cast<unsigned long long>(st.sessions),
                static_cast<unsigned long long>(st.refused), player.read_summary().c_str());
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "midsize-replay: " << e.what() << "\n";
    return 2;
  }
}

int groundtruth(const std::string& file, bool json, const std::string& out, bool quiet) {
  auto log = open_or_say(file);
  if (!log) return 2;
  midsize::cli::Progress progress("midsize-replay: groundtruth", 100, "%", quiet);
  const mr::GroundTruthReplay g = mr::compute_groundtruth(
      *log, out, [&](std::uint64_t done, std::uint64_t) { progress.update(done); });
  if (!g.error) progress.update(100);
  progress.finish();
  if (g.error) {
    std::cerr << "midsize-replay: " << *g.error << "\n";
    return 1;
  }
  const nlohmann::json a = g.accuracy.to_json();
  if (json) {
    nlohmann::json j = {{"frames", g.frames}, {"accuracy", a}};
    if (!g.written.empty()) j["written"] = g.written;
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    std::printf("ground truth, %s\n", g.accuracy.summary().c_str());
    if (!g.written.empty()) std::printf("written with the frames: %s\n", g.written.c_str());
  }
  return 0;
}

int validate(const std::string& file) {
  auto log = open_or_say(file);
  if (!log) return 2;
  const mr::ValidationResult v = mr::validate(*log);
  std::printf("%s\n", v.message.c_str());
  std::printf("file: %s\n", log->report().summary().c_str());
  return v.identical ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"midsize-replay: read, check and summarize match logs"};
  midsize::cli::follow_convention(app, "midsize-replay");
  app.require_subcommand(1);
  std::string file;
  CLI::App* info_cmd = app.add_subcommand("info", "what a log holds");
  info_cmd->add_option("file", file, "match log (.mslog)")->required();
  CLI::App* validate_cmd =
      app.add_subcommand("validate", "re-simulate and compare every recorded cycle");
  validate_cmd->add_option("file", file, "match log (.mslog)")->required();
  bool json = false;
  CLI::App* eval_cmd = app.add_subcommand("eval", "beliefs, interceptors, agreement, radio");
  eval_cmd->add_option("file", file, "match log (.mslog)")->required();
  eval_cmd->add_flag("--json", json, "one JSON object (docs/recording.md lists the keys)");
  std::string oracle_report;
  eval_cmd->add_option("--oracle", oracle_report,
                       "the oracle's report to join in (default: FILE's .oracle.json when it exists)");
  midsize::experiments::OracleOptions oracle_opt;
  std::string oracle_out;
  bool quiet = false;
  CLI::App* oracle_cmd = app.add_subcommand(
      "oracle", "who really was quickest: each field player's approach rolled out at sampled cycles");
  oracle_cmd->add_option("file", file, "match log (.mslog)")->required();
  midsize::cli::add_quiet_flag(*oracle_cmd, quiet);
  oracle_cmd->add_option("--out", oracle_out, "the report (default: FILE's .oracle.json)");
  oracle_cmd->add_option("--every", oracle_opt.every_s, "a sample at most this often in free-ball play, s")
      ->capture_default_str();
  oracle_cmd->add_option("--tie", oracle_opt.tie_s, "measured times this close count as a tie, s")
      ->capture_default_str();
  oracle_cmd->add_option("--timeout", oracle_opt.approach_timeout_s,
                         "a roll-out not at the ball by then: that robot cannot reach it, s")
      ->capture_default_str();
  oracle_cmd->add_option("--jobs", oracle_opt.jobs, "threads (the report does not depend on it)")
      ->capture_default_str();
  std::string gt_out;
  CLI::App* gt_cmd = app.add_subcommand(
      "groundtruth", "re-simulate with the match's cameras: the frames and their accuracy");
  gt_cmd->add_option("file", file, "match log (.mslog)")->required();
  gt_cmd->add_flag("--json", json, "one JSON object");
  midsize::cli::add_quiet_flag(*gt_cmd, quiet);
  gt_cmd->add_option("--out", gt_out, "write a copy of the log with the frames added");
  mr::PlayerOptions play_opt;
  CLI::App* play_cmd =
      app.add_subcommand("play", "serve the recording to observers as if it were live");
  play_cmd->add_option("file", file, "match log (.mslog)")->required();
  play_cmd->add_option("--speed", play_opt.speed, "× sim time, 0.1 .. 100")->capture_default_str();
  play_cmd->add_option("--from", play_opt.from_s, "sim time to start at, s");
  CLI::Option* play_port =
      play_cmd->add_option("--port", play_opt.port, "TCP port (0: any free one)");
  std::optional<std::uint16_t> play_http_port;
  bool play_no_http = false;
  play_cmd->add_option("--http-port", play_http_port,
                       "the web monitor's port (default 28781, busy: it plays without it; 0 picks "
                       "a free one, as --port 0 does)");
  play_cmd->add_option("--http-bind", play_opt.http_bind_address,
                       "address the web monitor listens on (default: that of --bind)");
  play_cmd->add_flag("--no-http", play_no_http, "no web monitor");
  play_cmd->add_option("--bind", play_opt.bind_address, "address to listen on")
      ->capture_default_str();
  play_cmd->add_option("--control-token", play_opt.control_token,
                       "token of the control role (default: generated)");
  play_cmd->add_flag("--hold", play_opt.hold_at_end, "stay (paused) after the last frame");
  play_cmd->add_flag("--paused", play_opt.start_paused,
                     "start paused: the first observer or monitor page starts the play, unless a control "
                     "session takes charge first (then it resumes)");
  std::string csv_dir, jsonl_dir;
  CLI::App* export_cmd = app.add_subcommand(
      "export", "one table per record kind, the bots' telemetry included, as CSV and/or JSON lines");
  export_cmd->add_option("file", file, "match log (.mslog)")->required();
  export_cmd->add_option("--csv", csv_dir, "folder for the CSV tables (columns: docs/recording.md#export)");
  export_cmd->add_option("--jsonl", jsonl_dir, "folder for the same tables as JSON lines (an object per row)");
  double at_s = 0.0, from_s = 0.0, to_s = 1e12;
  std::string png, video;
  int width_px = 1200;
  CLI::App* render_cmd = app.add_subcommand("render", "a top-down picture of the field at a time");
  render_cmd->add_option("file", file, "match log (.mslog)")->required();
  auto* at_opt =
      render_cmd->add_option("--at", at_s, "sim time, s (the first cycle at or after it)");
  auto* png_opt = render_cmd->add_option("--png", png, "picture to write");
  auto* video_opt = render_cmd->add_option("--video", video, "video to write: .mp4 (H.264) or .webm (VP9)");
  render_cmd->add_option("--from", from_s, "video: first sim time, s");
  render_cmd->add_option("--to", to_s, "video: last sim time, s");
  png_opt->needs(at_opt);
  at_opt->needs(png_opt);
  video_opt->excludes(png_opt);
  render_cmd->add_option("--width", width_px, "picture width, px")->capture_default_str();
  midsize::cli::add_quiet_flag(*render_cmd, quiet);
  if (auto exit_code = midsize::cli::parse(app, argc, argv)) return *exit_code;
  if (info_cmd->parsed()) return info(file);
  if (render_cmd->parsed()) {
    if (png.empty() && video.empty()) {
      std::cerr << "midsize-replay: render needs --at T --png OUT or --video OUT.mp4|OUT.webm\n";
      return 2;
    }
    auto log = open_or_say(file);
    if (!log) return 2;
    if (!video.empty()) {
      std::optional<midsize::cli::Progress> progress;  // from the first frame: a refusal prints none
      const mr::VideoResult v = mr::render_video(*log, from_s, to_s, video, width_px,
                                                 [&](std::uint64_t done, std::uint64_t total) {
                                                   if (!progress) progress.emplace("midsize-replay: video", total, "%", quiet);
                                                   progress->update(done);
                                                 });
      if (progress && !v.error) progress->update(100);
      progress.reset();
      if (v.error) {
        std::cerr << "midsize-replay: " << *v.error << "\n";
        return 2;
      }
      std::printf("%s (%llu frames)\n", video.c_str(), static_cast<unsigned long long>(v.frames));
      return 0;
    }
    if (auto err = mr::render_png(*log, at_s, png, width_px)) {
      std::cerr << "midsize-replay: " << *err << "\n";
      return 2;
    }
    std::printf("%s\n", png.c_str());
    return 0;
  }
  if (export_cmd->parsed()) return export_tables(file, csv_dir, jsonl_dir);
  if (eval_cmd->parsed()) return eval(file, json, oracle_report);
  if (oracle_cmd->parsed()) return oracle(file, oracle_out, oracle_opt, quiet);
  if (play_cmd->parsed()) {
    play_opt.http = !play_no_http;
    if (play_http_port) {
      play_opt.http_port = *play_http_port;
      play_opt.http_port_required = *play_http_port != 0;
    } else if (play_port->count() > 0 && play_opt.port == 0) {
      play_opt.http_port = 0;
    }
    return play(file, play_opt);
  }
  if (gt_cmd->parsed()) return groundtruth(file, json, gt_out, quiet);
  return validate(file);
}
