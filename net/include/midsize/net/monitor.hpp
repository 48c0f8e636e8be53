#pragma once
/// The web monitor's endpoint: an HTTP server (Boost.Beast) that serves one
/// static page and streams a match to it over a WebSocket (docs/monitor.md).
/// The match server and the replay player both run one; what they stream is
/// theirs to say (the hooks), how it travels is this class's:
///
/// - frames are "latest only": a viewer gets the newest frame when it has
///   acknowledged the last one it got ({"ack": seq}) and at most
///   `max_frames_per_s` a second, so a page draws at its own frame rate and a
///   match running far faster than real time is never slowed by it; a frame
///   is built (the `frame` hook) only when some viewer is ready for it;
/// - broadcast messages (events) reach every viewer in order; a viewer whose
///   unsent messages pass `max_queue_bytes` is dropped, like a slow observer;
/// - control requests are answered only with the control token; without it
///   the reply says why and the refusal is logged.
///
/// Concurrency: everything runs on the io_context's one thread, the owner's.

// Asio 1.74's headers use std::exchange without including <utility>.
#include <utility>

#include <boost/asio/io_context.hpp>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "midsize/net/ports.hpp"
#include "midsize/v1/midsize.pb.h"

namespace midsize::net {

struct MonitorOptions {
  std::string bind_address = "127.0.0.1";  // loopback unless asked otherwise
  std::uint16_t port = kDefaultMonitorPort;  // 0: the system picks a free one
  std::string control_token;                 // "": nobody may control
  std::size_t max_connections = 64;          // HTTP connections and viewers together
  std::size_t max_viewers = 32;              // WebSocket viewers
  std::size_t max_header_bytes = 8192;       // a request's header; more: 431
  std::size_t max_body_bytes = 1024;         // a request's body; more: 413
  std::size_t max_queue_bytes = 1u << 20;    // per viewer: bytes waiting to be written; more drops it
  std::size_t socket_send_buffer_bytes = 256 * 1024;  // per connection, the kernel's part of that wait
  double max_frames_per_s = 60.0;            // per viewer, at most
  double request_timeout_s = 10.0;           // wall seconds an HTTP request may take to arrive
};

/// One file of the page, by path ("/", "/monitor.js").
struct Asset {
  std::string_view content_type;
  std::string_view body;
};
using Assets = std::map<std::string, Asset, std::less<>>;

struct MonitorHooks {
  /// What a new viewer gets first: a JSON object (the match, the teams, the
  /// events so far, what may be controlled).
  std::function<std::string()> hello;
  /// The current frame's content: a JSON object, sent as the "data" of a
  /// {"type":"frame","seq":N,"unix_ms":T,"data":…} message (T: Unix time,
  /// ms, when frame_changed() said the frame came to be).
  std::function<std::string()> frame;
  /// A control request that came with the right token: ok and what happened, in words.
  std::function<std::pair<bool, std::string>(const v1::ControlRequest&)> control;
  /// A viewer came or went: how many there are now.
  std::function<void(std::size_t viewers)> viewers_changed;
};

struct MonitorStats {
  std::uint64_t http_requests = 0;       // answered, any status
  std::uint64_t http_refused = 0;        // answered with a 4xx or 5xx status
  std::uint64_t viewers = 0;             // WebSocket viewers accepted in all
  std::uint64_t viewers_dropped = 0;     // closed for a bad message or a full queue
  std::uint64_t frames_sent = 0;         // frame messages queued, over all viewers
  std::uint64_t frames_built = 0;        // times the frame hook ran
  std::uint64_t controls_done = 0;       // control requests with the token, answered ok
  std::uint64_t controls_refused = 0;    // without a valid token, or refused by the owner
};

class Monitor {
 public:
  Monitor(boost::asio::io_context& io, MonitorOptions options, const Assets& assets,
          MonitorHooks hooks);
  ~Monitor();
  Monitor(const Monitor&) = delete;
  Monitor& operator=(const Monitor&) = delete;

  /// Binds and listens; the problem in words (the port is busy, …) on failure.
  std::optional<std::string> listen();
  std::uint16_t port() const;
  /// "http://ADDRESS:PORT/" — never with a token in it.
  std::string url() const;
  /// A new frame exists: every viewer ready for one gets it (now, or when its rate allows).
  void frame_changed();
  /// A message (JSON text) for every viewer, after what they were sent before.
  void broadcast(std::string json);
  /// Stops listening and closes every connection; each viewer gets the
  /// latest frame first, acknowledged or not (a page shows how it ended).
  void close();
  std::size_t viewer_count() const;
  const MonitorStats& stats() const;

 private:
  struct Impl;
  std::shared_ptr<Impl> impl_;
};

}  // namespace midsize::net
