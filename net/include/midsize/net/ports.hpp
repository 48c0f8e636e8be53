#pragma once
// The ports midsize listens on unless told otherwise (docs/protocol.md,
// docs/monitor.md); a light header, for the options structs that name them.

#include <cstdint>

#include "midsize/cli/cli.hpp"

namespace midsize::net {

/// midsize-server's match port (what a client's --server defaults to).
inline constexpr std::uint16_t kDefaultServerPort = cli::kDefaultServerPort;
/// midsize-server's web monitor.
inline constexpr std::uint16_t kDefaultMonitorPort = 28780;
/// midsize-replay play's web monitor.
inline constexpr std::uint16_t kDefaultReplayMonitorPort = 28781;

}  // namespace midsize::net
