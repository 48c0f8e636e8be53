#include "midsize/net/monitor.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cctype>
#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <cstdio>
#include <deque>
#include <nlohmann/json.hpp>
#include <vector>

#include "midsize/net/listen.hpp"
#include "midsize/net/viewer_message.hpp"

namespace midsize::net {
namespace {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;
using Clock = std::chrono::steady_clock;

Clock::duration seconds(double s) {
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
}

/// RFC 6455: the key is 16 random bytes in base64 — 22 characters and "==".
/// (Beast takes any short string; a client that sends one is broken.)
bool valid_websocket_key(beast::string_view key) {
  if (key.size() != 24 || key.substr(22) != "==") return false;
  for (std::size_t i = 0; i < 22; ++i) {
    const char c = key[i];
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '+' && c != '/') return false;
  }
  return true;
}

/// A close reason fits a control frame (123 bytes).
std::string close_reason(std::string why) {
  if (why.size() > 120) why.resize(120);
  return why;
}

/// Unix time in milliseconds, to the microsecond: pages and tools on this
/// machine measure the stream's latency against it.
double unix_ms() {
  return std::chrono::duration<double, std::milli>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace

struct Monitor::Impl : std::enable_shared_from_this<Monitor::Impl> {
  class Connection;
  class Viewer;

  Impl(asio::io_context& io_, MonitorOptions o, const Assets& a, MonitorHooks h)
      : io(io_), opt(std::move(o)), assets(a), hooks(std::move(h)), acceptor(io_), frame_timer(io_) {
    frame_interval = seconds(1.0 / std::max(opt.max_frames_per_s, 0.1));
  }

  std::optional<std::string> listen() {
    if (auto err = listen_on(acceptor, opt.bind_address, opt.port)) return err;
    bound_port = acceptor.local_endpoint().port();
    accept();
    return std::nullopt;
  }

  void accept() {
    acceptor.async_accept([weak = weak_from_this()](boost::system::error_code ec, tcp::socket s) {
      const auto self = weak.lock();
      if (!self || ec == asio::error::operation_aborted || !self->acceptor.is_open()) return;
      if (!ec) self->on_accepted(std::move(s));
      self->accept();
    });
  }

  void on_accepted(tcp::socket s);
  void frame_changed();
  void offer_frame(Viewer& v, Clock::time_point now);
  void arm_frame_timer(Clock::time_point at);
  /// The frame to send: the one built last if it is the current one, or
  /// (unless `latest`) younger than half a frame interval; else built now.
  const std::shared_ptr<const std::string>& current_frame(Clock::time_point now, bool latest);
  void broadcast(std::string json);
  void close();

  asio::io_context& io;
  MonitorOptions opt;
  const Assets& assets;
  MonitorHooks hooks;
  tcp::acceptor acceptor;
  asio::steady_timer frame_timer;
  std::optional<Clock::time_point> frame_timer_at;
  Clock::duration frame_interval{};
  std::uint16_t bound_port = 0;
  std::size_t connections = 0;  // HTTP connections and viewers alive
  std::vector<std::shared_ptr<Viewer>> viewers;
  std::uint64_t seq = 1;        // the current frame's number; there is always one
  double changed_unix_ms = 0;   // when the current frame came to be
  std::uint64_t built_seq = 0;  // the frame `built` holds
  Clock::time_point built_at{};
  std::shared_ptr<const std::string> built;
  MonitorStats stats;
  bool closed = false;
};

// --- a viewer: one WebSocket ------------------------------------------------------

class Monitor::Impl::Viewer : public std::enable_shared_from_this<Viewer> {
 public:
  Viewer(std::shared_ptr<Impl> m, beast::tcp_stream stream, std::string peer)
      : m_(std::move(m)), ws_(std::move(stream)), peer_(std::move(peer)) {}
  ~Viewer() { --m_->connections; }

  void accept(http::request<http::string_body> req) {
    req_ = std::move(req);
    beast::get_lowest_layer(ws_).expires_never();
    websocket::stream_base::timeout t{};
    t.handshake_timeout = seconds(m_->opt.request_timeout_s);
    t.idle_timeout = websocket::stream_base::none();
    t.keep_alive_pings = false;
    ws_.set_option(t);
    // Beast's own limit is far above ours: a message over ours is read whole and
    // refused with a clean close (1009); one over Beast's is cut off at the socket
    ws_.read_message_max(16 * kMaxViewerMessageBytes);
    ws_.set_option(websocket::stream_base::decorator([](websocket::response_type& res) {
      res.set(http::field::server, "midsize-monitor");
    }));
    ws_.async_accept(req_, [self = shared_from_this()](beast::error_code ec) {
      if (ec) {
        // Beast has answered the upgrade with 400 and the reason (a bad key, a missing one);
        // closed now, not when the stream's timers let go of it
        spdlog::warn("monitor: WebSocket upgrade from {} refused: {}", self->peer_, ec.message());
        ++self->m_->stats.http_refused;
        beast::error_code ignored;
        beast::get_lowest_layer(self->ws_).socket().shutdown(tcp::socket::shutdown_both, ignored);
        beast::get_lowest_layer(self->ws_).socket().close(ignored);
        return;
      }
      self->on_open();
    });
  }

  bool open() const { return open_ && !closing_; }
  bool credit = false;             // it has acknowledged the last frame it got
  std::uint64_t sent_seq = 0;      // the frame it got last
  Clock::time_point next_frame_at{};

  /// Queues a message; a viewer that lets too much wait is dropped.
  void send(std::shared_ptr<const std::string> message) {
    if (!open()) return;
    queued_bytes_ += message->size();
    if (queued_bytes_ > m_->opt.max_queue_bytes) {
      spdlog::warn("monitor: viewer {} dropped: over {} bytes wait unsent (it reads too slowly)",
                   peer_, m_->opt.max_queue_bytes);
      ++m_->stats.viewers_dropped;
      drop();
      return;
    }
    queue_.push_back(std::move(message));
    if (!writing_) write_next();
  }

  /// Ends at once: the socket is closed, whatever was in flight.
  void drop() {
    closing_ = true;
    queue_.clear();
    beast::error_code ignored;
    beast::get_lowest_layer(ws_).socket().shutdown(tcp::socket::shutdown_both, ignored);
    beast::get_lowest_layer(ws_).socket().close(ignored);
    forget();
  }

  /// A clean close with a code and reason, after the message being written
  /// (and, with `flush`, after everything queued).
  void close_with(websocket::close_code code, std::string why, bool flush = false) {
    if (closing_) return;
    closing_ = true;
    if (!flush) queue_.clear();
    close_code_ = code;
    close_why_ = close_reason(std::move(why));
    if (!writing_) do_close();
  }

 private:
  void on_open() {
    open_ = true;
    ++m_->stats.viewers;
    m_->viewers.push_back(shared_from_this());
    if (m_->hooks.viewers_changed) m_->hooks.viewers_changed(m_->viewers.size());
    ws_.text(true);
    send(std::make_shared<const std::string>(m_->hooks.hello ? m_->hooks.hello() : "{}"));
    credit = true;
    m_->offer_frame(*this, Clock::now());
    read();
  }

  void read() {
    ws_.async_read(in_, [self = shared_from_this()](beast::error_code ec, std::size_t) {
      self->on_read(ec);
    });
  }

  void on_read(beast::error_code ec) {
    if (ec == websocket::error::message_too_big || ec == websocket::error::buffer_overflow) {
      spdlog::warn("monitor: viewer {} closed: a message over {} bytes", peer_,
                   kMaxViewerMessageBytes);
      ++m_->stats.viewers_dropped;
      close_with(websocket::close_code::too_big,
                 "a message over " + std::to_string(kMaxViewerMessageBytes) + " bytes");
      return;
    }
    if (ec) {  // the page went away, or the socket was closed here
      forget();
      return;
    }
    if (closing_) return;
    if (!ws_.got_text()) {
      spdlog::warn("monitor: viewer {} closed: it sent a binary message", peer_);
      ++m_->stats.viewers_dropped;
      close_with(websocket::close_code::unknown_data,
                 "binary messages are not part of the monitor protocol (JSON text only)");
      return;
    }
    if (in_.size() > kMaxViewerMessageBytes) {
      spdlog::warn("monitor: viewer {} closed: a message of {} bytes (the limit is {})", peer_,
                   in_.size(), kMaxViewerMessageBytes);
      ++m_->stats.viewers_dropped;
      close_with(websocket::close_code::too_big,
                 "a message over " + std::to_string(kMaxViewerMessageBytes) + " bytes");
      return;
    }
    const std::string text = beast::buffers_to_string(in_.data());
    in_.consume(in_.size());
    const ViewerMessage message = decode_viewer_message(text);
    if (const auto* bad = std::get_if<ViewerMessageError>(&message)) {
      spdlog::warn("monitor: viewer {} closed: malformed message: {}", peer_, bad->reason);
      ++m_->stats.viewers_dropped;
      close_with(websocket::close_code::bad_payload, "malformed message: " + bad->reason);
      return;
    }
    if (std::get_if<ViewerAck>(&message)) {
      credit = true;
      m_->offer_frame(*this, Clock::now());
    } else if (const auto* control = std::get_if<ViewerControl>(&message)) {
      on_control(*control);
    }
    read();
  }

  void on_control(const ViewerControl& c) {
    bool ok = false;
    std::string what;
    const std::string& token = m_->opt.control_token;
    if (token.empty()) {
      what = "this monitor takes no control requests";
    } else if (c.token.empty()) {
      what = "control needs the control token (enter it in the page, or open it with #token=…)";
    } else if (c.token != token) {
      what = "wrong control token";
    } else if (!m_->hooks.control) {
      what = "this monitor takes no control requests";
    } else {
      std::tie(ok, what) = m_->hooks.control(c.request);
    }
    if (ok) {
      ++m_->stats.controls_done;
      spdlog::info("monitor: viewer {}: control: {}", peer_, what);
    } else {
      ++m_->stats.controls_refused;
      spdlog::warn("monitor: viewer {}: control refused: {}", peer_, what);
    }
    nlohmann::json reply = {{"type", "reply"}, {"id", c.id}, {"ok", ok}, {"message", what}};
    send(std::make_shared<const std::string>(reply.dump(-1, ' ', false,
                                                        nlohmann::json::error_handler_t::replace)));
  }

  void write_next() {
    if (queue_.empty()) {
      writing_ = false;
      if (closing_ && close_code_) do_close();
      return;
    }
    writing_ = true;
    const std::shared_ptr<const std::string> message = queue_.front();
    ws_.async_write(asio::buffer(*message),
                    [self = shared_from_this(), message](beast::error_code ec, std::size_t) {
                      self->queued_bytes_ -= std::min(self->queued_bytes_, message->size());
                      if (!self->queue_.empty()) self->queue_.pop_front();
                      if (ec) {
                        self->writing_ = false;
                        self->forget();
                        return;
                      }
                      self->write_next();
                    });
  }

  void do_close() {
    const websocket::close_reason reason(*close_code_, close_why_);
    close_code_.reset();
    ws_.async_close(reason, [self = shared_from_this()](beast::error_code) { self->forget(); });
  }

  /// Out of the monitor's list: it gets nothing more.
  void forget() {
    open_ = false;
    auto& all = m_->viewers;
    const std::size_t before = all.size();
    all.erase(std::remove(all.begin(), all.end(), shared_from_this()), all.end());
    if (all.size() != before && m_->hooks.viewers_changed && !m_->closed) {
      m_->hooks.viewers_changed(all.size());
    }
  }

  std::shared_ptr<Impl> m_;
  websocket::stream<beast::tcp_stream> ws_;
  std::string peer_;
  http::request<http::string_body> req_;
  beast::flat_buffer in_;
  std::deque<std::shared_ptr<const std::string>> queue_;
  std::size_t queued_bytes_ = 0;
  bool writing_ = false, open_ = false, closing_ = false;
  std::optional<websocket::close_code> close_code_;
  std::string close_why_;
};

// --- an HTTP connection: the page's files, or the upgrade to a viewer ---------------

class Monitor::Impl::Connection : public std::enable_shared_from_this<Connection> {
 public:
  Connection(std::shared_ptr<Impl> m, tcp::socket s, std::string peer)
      : m_(std::move(m)), stream_(std::move(s)), peer_(std::move(peer)) {}
  ~Connection() {
    if (!upgraded_) --m_->connections;
  }

  void read() {
    parser_.emplace();
    parser_->header_limit(static_cast<std::uint32_t>(m_->opt.max_header_bytes));
    parser_->body_limit(m_->opt.max_body_bytes);
    stream_.expires_after(seconds(m_->opt.request_timeout_s));
    http::async_read(stream_, buffer_, *parser_,
                     [self = shared_from_this()](beast::error_code ec, std::size_t) {
                       self->on_read(ec);
                     });
  }

 private:
  void on_read(beast::error_code ec) {
    if (ec == http::error::end_of_stream || ec == beast::error::timeout ||
        ec == asio::error::operation_aborted) {
      close();
      return;
    }
    if (ec == http::error::header_limit) {
      return respond(http::status::request_header_fields_too_large,
                     "the request's header is over " + std::to_string(m_->opt.max_header_bytes) +
                         " bytes",
                     false);
    }
    if (ec == http::error::body_limit) {
      return respond(http::status::payload_too_large,
                     "the request's body is over " + std::to_string(m_->opt.max_body_bytes) +
                         " bytes",
                     false);
    }
    if (ec) return respond(http::status::bad_request, "not an HTTP request: " + ec.message(), false);
    http::request<http::string_body> req = parser_->release();
    const std::string target(req.target());
    const std::string path = target.substr(0, target.find_first_of("?#"));
    if (websocket::is_upgrade(req)) {
      if (path != "/ws") return respond(http::status::not_found, "the WebSocket is at /ws", false);
      if (!valid_websocket_key(req[http::field::sec_websocket_key])) {
        return respond(http::status::bad_request,
                       "Sec-WebSocket-Key must be 16 bytes in base64 (RFC 6455 section 4.1)", false);
      }
      if (const auto why = foreign_origin(req)) {
        return respond(http::status::forbidden, *why, false);
      }
      if (m_->viewers.size() >= m_->opt.max_viewers) {
        return respond(http::status::service_unavailable,
                       "at most " + std::to_string(m_->opt.max_viewers) + " viewers", false);
      }
      upgraded_ = true;  // the viewer takes the connection over, and its place in the count
      auto viewer = std::make_shared<Viewer>(m_, std::move(stream_), peer_);
      viewer->accept(std::move(req));
      return;
    }
    if (req.method() != http::verb::get && req.method() != http::verb::head) {
      return respond(http::status::method_not_allowed, "only GET and HEAD", req.keep_alive());
    }
    const auto it = m_->assets.find(path);
    if (it == m_->assets.end()) {
      return respond(http::status::not_found, "no such page: the monitor is at /", req.keep_alive());
    }
    auto res = std::make_shared<http::response<http::string_body>>(http::status::ok, req.version());
    set_common(*res);
    res->set(http::field::content_type, std::string(it->second.content_type));
    if (req.method() == http::verb::get) res->body() = std::string(it->second.body);
    res->prepare_payload();
    if (req.method() == http::verb::head) res->content_length(it->second.body.size());
    res->keep_alive(req.keep_alive());
    ++m_->stats.http_requests;
    write(res, req.keep_alive());
  }

  /// A browser's page from another site may not watch through the user's
  /// browser; tools that send no Origin may.
  std::optional<std::string> foreign_origin(const http::request<http::string_body>& req) const {
    const auto origin = req.find(http::field::origin);
    if (origin == req.end()) return std::nullopt;
    const std::string expected = "http://" + std::string(req[http::field::host]);
    if (origin->value() == expected) return std::nullopt;
    return "the WebSocket is for the monitor's own page (origin " + std::string(origin->value()) +
           " is not " + expected + ")";
  }

  static void set_common(http::response<http::string_body>& res) {
    res.set(http::field::server, "midsize-monitor");
    res.set(http::field::cache_control, "no-store");
    res.set("X-Content-Type-Options", "nosniff");
    res.set("Content-Security-Policy",
            "default-src 'self'; connect-src 'self'; img-src 'self' data:; frame-ancestors 'none'");
  }

  void respond(http::status status, const std::string& why, bool keep_alive) {
    auto res = std::make_shared<http::response<http::string_body>>(status, 11);
    set_common(*res);
    res->set(http::field::content_type, "text/plain; charset=utf-8");
    res->body() = why + "\n";
    res->keep_alive(keep_alive);
    res->prepare_payload();
    ++m_->stats.http_requests;
    ++m_->stats.http_refused;
    spdlog::debug("monitor: {} from {}: {}", static_cast<unsigned>(status), peer_, why);
    write(res, keep_alive);
  }

  void write(const std::shared_ptr<http::response<http::string_body>>& res, bool keep_alive) {
    stream_.expires_after(seconds(m_->opt.request_timeout_s));
    http::async_write(stream_, *res,
                      [self = shared_from_this(), res, keep_alive](beast::error_code ec, std::size_t) {
                        if (ec || !keep_alive || self->m_->closed) {
                          self->close();
                          return;
                        }
                        self->read();
                      });
  }

  void close() {
    beast::error_code ignored;
    stream_.socket().shutdown(tcp::socket::shutdown_both, ignored);
    stream_.close();
  }

  std::shared_ptr<Impl> m_;
  beast::tcp_stream stream_;
  std::string peer_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
  bool upgraded_ = false;
};

// --- the monitor -------------------------------------------------------------------

void Monitor::Impl::on_accepted(tcp::socket s) {
  boost::system::error_code ec;
  const auto remote = s.remote_endpoint(ec);
  const std::string peer =
      ec ? "?" : remote.address().to_string() + ":" + std::to_string(remote.port());
  if (closed) return;
  if (connections >= opt.max_connections) {
    // answered without being read: the reply fits the socket's buffer, nothing is kept
    static const std::string busy =
        "HTTP/1.1 503 Service Unavailable\r\nContent-Type: text/plain\r\nContent-Length: 32\r\n"
        "Connection: close\r\n\r\nthe monitor has all it can take\n";
    s.non_blocking(true, ec);
    s.write_some(asio::buffer(busy), ec);
    s.shutdown(tcp::socket::shutdown_both, ec);
    s.close(ec);
    ++stats.http_requests;
    ++stats.http_refused;
    return;
  }
  ++connections;
  s.set_option(tcp::no_delay(true), ec);
  // a bounded kernel buffer too: a page that stops reading is noticed after this much
  s.set_option(asio::socket_base::send_buffer_size(static_cast<int>(opt.socket_send_buffer_bytes)), ec);
  std::make_shared<Connection>(shared_from_this(), std::move(s), peer)->read();
}

void Monitor::Impl::frame_changed() {
  ++seq;
  if (viewers.empty()) return;
  changed_unix_ms = unix_ms();
  const Clock::time_point now = Clock::now();
  // a viewer may be dropped while it is offered a frame: iterate over a copy
  const std::vector<std::shared_ptr<Viewer>> all = viewers;
  for (const auto& v : all) offer_frame(*v, now);
}

void Monitor::Impl::offer_frame(Viewer& v, Clock::time_point now) {
  if (!v.open() || !v.credit || v.sent_seq >= seq) return;
  if (now < v.next_frame_at) {
    arm_frame_timer(v.next_frame_at);
    return;
  }
  const std::shared_ptr<const std::string> frame = current_frame(now, /*latest=*/false);
  v.credit = false;
  v.sent_seq = built_seq;
  v.next_frame_at = now + frame_interval;
  ++stats.frames_sent;
  v.send(frame);
}

void Monitor::Impl::arm_frame_timer(Clock::time_point at) {
  if (frame_timer_at && *frame_timer_at <= at) return;
  frame_timer_at = at;
  frame_timer.expires_at(at);
  frame_timer.async_wait([weak = weak_from_this()](boost::system::error_code ec) {
    const auto self = weak.lock();
    if (ec || !self) return;
    self->frame_timer_at.reset();
    const Clock::time_point now = Clock::now();
    const std::vector<std::shared_ptr<Viewer>> all = self->viewers;
    for (const auto& v : all) self->offer_frame(*v, now);
  });
}

const std::shared_ptr<const std::string>& Monitor::Impl::current_frame(Clock::time_point now,
                                                                       bool latest) {
  // viewers that get ready within half a frame interval of each other share one
  // build: in a match far faster than real time each ack would otherwise build anew
  const bool fresh_enough = built && !latest && now - built_at < frame_interval / 2;
  if (!built || (built_seq != seq && !fresh_enough)) {
    built_at = now;
    char stamp[32];
    std::snprintf(stamp, sizeof stamp, "%.3f", changed_unix_ms > 0 ? changed_unix_ms : unix_ms());
    std::string message = "{\"type\":\"frame\",\"seq\":" + std::to_string(seq) +
                          ",\"unix_ms\":" + stamp + ",\"data\":";
    message += hooks.frame ? hooks.frame() : "{}";
    message += "}";
    built = std::make_shared<const std::string>(std::move(message));
    built_seq = seq;
    ++stats.frames_built;
  }
  return built;
}

void Monitor::Impl::broadcast(std::string json) {
  if (viewers.empty()) return;
  const auto message = std::make_shared<const std::string>(std::move(json));
  const std::vector<std::shared_ptr<Viewer>> all = viewers;
  for (const auto& v : all) v->send(message);
}

void Monitor::Impl::close() {
  if (closed) return;
  closed = true;
  boost::system::error_code ec;
  acceptor.close(ec);
  frame_timer.cancel();
  const std::vector<std::shared_ptr<Viewer>> all = viewers;
  for (const auto& v : all) {
    if (v->open() && v->sent_seq < seq) {
      v->send(current_frame(Clock::now(), /*latest=*/true));
      v->sent_seq = seq;
      ++stats.frames_sent;
    }
    v->close_with(websocket::close_code::going_away, "the match is over", /*flush=*/true);
  }
}

Monitor::Monitor(asio::io_context& io, MonitorOptions options, const Assets& assets,
                 MonitorHooks hooks)
    : impl_(std::make_shared<Impl>(io, std::move(options), assets, std::move(hooks))) {}
Monitor::~Monitor() {
  impl_->close();
  // the viewers hold the monitor and it holds them: what is still in flight keeps
  // a viewer alive until its handler runs (or the io_context goes), not for ever
  impl_->viewers.clear();
}
std::optional<std::string> Monitor::listen() { return impl_->listen(); }
std::uint16_t Monitor::port() const { return impl_->bound_port; }
std::string Monitor::url() const {
  const std::string host = impl_->opt.bind_address.find(':') != std::string::npos
                               ? "[" + impl_->opt.bind_address + "]"
                               : impl_->opt.bind_address;
  return "http://" + host + ":" + std::to_string(impl_->bound_port) + "/";
}
void Monitor::frame_changed() { impl_->frame_changed(); }
void Monitor::broadcast(std::string json) { impl_->broadcast(std::move(json)); }
void Monitor::close() { impl_->close(); }
std::size_t Monitor::viewer_count() const { return impl_->viewers.size(); }
const MonitorStats& Monitor::stats() const { return impl_->stats; }

}  // namespace midsize::net
