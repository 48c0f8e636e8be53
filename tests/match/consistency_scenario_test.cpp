// The three ways of running a match give one match: a served match (a real
// midsize-server and eight bot processes over loopback, sync mode, a radio
// of quality 0.7 with jitter), played twice, the same match in-process (the
// same bots on server::InProcessMatch) and the re-simulation of each
// recording produce identical logs: every world hash, every percept a robot
// was sent (with the radio messages it lists) and every input applied. They can only agree because all three
// run a match::MatchCore that applies robot inputs in robot-id order: over
// TCP the commands of a cycle arrive in any order, and the radio draws its
// losses as the sends are applied.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "child_process.hpp"
#include "midsize/agents/match.hpp"
#include "midsize/replay/analysis.hpp"
#include "midsize/sim/match_loader.hpp"
#include "midsize/wire/log.hpp"

namespace mt = midsize::test;
namespace v1 = midsize::v1;

namespace {

const std::string kBin = MIDSIZE_BIN_DIR;

std::string temp_dir(const std::string& name) {
  const auto d = std::filesystem::temp_directory_path() /
                 ("midsize_consistency_" + std::to_string(::getpid()) + name);
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d.string();
}

/// The default match with a lossy, jittery radio and short halves.
std::string write_match_file(const std::string& dir) {
  std::ifstream in(midsize::sim::default_config_dir() + "/matches/mixed-vs-agilo.yaml");
  std::string yaml((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto set = [&](const std::string& from, const std::string& to) {
    const auto at = yaml.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    yaml.replace(at, from.size(), to);
  };
  set("quality: 1.0", "quality: 0.7\n  latency_jitter_s: 0.03");
  set("half_duration_s: 120", "half_duration_s: 12");
  set("half_time_break_s: 5", "half_time_break_s: 1");
  const std::string path = dir + "/lossy.yaml";
  std::ofstream(path) << yaml;
  return path;
}

struct Recorded {
  std::vector<std::pair<std::uint64_t, std::uint64_t>> hashes;  // cycle, world hash
  std::vector<std::string> percepts;  // each PerceptRecord with its cycle, serialized
  std::vector<std::string> inputs;    // each InputRecord with its cycle, serialized
  std::uint64_t radio_lost = 0;       // both teams, at the end
  std::uint64_t radio_messages_delivered = 0;  // in the percepts
  midsize::replay::ValidationResult resimulated;
  std::vector<std::string> not_reproducible;  // the log's reasons (none in a sync match)
};

Recorded read(const std::string& path) {
  Recorded r;
  auto log = midsize::wire::LogReader::open(path);
  EXPECT_TRUE(log) << log.error().message();
  if (!log) return r;
  v1::LogRecord rec;
  std::uint64_t lost[2] = {0, 0};
  while (log->next(rec)) {
    if (rec.has_world()) r.hashes.emplace_back(rec.world().frame().cycle(), rec.world().hash());
    if (rec.has_percept()) {
      r.percepts.push_back(std::to_string(rec.cycle()) + ":" + rec.percept().SerializeAsString());
      r.radio_messages_delivered += static_cast<std::uint64_t>(rec.percept().percept().radio_size());
    }
    if (rec.has_input()) {
      r.inputs.push_back(std::to_string(rec.cycle()) + ":" + rec.input().SerializeAsString());
    }
    if (rec.has_radio() && rec.radio().team() < 2) lost[rec.radio().team()] = rec.radio().lost();
  }
  r.radio_lost = lost[0] + lost[1];
  r.resimulated = midsize::replay::validate(*log);
  r.not_reproducible = midsize::replay::summarize(*log).not_reproducible;
  return r;
}

/// Plays the match with a real server and bot processes; its log.
Recorded play_served(const std::string& match_file, const std::string& dir) {
  mt::ChildProcess served({kBin + "/midsize-match", "--config", match_file, "--record-dir", dir},
                          dir + ".err");
  EXPECT_EQ(served.wait_exit(std::chrono::seconds(300)), 0) << served.stderr_text();
  const std::string out = served.first_line() + served.rest_of_stdout();
  const auto at = out.find("log: ");
  EXPECT_NE(at, std::string::npos) << out;
  if (at == std::string::npos) return {};
  return read(out.substr(at + 5, out.find('\n', at) - at - 5));
}

/// Every per-cycle hash, every percept and every input of two logs, in order.
void expect_same_logs(const Recorded& a, const Recorded& b, const std::string& what) {
  ASSERT_EQ(a.hashes.size(), b.hashes.size()) << what;
  for (std::size_t k = 0; k < a.hashes.size(); ++k) {
    ASSERT_EQ(a.hashes[k], b.hashes[k]) << what << " differ at world record " << k;
  }
  ASSERT_EQ(a.percepts.size(), b.percepts.size()) << what;
  for (std::size_t k = 0; k < a.percepts.size(); ++k) {
    ASSERT_EQ(a.percepts[k], b.percepts[k]) << what << " differ at percept record " << k;
  }
  ASSERT_EQ(a.inputs.size(), b.inputs.size()) << what;
  for (std::size_t k = 0; k < a.inputs.size(); ++k) {
    ASSERT_EQ(a.inputs[k], b.inputs[k]) << what << " differ at input record " << k;
  }
  EXPECT_EQ(a.radio_lost, b.radio_lost) << what;
}

}  // namespace

TEST(MatchCore, ServedTwiceInProcessAndResimulatedMatchesAgree) {
  const std::string dir = temp_dir("agree");
  const std::string match_file = write_match_file(dir);

  const Recorded a = play_served(match_file, dir + "/served_1");
  const Recorded b = play_served(match_file, dir + "/served_2");

  const midsize::sim::LoadResult loaded = midsize::sim::load_match_file(match_file);
  ASSERT_TRUE(loaded) << loaded.error().message();
  midsize::agents::InProcessOptions options;
  options.record_dir = dir + "/in_process";
  const midsize::agents::InProcessResult in_process =
      midsize::agents::play_in_process(*loaded, options);
  const Recorded c = read(in_process.log_path);

  ASSERT_GT(a.hashes.size(), 400u);  // the whole match: two halves of 12 s at 20 Hz
  EXPECT_GT(a.percepts.size(), 8 * 400u);
  EXPECT_GT(a.radio_lost, 0u) << "the radio lost nothing: the test would not see its draws";
  EXPECT_GT(a.radio_messages_delivered, 1000u) << "the percepts list few radio messages";
  expect_same_logs(a, b, "two served runs");
  expect_same_logs(a, c, "served and in-process");
  for (const Recorded* r : {&a, &b, &c}) {
    EXPECT_TRUE(r->resimulated.identical) << r->resimulated.message;
    EXPECT_EQ(r->resimulated.cycles_checked, r->hashes.size());
    EXPECT_TRUE(r->not_reproducible.empty()) << r->not_reproducible.front();
  }
  if (!HasFailure()) std::filesystem::remove_all(dir);  // kept to look at when it failed
}
