#pragma once
// Runs a WEKA 3.6 classifier (Debian's weka.jar, with Java) on ARFF files
// written from midsize datasets and reads its test-set figures.
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>
#include <unistd.h>

#include "midsize/models/dataset.hpp"

#ifndef MIDSIZE_WEKA_JAR
#define MIDSIZE_WEKA_JAR "/usr/share/java/weka.jar"
#endif

namespace midsize::test {

struct WekaResult {
  bool ok = false;
  std::string output;  // what WEKA printed, or why it could not run
  double mae = 0;       // numeric target: the test set's mean absolute error
  double accuracy = 0;  // nominal target: the test set's share correct
};

inline WekaResult run_weka(const std::string& classifier, const models::Dataset& train,
                           const models::Dataset& test, const std::string& name,
                           const std::string& options = {}) {
  WekaResult r;
  if (!std::filesystem::exists(MIDSIZE_WEKA_JAR)) {
    r.output = std::string(MIDSIZE_WEKA_JAR) + " is missing: run scripts/bootstrap (Debian's weka)";
    return r;
  }
  const auto dir = std::filesystem::temp_directory_path() / ("midsize-weka-" + name + "-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string train_path = (dir / "train.arff").string(), test_path = (dir / "test.arff").string();
  std::ofstream(train_path) << models::to_arff(train);
  std::ofstream(test_path) << models::to_arff(test);
  const std::string command = "java -Xmx2g -cp " + std::string(MIDSIZE_WEKA_JAR) + " " + classifier +
                              " " + options + " -t " + train_path + " -T " + test_path + " 2>&1";
  FILE* pipe = ::popen(command.c_str(), "r");
  if (!pipe) {
    r.output = "cannot run: " + command;
    return r;
  }
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), buf.size(), pipe)) r.output += buf.data();
  const int status = ::pclose(pipe);
  if (status != 0) {
    r.output = "WEKA failed (is Java installed? run scripts/bootstrap): " + command + "\n" + r.output;
    return r;
  }
  const auto at = r.output.find("Error on test data");
  if (at == std::string::npos) return r;
  const std::string section = r.output.substr(at);
  std::smatch m;
  if (std::regex_search(section, m, std::regex(R"(Mean absolute error\s+([0-9.eE+-]+))")))
    r.mae = std::stod(m[1]);
  if (std::regex_search(section, m, std::regex(R"(Correctly Classified Instances\s+\d+\s+([0-9.]+)\s*%)")))
    r.accuracy = std::stod(m[1]) / 100;
  r.ok = true;
  return r;
}

}  // namespace midsize::test
