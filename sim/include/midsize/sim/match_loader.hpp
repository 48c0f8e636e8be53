#pragma once
/// Loads a match file (YAML, schema in docs/match-file.md) into a MatchModel.
/// A file that is malformed or inconsistent is refused whole, with the file,
/// the line and the reason.

#include <optional>
#include <string>

#include "midsize/sim/match_model.hpp"

namespace midsize::sim {

struct LoadError {
  std::string file;  // file the problem is in ("<string>" for in-memory text)
  int line = 0;      // 1-based; 0 when not tied to a line
  int column = 0;    // 1-based; 0 when not tied to a line
  std::string reason;
  /// "file:line:column: reason"
  std::string message() const;
};

struct LoadResult {
  std::optional<MatchModel> model;  // set on success
  std::optional<LoadError> error;   // set on failure
  explicit operator bool() const { return model.has_value(); }
};

struct LoadOptions {
  /// Folder with fields/ and robots/ presets; empty: $MIDSIZE_CONFIG_DIR, else the shipped config/.
  std::string config_dir;
};

LoadResult load_match_file(const std::string& path, const LoadOptions& options = {});
LoadResult load_match_string(const std::string& yaml_text, const LoadOptions& options = {});

/// The folder the loader takes presets from when LoadOptions::config_dir is empty.
std::string default_config_dir();

}  // namespace midsize::sim
