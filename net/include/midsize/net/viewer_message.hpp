#pragma once
/// What a monitor page (or any WebSocket viewer) may send: the decoder of the
/// page-facing protocol (docs/monitor.md). Two kinds of JSON text message:
///
///   {"ack": 17}                                  frame 17 is drawn: the next may come
///   {"id": 3, "token": "…", "control": {...}}    a control request, answered by id
///
/// control is one of {"pause":true} {"resume":true} {"step":N} {"speed":X}
/// {"seek":T} {"place_ball":{"x":M,"y":M}}
/// {"place_robot":{"team":T,"number":N,"x":M,"y":M,"deg":D}} (metres, degrees).

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <variant>

#include "midsize/v1/midsize.pb.h"

namespace midsize::net {

/// The longest message a viewer may send, bytes; a longer one closes it (1009).
constexpr std::size_t kMaxViewerMessageBytes = 4096;

struct ViewerAck {
  std::uint64_t frame = 0;  // the sequence number of the frame drawn
};

struct ViewerControl {
  std::uint64_t id = 0;     // echoed in the reply
  std::string token;        // the control token ("" when none was given)
  v1::ControlRequest request;
};

/// Why a message was refused, in words naming the field.
struct ViewerMessageError {
  std::string reason;
};

using ViewerMessage = std::variant<ViewerAck, ViewerControl, ViewerMessageError>;

/// Decodes one text message; never throws. Anything but the forms above —
/// bad JSON, unknown keys, wrong types, non-finite or out-of-range numbers —
/// is a ViewerMessageError naming what is wrong.
ViewerMessage decode_viewer_message(std::string_view text);

}  // namespace midsize::net
