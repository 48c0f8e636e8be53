#pragma once
// What the chapters' sharded runs share (docs/experiments.md, "Shards,
// merge, resume"): the fingerprint of a run's set-up and build, and the
// check that a set of shard directories is every shard of one run.

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "midsize/sim/result.hpp"

namespace midsize::experiments::detail {

/// FNV-1a, 64 bits: fingerprints, and which shard owns a unit (fnv(key) % n).
inline std::uint64_t fnv(std::string_view bytes, std::uint64_t h = 0xcbf29ce484222325ULL) {
  for (unsigned char c : bytes) h = (h ^ c) * 0x100000001b3ULL;
  return h;
}

std::string hex(std::uint64_t v);
std::string file_bytes(const std::filesystem::path& path);

/// Everything that decides a unit's result: the options as JSON (not
/// --jobs, not the output), this program (any change of the code), and
/// the config's match files and models (`config_dir`, "" = the shipped one).
std::string run_fingerprint(const std::string& options_json, const std::string& config_dir);

/// The shard a unit belongs to, 1-based.
inline int owner_of(const std::string& key, int shard_count) {
  return static_cast<int>(fnv(key) % static_cast<std::uint64_t>(shard_count)) + 1;
}

/// The manifests (shard.json) of `dirs`, by shard number 1..n, once each
/// checked to be every finished shard of one run of `chapter` ("ch4",
/// "ch7"): refused, naming the directory and the problem, otherwise.
Result<std::vector<nlohmann::json>> read_shards(const std::vector<std::string>& dirs, const std::string& chapter,
                                                std::vector<std::string>& dirs_by_shard);

/// A run's finished units, OUT/units.jsonl: a header naming the run (its
/// format and fingerprint, the shard), then one unit a line, flushed as it
/// finishes. Killed, a run resumes from the whole lines; a file of another
/// set-up or build is started afresh.
class UnitStore {
 public:
  struct Opened {
    std::vector<nlohmann::json> lines;  // the units kept, in file order
    bool other_run = false;             // the file named another run: started afresh
  };
  /// Reads what `path` keeps for the run `header` names — each whole line
  /// with a "key" that `usable` accepts (e.g. its files are all there); a
  /// last line cut off mid-write, and what follows an unreadable line, are
  /// dropped — rewrites the file with those alone, and appends from then on.
  Result<Opened> open(const std::filesystem::path& path, const nlohmann::json& header,
                      const std::function<bool(const nlohmann::json&)>& usable = {});
  /// Appends a finished unit's line and flushes it; from any thread.
  Result<bool> append(const nlohmann::json& line);

 private:
  std::filesystem::path path_;
  std::ofstream out_;
  std::mutex mutex_;
};

/// The unit lines of a finished shard's units.jsonl (after its header), or
/// the problem naming the directory.
Result<std::vector<nlohmann::json>> read_units(const std::string& dir);

/// The chapter a shard directory belongs to ("" when it holds no shard.json).
std::string chapter_of_shard(const std::string& dir);

}  // namespace midsize::experiments::detail
