#pragma once
// A short match of the real bots (the default match file, halves of
// `half_s`), played in-process and recorded into a directory of this
// process's own (ctest runs the tests of a file side by side); one
// recording per (half, seed) for the whole test program.

#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <utility>

#include <gtest/gtest.h>

#include "midsize/agents/match.hpp"
#include "midsize/sim/match_loader.hpp"

namespace midsize::experiments::testing {

inline std::string recorded_match(double half_s, std::uint64_t seed = 0 /* the match file's */) {
  static std::map<std::pair<double, std::uint64_t>, std::string> paths;
  if (const auto it = paths.find({half_s, seed}); it != paths.end()) return it->second;
  sim::LoadResult m = sim::load_match_file(sim::default_config_dir() + "/matches/mixed-vs-agilo.yaml");
  EXPECT_TRUE(m.ok());
  sim::MatchModel model = *m;
  if (seed != 0) model.seed = seed;
  model.referee.half_duration_s = half_s;
  model.duration_s = 2 * half_s + model.referee.half_time_break_s + 1;
  agents::InProcessOptions o;
  o.record_dir = (std::filesystem::temp_directory_path() /
                  ("midsize-recorded-" + std::to_string(::getpid()) + "-" + std::to_string(paths.size())))
                     .string();
  std::filesystem::remove_all(o.record_dir);
  std::filesystem::create_directories(o.record_dir);
  return paths[{half_s, seed}] = agents::play_in_process(model, o).log_path;
}

}  // namespace midsize::experiments::testing
