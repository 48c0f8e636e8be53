// The layering check: every #include "midsize/…" of every library source
// (<folder>/src, <folder>/include) must be allowed by the table in
// docs/architecture.md. The table is the data this test reads, so the
// document and the check cannot disagree. Programs (*/app, bench, tests,
// examples) may include any library and are not read.
//
// With arguments it checks that tree instead of the project's (the suite
// runs it once on a copy with a wrong include, which must fail):
//   midsize_layering_tests --gtest_filter=... -- SOURCE_DIR
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

std::string g_source_dir = MIDSIZE_SOURCE_DIR;

struct Table {
  std::vector<std::string> order;                     // libraries, top row first
  std::map<std::string, std::set<std::string>> may;   // library -> libraries it may include
  std::string error;                                  // why the table could not be read
};

/// The rows between the two layering-table markers of docs/architecture.md.
Table read_table(const fs::path& doc) {
  Table t;
  std::ifstream in(doc);
  if (!in) {
    t.error = "cannot read " + doc.string();
    return t;
  }
  bool inside = false;
  const std::regex row(R"(^\|\s*`([a-z_]+)`\s*\|([^|]*)\|)");
  const std::regex name("`([a-z_]+)`");
  for (std::string line; std::getline(in, line);) {
    if (line.find("<!-- layering table") != std::string::npos) {
      inside = true;
      continue;
    }
    if (line.find("<!-- end of layering table") != std::string::npos) break;
    std::smatch m;
    if (!inside || !std::regex_search(line, m, row)) continue;
    const std::string lib = m[1];
    const std::string allowed = m[2];
    t.order.push_back(lib);
    auto& set = t.may[lib];
    for (auto it = std::sregex_iterator(allowed.begin(), allowed.end(), name);
         it != std::sregex_iterator(); ++it) {
      set.insert((*it)[1]);
    }
  }
  if (t.order.empty()) t.error = "no layering table rows in " + doc.string();
  return t;
}

/// The library an include path belongs to: midsize/v1 is proto's generated
/// schema, midsize/<folder>/… the folder's (sim/testing is part of sim).
std::string library_of(const std::string& include) {
  const std::string rest = include.substr(std::string("midsize/").size());
  const std::string first = rest.substr(0, rest.find('/'));
  return first == "v1" ? "proto" : first;
}

/// Every violation, as "file:line: what".
std::vector<std::string> violations(const fs::path& root, const Table& table) {
  std::vector<std::string> out;
  const std::regex include_line(R"(^\s*#\s*include\s*\"(midsize/[^\"]+)\")");
  for (const std::string& lib : table.order) {
    for (const char* part : {"src", "include", "testing/src", "testing/include"}) {
      const fs::path dir = root / lib / part;
      if (!fs::exists(dir)) continue;
      for (const auto& entry : fs::recursive_directory_iterator(dir)) {
        const std::string ext = entry.path().extension().string();
        if (!entry.is_regular_file() || (ext != ".cpp" && ext != ".hpp" && ext != ".h")) continue;
        std::ifstream in(entry.path());
        int number = 0;
        for (std::string line; std::getline(in, line);) {
          ++number;
          std::smatch m;
          if (!std::regex_search(line, m, include_line)) continue;
          const std::string used = library_of(m[1]);
          if (used == lib || table.may.at(lib).count(used)) continue;
          std::ostringstream why;
          why << fs::relative(entry.path(), root).string() << ":" << number << ": " << lib
              << " includes \"" << m[1] << "\" of " << used << ", which "
              << (table.may.count(used) ? "the table does not allow"
                                        : "is no library in the table");
          out.push_back(why.str());
        }
      }
    }
  }
  return out;
}

}  // namespace

TEST(Layering, TheTableIsAStrictOrder) {
  const Table t = read_table(fs::path(g_source_dir) / "docs" / "architecture.md");
  ASSERT_TRUE(t.error.empty()) << t.error;
  // each library may include only libraries in rows above its own: no cycle
  std::set<std::string> above;
  for (const std::string& lib : t.order) {
    for (const std::string& used : t.may.at(lib)) {
      EXPECT_TRUE(above.count(used)) << lib << " may include " << used
                                     << ", which is not above it in the table";
    }
    above.insert(lib);
  }
  // every library folder of the project has its row
  for (const auto& entry : fs::directory_iterator(g_source_dir)) {
    if (entry.is_directory() && fs::exists(entry.path() / "CMakeLists.txt") &&
        fs::exists(entry.path() / "include" / "midsize")) {
      EXPECT_TRUE(t.may.count(entry.path().filename().string()))
          << entry.path().filename() << " has no row in the layering table";
    }
  }
}

TEST(Layering, NoLibraryIncludesOneItMayNot) {
  const Table t = read_table(fs::path(g_source_dir) / "docs" / "architecture.md");
  ASSERT_TRUE(t.error.empty()) << t.error;
  const std::vector<std::string> bad = violations(g_source_dir, t);
  std::string all;
  for (const std::string& v : bad) all += v + "\n";
  EXPECT_TRUE(bad.empty()) << bad.size() << " includes against docs/architecture.md:\n" << all;
}

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  if (argc > 1) g_source_dir = argv[1];
  return RUN_ALL_TESTS();
}
