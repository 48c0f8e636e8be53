#pragma once
// Benchmark suites of midsize-bench. Each returns one JSON object that
// echoes its settings and reports medians.

#include <nlohmann/json.hpp>
#include <string>

namespace midsize::bench {

struct SimSuiteSettings {
  std::string match_file;  // match to run (field, robots, rates come from it)
  double sim_seconds = 300.0;
  int runs = 5;
};

nlohmann::json run_sim_suite(const SimSuiteSettings& settings);

}  // namespace midsize::bench
