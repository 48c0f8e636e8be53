// Fuzz target: whatever a page (or anyone on the monitor's WebSocket) sends
// as one text message goes through the decoder without crashing; it is an
// ack, a control request whose numbers are finite and in range, or a
// refusal that names a reason.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "midsize/net/viewer_message.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace net = midsize::net;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const net::ViewerMessage m = net::decode_viewer_message(text);
  if (const auto* bad = std::get_if<net::ViewerMessageError>(&m)) {
    if (bad->reason.empty()) __builtin_trap();
    return 0;
  }
  if (size > net::kMaxViewerMessageBytes) __builtin_trap();  // over the limit is never decoded
  if (const auto* c = std::get_if<net::ViewerControl>(&m)) {
    const auto& r = c->request;
    if (r.request_case() == midsize::v1::ControlRequest::REQUEST_NOT_SET) __builtin_trap();
    if (r.has_step_cycles() && (r.step_cycles() < 1 || r.step_cycles() > 100000)) __builtin_trap();
    if (r.has_speed() && !std::isfinite(r.speed())) __builtin_trap();
    if (r.has_seek_s() && !std::isfinite(r.seek_s())) __builtin_trap();
    if (r.has_place_ball() && (!std::isfinite(r.place_ball().position().x()) ||
                               !std::isfinite(r.place_ball().position().y()))) {
      __builtin_trap();
    }
    if (r.has_place_robot() && (r.place_robot().team() > 1 || !std::isfinite(r.place_robot().pose().theta()))) {
      __builtin_trap();
    }
  }
  return 0;
}
