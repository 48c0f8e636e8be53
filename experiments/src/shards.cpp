#include "detail/shards.hpp"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "midsize/models/dataset.hpp"
#include "midsize/sim/match_loader.hpp"

namespace midsize::experiments::detail {

namespace fs = std::filesystem;
using nlohmann::json;

std::string hex(std::uint64_t v) {
  char buf[20];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

std::string file_bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string run_fingerprint(const std::string& options_json, const std::string& config_dir) {
  std::uint64_t h = fnv(options_json);
  h = fnv(file_bytes("/proc/self/exe"), h);
  const fs::path config = config_dir.empty() ? fs::path(sim::default_config_dir()) : fs::path(config_dir);
  std::vector<fs::path> files;
  for (const char* dir : {"matches", "models"}) {
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(config / dir, ec))
      if (e.is_regular_file()) files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  for (const fs::path& f : files) h = fnv(f.filename().string() + "\n" + file_bytes(f), h);
  return hex(h);
}

Result<std::vector<json>> read_shards(const std::vector<std::string>& dirs, const std::string& chapter,
                                      std::vector<std::string>& dirs_by_shard) {
  if (dirs.empty()) return Error{"no shard directories to merge"};
  const std::string format = "midsize-" + chapter + "-shard";
  std::vector<json> manifests;
  for (const std::string& dir : dirs) {
    auto text = models::read_text_file((fs::path(dir) / "shard.json").string());
    if (!text)
      return Error{"not a finished shard of a " + chapter + " run (no shard.json: run it, or run it again to resume)", dir};
    json m = json::parse(*text, nullptr, false);
    if (m.is_discarded() || m.value("format", "") != format || !m.value("complete", false))
      return Error{"not a finished shard of a " + chapter + " run (shard.json unreadable or unfinished)", dir};
    manifests.push_back(std::move(m));
  }
  const int n = manifests.front()["of"];
  std::vector<json> by_shard(static_cast<std::size_t>(n));
  dirs_by_shard.assign(static_cast<std::size_t>(n), "");
  for (std::size_t k = 0; k < manifests.size(); ++k) {
    const json& m = manifests[k];
    if (m["fingerprint"] != manifests.front()["fingerprint"])
      return Error{"a shard of another run: its set-up or build differs from " + dirs.front() + "'s", dirs[k]};
    if (m["of"].get<int>() != n)
      return Error{"a shard of " + std::to_string(m["of"].get<int>()) + ", the others are of " + std::to_string(n), dirs[k]};
    const int i = m["shard"];
    if (i < 1 || i > n) return Error{"shard " + std::to_string(i) + "/" + std::to_string(n) + " does not exist", dirs[k]};
    std::string& owner = dirs_by_shard[static_cast<std::size_t>(i - 1)];
    if (!owner.empty())
      return Error{"shard " + std::to_string(i) + "/" + std::to_string(n) + " given twice (also " + owner + ")", dirs[k]};
    owner = dirs[k];
    by_shard[static_cast<std::size_t>(i - 1)] = m;
  }
  for (int i = 1; i <= n; ++i)
    if (dirs_by_shard[static_cast<std::size_t>(i - 1)].empty())
      return Error{"shard " + std::to_string(i) + "/" + std::to_string(n) + " is missing: the merge needs all " + std::to_string(n)};
  return by_shard;
}

Result<UnitStore::Opened> UnitStore::open(const fs::path& path, const json& header,
                                          const std::function<bool(const json&)>& usable) {
  Opened out;
  std::string kept = header.dump() + "\n";
  {
    std::ifstream in(path, std::ios::binary);
    std::string line;
    if (in && std::getline(in, line)) {
      const json h = json::parse(line, nullptr, false);
      out.other_run = h.is_discarded() || h != header;
      while (!out.other_run && std::getline(in, line)) {
        if (in.eof()) break;  // a last line without its newline was cut off mid-write
        json u = json::parse(line, nullptr, false);
        if (u.is_discarded() || !u.contains("key")) break;
        if (usable && !usable(u)) continue;
        kept += line + "\n";
        out.lines.push_back(std::move(u));
      }
    }
  }
  // rewritten whole (through a rename) without a torn tail, then appended to
  if (auto ok = models::write_text_file(path.string(), kept); !ok) return ok.error();
  path_ = path;
  out_.open(path, std::ios::binary | std::ios::app);
  if (!out_) return Error{"cannot append to units.jsonl", path.string()};
  return out;
}

Result<bool> UnitStore::append(const json& line) {
  const std::lock_guard<std::mutex> lock(mutex_);
  out_ << line.dump() << '\n';
  out_.flush();
  if (!out_) return Error{"cannot append to units.jsonl", path_.string()};
  return true;
}

Result<std::vector<json>> read_units(const std::string& dir) {
  std::ifstream in(fs::path(dir) / "units.jsonl", std::ios::binary);
  if (!in) return Error{"a finished shard without units.jsonl", dir};
  std::vector<json> units;
  std::string line;
  std::getline(in, line);  // the header: the manifest has vouched for it
  while (std::getline(in, line)) {
    json u = json::parse(line, nullptr, false);
    if (u.is_discarded() || !u.contains("key")) return Error{"an unreadable line in units.jsonl", dir};
    units.push_back(std::move(u));
  }
  return units;
}

std::string chapter_of_shard(const std::string& dir) {
  auto text = models::read_text_file((fs::path(dir) / "shard.json").string());
  if (!text) return "";
  const json m = json::parse(*text, nullptr, false);
  if (m.is_discarded()) return "";
  const std::string format = m.value("format", "");
  if (format == "midsize-ch4-shard") return "ch4";
  if (format == "midsize-ch7-shard") return "ch7";
  return "";
}

}  // namespace midsize::experiments::detail
