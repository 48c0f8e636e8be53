#pragma once
/// Loads a match file (YAML, schema in docs/match-file.md) into a MatchModel.
/// A file that is malformed or inconsistent is refused whole, with the file,
/// the line and the reason.

#include <optional>
#include <string>

#include "midsize/sim/match_model.hpp"
#include "midsize/sim/result.hpp"

namespace midsize::sim {

/// The model, or what is wrong and where ("<string>" is the file of in-memory text).
using LoadResult = Result<MatchModel>;

struct LoadOptions {
  /// Folder with fields/ and robots/ presets; empty: $MIDSIZE_CONFIG_DIR, else the shipped config/.
  std::string config_dir;
};

LoadResult load_match_file(const std::string& path, const LoadOptions& options = {});
LoadResult load_match_string(const std::string& yaml_text, const LoadOptions& options = {});

/// The folder the loader takes presets from when LoadOptions::config_dir is
/// empty: $MIDSIZE_CONFIG_DIR; else, for an installed program, the config
/// next to it (PREFIX/share/midsize/config); else the source tree's config/.
std::string default_config_dir();

}  // namespace midsize::sim
