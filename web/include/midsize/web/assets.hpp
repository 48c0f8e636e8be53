#pragma once
/// The monitor's page (web/index.html, monitor.js, monitor.css), built into
/// the binary: nothing is read from disk or fetched when it is served.

#include "midsize/net/monitor.hpp"

namespace midsize::web {

/// The page's files by path: "/", "/index.html", "/monitor.js", "/monitor.css".
const net::Assets& assets();

}  // namespace midsize::web
