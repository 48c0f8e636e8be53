// The bots suite: whole matches of the real bots, in this process and over
// loopback with one process per bot (midsize-match).

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "midsize/agents/match.hpp"
#include "midsize/sim/match_loader.hpp"
#include "suites.hpp"

namespace midsize::bench {
namespace {

/// Runs a command and returns its standard output.
std::string capture(const std::string& command) {
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(::popen(command.c_str(), "r"), ::pclose);
  if (!pipe) throw std::runtime_error("cannot run " + command);
  std::string out;
  std::array<char, 4096> buf{};
  while (std::size_t n = std::fread(buf.data(), 1, buf.size(), pipe.get()))
    out.append(buf.data(), n);
  return out;
}

}  // namespace

nlohmann::json run_bots_suite(const BotsSuiteSettings& s) {
  const sim::LoadResult loaded = sim::load_match_file(s.match_file);
  if (!loaded) throw std::runtime_error(loaded.error().message());
  sim::MatchModel model = *loaded;
  if (s.half_s > 0) {
    model.referee.half_duration_s = s.half_s;
    model.duration_s = 2 * s.half_s + model.referee.half_time_break_s + 1.0;
  }
  nlohmann::json out;
  out["suite"] = "bots";
  out["match"] = s.match_file;
  out["half_s"] = s.half_s;
  out["runs"] = s.runs;
  std::vector<double> inproc, refined, refine_share, asserted, assert_share, loopback;
  nlohmann::json matches = nlohmann::json::array();
  // each run plays the match as shipped (the fixed approach), then with the
  // AGILOs' refined approach, then with their asserted one: the shares are
  // taken within a run, back to back
  const std::pair<const char*, agents::BrainChoices> modes[] = {
      {"as shipped", {}}, {"refine", {true, false}}, {"assert", {false, true}}};
  plan_runs(3 * s.runs);
  for (int run = 0; run < s.runs; ++run) {
    double rtf[3] = {0, 0, 0};
    for (int m = 0; m < 3; ++m) {
      const MeasuredRun measured;
      agents::InProcessOptions options;
      options.brains = modes[m].second;
      const auto t0 = std::chrono::steady_clock::now();
      const agents::InProcessResult r = agents::play_in_process(model, options);
      const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      rtf[m] = r.sim_time_s / wall;
      matches.push_back({{"approach", modes[m].first},
                         {"score", {r.score[0], r.score[1]}},
                         {"sim_s", r.sim_time_s},
                         {"radio_bytes_per_s", {r.radio_bytes[0] / r.sim_time_s, r.radio_bytes[1] / r.sim_time_s}}});
    }
    inproc.push_back(rtf[0]);
    refined.push_back(rtf[1]);
    refine_share.push_back(rtf[1] / rtf[0]);
    asserted.push_back(rtf[2]);
    assert_share.push_back(rtf[2] / rtf[0]);
  }
  out["bots_inprocess_rtf"] = median(inproc);
  out["bots_inprocess_refine_rtf"] = median(refined);
  out["bots_refine_share_of_fixed"] = median(refine_share);
  out["bots_inprocess_assert_rtf"] = median(asserted);
  out["bots_assert_share_of_fixed"] = median(assert_share);
  out["inprocess_matches"] = matches;
  const auto dir =
      std::filesystem::temp_directory_path() / ("midsize_bench_bots_" + std::to_string(::getpid()));
  plan_runs(s.bin_dir.empty() ? 0 : s.runs);
  for (int run = 0; run < s.runs && !s.bin_dir.empty(); ++run) {
    const MeasuredRun measured;
    const std::string half = s.half_s > 0 ? " --half " + std::to_string(s.half_s) : "";
    const std::string text = capture(s.bin_dir + "/midsize-match --config '" + s.match_file + "'" +
                                     half + " --record-dir '" + dir.string() + "' 2>&1");
    double sim_s = 0, wall_s = 0;
    const auto at = text.find(" s sim in ");
    if (at == std::string::npos) throw std::runtime_error("midsize-match said: " + text);
    sim_s = std::stod(text.substr(text.rfind(' ', at - 1) + 1));
    wall_s = std::stod(text.substr(at + 10));
    loopback.push_back(sim_s / wall_s);
  }
  std::filesystem::remove_all(dir);
  out["bots_sync_loopback_rtf"] = median(loopback);
  out["loopback_note"] =
      "midsize-match wall time: server start, 9 processes, the match, reading its log";
  return out;
}

}  // namespace midsize::bench
