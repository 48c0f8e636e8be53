// Fuzz target: what a RefBox team client sends — any bytes, in any chunking —
// goes through the NUL splitter and the world-state check without crashing;
// no message over the limit is handed out, and every refusal names a reason.
#include <cstddef>
#include <cstdint>
#include <string>

#include "midsize/referee/refbox.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  namespace refbox = midsize::referee::refbox;
  refbox::MessageSplitter splitter;
  const std::size_t chunk = 1 + data[0] % 128;  // first byte picks the chunk size
  std::string message;
  for (std::size_t at = 1; at < size; at += chunk) {
    const std::size_t n = at + chunk <= size ? chunk : size - at;
    splitter.feed(reinterpret_cast<const char*>(data + at), n);
    for (;;) {
      const auto status = splitter.next(message);
      if (status == refbox::MessageSplitter::Status::kTooLong) return 0;  // the client is dropped
      if (status == refbox::MessageSplitter::Status::kNeedMore) break;
      if (message.size() > refbox::kMaxMessageBytes) __builtin_trap();
      const auto refusal = refbox::check_worldstate(message);
      if (refusal && refusal->empty()) __builtin_trap();
    }
  }
  return 0;
}
