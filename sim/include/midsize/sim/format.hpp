#pragma once
// Numbers in texts for people (events, logs, refusals): "245 s", "0.5 s",
// never "245.000000 s".

#include <cmath>
#include <cstdio>
#include <string>

namespace midsize::sim {

/// `value` with at most `max_decimals` places and no trailing zeros: 245, 0.5, 1.25, -3.
inline std::string format_number(double value, int max_decimals = 3) {
  if (!std::isfinite(value)) return value != value ? "nan" : (value > 0 ? "inf" : "-inf");
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", max_decimals, value);
  std::string text = buf;
  if (text.find('.') != std::string::npos) {
    while (text.back() == '0') text.pop_back();
    if (text.back() == '.') text.pop_back();
  }
  if (text == "-0") text = "0";
  return text;
}

}  // namespace midsize::sim
