#pragma once
// The consistency rules of a field and a robot type, shared by the match
// loader (which names the file and line) and the model decoder of recordings.

#include <optional>
#include <string>

#include "midsize/sim/match_model.hpp"

namespace midsize::sim::detail {

/// The first rule the field breaks, in words; nullopt when it is consistent.
std::optional<std::string> field_problem(const FieldDef& f);
/// The same for a robot type (its name is not part of the words).
std::optional<std::string> robot_type_problem(const RobotTypeDef& t);

}  // namespace midsize::sim::detail
