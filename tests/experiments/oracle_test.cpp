// The oracle for recordings: a match of the real bots recorded in-process,
// re-simulated, every field player's approach rolled out at sampled
// free-ball cycles, and each recorded decision judged against them.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "recorded_match.hpp"
#include "midsize/experiments/oracle.hpp"
#include "midsize/replay/analysis.hpp"
#include "midsize/replay/eval.hpp"
#include "midsize/sim/match_loader.hpp"
#include "midsize/wire/log.hpp"

namespace midsize::experiments {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

fs::path scratch() {
  const fs::path dir = fs::temp_directory_path() / ("midsize-oracle-test-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir;
}

// a short match of the real bots (40 s of play), recorded; `seed` varies it
std::string recorded(std::uint64_t seed) { return testing::recorded_match(20, seed); }

json judged(const std::string& path, int jobs) {
  auto log = wire::LogReader::open(path);
  EXPECT_TRUE(log.ok());
  OracleOptions o;
  o.jobs = jobs;
  auto report = judge_recording(*log, o);
  EXPECT_TRUE(report.ok()) << report.error().message();
  return report.ok() ? *report : json();
}

TEST(Oracle, JudgesEachFieldPlayersDecisionAgainstRollOutsTheSameForAnyJobs) {
  const std::string path = recorded(7);
  const json one = judged(path, 1), two = judged(path, 2);
  ASSERT_EQ(one.dump(), two.dump()) << "the report depends on --jobs";
  ASSERT_EQ(one["teams"].size(), 2u);
  std::uint64_t decisions = 0;
  for (int t = 0; t < 2; ++t) {
    const json& team = one["teams"][t];
    decisions += team["decisions"].get<std::uint64_t>();
    EXPECT_LE(team["quickest"], team["decisions"]);
    EXPECT_LE(team["ties"], team["quickest"]);
    // the figures follow from the rows: recount them from the measured times
    std::uint64_t n = 0, quickest = 0;
    for (const json& row : one["samples"]) {
      if (row["team"] != t) continue;
      double best = INFINITY;
      for (const auto& [who, s] : row["measured_s"].items())
        if (!s.is_null()) best = std::min(best, s.get<double>());
      if (!std::isfinite(best)) continue;
      for (const auto& [who, named] : row["named"].items()) {
        EXPECT_TRUE(row["measured_s"].contains(who)) << "robot " << who << " decided but is not a field player";
        ++n;
        const std::string key = std::to_string(named.get<int>());
        quickest += row["measured_s"].contains(key) && !row["measured_s"][key].is_null() &&
                    row["measured_s"][key].get<double>() <= best + 0.05 + 1e-9;
      }
    }
    EXPECT_EQ(n, team["decisions"]);
    EXPECT_EQ(quickest, team["quickest"]);
  }
  EXPECT_GT(decisions, 20u) << "a 40 s match with free balls should have decisions to judge";
}

TEST(Oracle, NoRolledOutApproachIsQuickerThanPhysicsAllows) {
  // a robot closes on the ball at most at its top speed plus the ball's
  // speed at the start (passive contacts do not speed the ball up)
  const std::string path = recorded(7);
  const json report = judged(path, 2);
  auto log = wire::LogReader::open(path);
  ASSERT_TRUE(log.ok());
  std::map<std::uint64_t, v1::WorldFrame> frames;
  std::map<std::uint64_t, bool> wanted;
  for (const json& row : report["samples"]) wanted[row["cycle"].get<std::uint64_t>()] = true;
  v1::LogRecord r;
  while (log->next(r))
    if (r.has_world() && wanted.contains(r.world().frame().cycle())) frames[r.world().frame().cycle()] = r.world().frame();
  std::map<std::string, double> top_speed;
  for (const v1::RobotTypeParams& t : log->header().match().robot_types()) top_speed[t.name()] = t.max_speed_mps();
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::string> type_of;
  for (const v1::RobotInfo& ri : log->header().match().robots()) type_of[{ri.team(), ri.number()}] = ri.type();
  int checked = 0, distinct = 0;
  for (const json& row : report["samples"]) {
    const v1::WorldFrame& f = frames.at(row["cycle"].get<std::uint64_t>());
    const double bx = f.ball().position().x(), by = f.ball().position().y();
    const double ball_speed = std::hypot(f.ball().velocity().x(), f.ball().velocity().y());
    std::vector<double> finite;
    for (const auto& [who, s] : row["measured_s"].items()) {
      if (s.is_null()) continue;
      finite.push_back(s.get<double>());
      const std::uint32_t team = row["team"], number = static_cast<std::uint32_t>(std::stoi(who));
      for (const v1::RobotStateMsg& rs : f.robots()) {
        if (rs.team() != team || rs.number() != number) continue;
        const double gap_m = std::hypot(rs.pose().x() - bx, rs.pose().y() - by) - 0.6;  // the handler's reach
        const double floor_s = gap_m / (top_speed.at(type_of.at({team, number})) + ball_speed);
        EXPECT_GE(s.get<double>() + 0.05, floor_s) << "cycle " << row["cycle"] << " robot " << who;
        ++checked;
      }
    }
    distinct += finite.size() >= 2 && *std::max_element(finite.begin(), finite.end()) >
                                          *std::min_element(finite.begin(), finite.end()) + 0.5;
  }
  EXPECT_GT(checked, 20);
  EXPECT_GT(distinct, 3) << "the roll-outs should tell robots apart";
}

TEST(Oracle, ARecordingThatDoesNotReSimulateIsRefusedNamingWhy) {
  // the recording with every input of one robot left out diverges
  auto log = wire::LogReader::open(recorded(7));
  ASSERT_TRUE(log.ok());
  const std::string cut = (scratch() / "cut.mslog").string();
  {
    auto w = wire::LogWriter::create(cut, log->header());
    ASSERT_TRUE(w.ok());
    v1::LogRecord r;
    while (log->next(r))
      if (!(r.has_input() && r.input().team() == 0 && r.input().number() == 2)) (*w)->write(r);
    (*w)->close();
  }
  auto diverging = wire::LogReader::open(cut);
  ASSERT_TRUE(diverging.ok());
  const auto report = judge_recording(*diverging, {});
  ASSERT_FALSE(report.ok());
  EXPECT_NE(report.error().message().find("does not re-simulate"), std::string::npos) << report.error().message();
  EXPECT_NE(report.error().message().find("cycle"), std::string::npos) << report.error().message();
  // bad options are named before anything runs
  OracleOptions bad;
  bad.every_s = 0;
  EXPECT_FALSE(judge_recording(*diverging, bad).ok());
}

TEST(Oracle, EvalJoinsTheReportOfItsRecordingAndRefusesAnotherOne) {
  const std::string path = recorded(7);
  const json report = judged(path, 2);
  auto log = wire::LogReader::open(path);
  ASSERT_TRUE(log.ok());
  replay::MatchEvaluation e = replay::evaluate(*log);
  EXPECT_LT(e.teams[0].quickest_rate, 0) << "no report joined yet";
  ASSERT_FALSE(replay::add_oracle(e, report, replay::recording_identity(*log)).has_value());
  for (int t = 0; t < 2; ++t)
    if (report["teams"][t]["decisions"].get<int>() > 0) {
      EXPECT_DOUBLE_EQ(e.teams[t].quickest_rate, report["teams"][t]["quickest_rate"].get<double>());
    }
  EXPECT_NE(replay::to_text(e).find("chose the quickest"), std::string::npos);
  EXPECT_TRUE(replay::to_json(e)["teams"][0].contains("quickest_rate"));

  auto other = wire::LogReader::open(recorded(8));
  ASSERT_TRUE(other.ok());
  replay::MatchEvaluation e2 = replay::evaluate(*other);
  const auto refused = replay::add_oracle(e2, report, replay::recording_identity(*other));
  ASSERT_TRUE(refused.has_value());
  EXPECT_NE(refused->find("another recording"), std::string::npos) << *refused;
  const auto not_one = replay::add_oracle(e2, json{{"teams", 3}}, replay::recording_identity(*other));
  ASSERT_TRUE(not_one.has_value());
  EXPECT_NE(not_one->find("not an oracle report"), std::string::npos) << *not_one;
}

int run(const std::string& args, const fs::path& out) {
  const std::string cmd = std::string(MIDSIZE_BIN_DIR) + "/midsize-replay " + args + " > " + out.string() + " 2>&1";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string text_of(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(Oracle, TheReplayToolWritesTheReportBesideTheRecordingAndEvalReadsIt) {
  const fs::path dir = scratch() / "cli";
  fs::create_directories(dir);
  const fs::path log = dir / "match.mslog";
  fs::copy_file(recorded(7), log, fs::copy_options::overwrite_existing);
  const fs::path out = dir / "out.txt";
  ASSERT_EQ(run("oracle " + log.string() + " --jobs 2", out), 0) << text_of(out);
  EXPECT_NE(text_of(out).find("chose the quickest"), std::string::npos) << text_of(out);
  ASSERT_TRUE(fs::exists(dir / "match.oracle.json"));
  ASSERT_EQ(run("eval " + log.string() + " --json", out), 0) << text_of(out);
  const json e = json::parse(text_of(out));
  EXPECT_FALSE(e["teams"][0]["quickest_rate"].is_null() && e["teams"][1]["quickest_rate"].is_null());
  // a report of another recording, asked for by name: refused, exit 2, named
  const fs::path other = dir / "other.oracle.json";
  ASSERT_EQ(run("oracle " + recorded(8) + " --out " + other.string(), out), 0) << text_of(out);
  EXPECT_EQ(run("eval " + log.string() + " --oracle " + other.string(), out), 2);
  EXPECT_NE(text_of(out).find("another recording"), std::string::npos) << text_of(out);
  EXPECT_EQ(run("eval " + log.string() + " --oracle " + (dir / "missing.json").string(), out), 2);
  EXPECT_NE(text_of(out).find("missing.json"), std::string::npos) << text_of(out);
  EXPECT_EQ(run("oracle " + log.string() + " --every 0", out), 2) << text_of(out);
}

}  // namespace
}  // namespace midsize::experiments
