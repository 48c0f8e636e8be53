// Fuzz target: the match loader must refuse any text it cannot use with an
// error, and never crash, hang or leak.
#include <cstddef>
#include <cstdint>
#include <string>

#include "midsize/sim/match_loader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const midsize::sim::LoadResult r = midsize::sim::load_match_string(text);
  if (!r && r.error().reason.empty()) __builtin_trap();  // a refusal always says why
  return 0;
}
