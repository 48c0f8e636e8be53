// Fuzz target: the match loader must refuse any text it cannot use with an
// error, and never crash, hang or leak.
#include <cstddef>
#include <cstdint>
#include <string>

#include "midsize/sim/match_loader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const midsize::sim::LoadResult r = midsize::sim::load_match_string(text);
  if (!r.model && !r.error) __builtin_trap();  // one of the two, always
  if (r.error && r.error->reason.empty()) __builtin_trap();
  return 0;
}
