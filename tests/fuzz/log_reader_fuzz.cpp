// Fuzz target: any bytes as a match log. The reader must not crash, must
// account for every byte (records, skipped, or the truncated tail), and a
// log it accepts must summarize, evaluate, walk frame by frame and
// re-simulate without crashing.
#include <cstddef>
#include <cstdint>
#include <string>

#include "midsize/replay/analysis.hpp"
#include "midsize/replay/eval.hpp"
#include "midsize/replay/render.hpp"
#include "midsize/sim/model_codec.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace mr = midsize::replay;
  auto log =
      midsize::wire::LogReader::from_bytes(std::string(reinterpret_cast<const char*>(data), size));
  if (!log) {
    if (log.error().message().empty()) __builtin_trap();  // a refusal always says why
    return 0;
  }
  midsize::v1::LogRecord r;
  std::uint64_t n = 0;
  while (log->next(r)) ++n;
  if (n != log->report().records || log->report().end_offset > size) __builtin_trap();
  mr::summarize(*log);
  const mr::MatchEvaluation e = mr::evaluate(*log);
  mr::to_json(e).dump();
  mr::to_text(e);
  mr::FrameWalker walker(*log);
  midsize::v1::WorldFrame frame;
  mr::Reports reports;
  while (walker.next(frame, reports)) walker.detections();
  // re-simulate only small worlds: the point is the reader, not Box2D's speed
  const auto model = midsize::sim::decode_model(log->header().match_model());
  if (model && model->rates.steps_per_cycle() <= 10 && n < 200) mr::validate(*log);
  return 0;
}
