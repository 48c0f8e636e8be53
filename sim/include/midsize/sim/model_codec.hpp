#pragma once
/// The match model as bytes, exactly: every number keeps its bits, so a
/// simulation built from a decoded model runs identically to the original
/// (what a recording needs to be re-simulated). Tokens are not encoded.

#include <optional>
#include <string>
#include <string_view>

#include "midsize/sim/match_model.hpp"
#include "midsize/sim/result.hpp"

namespace midsize::sim {

std::string encode_model(const MatchModel& model);

/// The model, or the problem (truncated, unknown
/// version, values that break the model's invariants).
Result<MatchModel> decode_model(std::string_view bytes);

}  // namespace midsize::sim
