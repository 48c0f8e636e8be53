#include "midsize/replay/player.hpp"

// Asio 1.74's headers use std::exchange without including <utility>.
#include <utility>

#include <algorithm>
#include <array>
#include <boost/asio.hpp>
#include <chrono>
#include <cmath>
#include <deque>
#include <random>
#include <set>
#include <stdexcept>

#include "midsize/net/listen.hpp"
#include "midsize/net/monitor.hpp"
#include "midsize/net/session.hpp"
#include "midsize/proto/frame.hpp"
#include "midsize/replay/render.hpp"
#include "midsize/web/assets.hpp"
#include "midsize/wire/monitor_json.hpp"
#include "midsize/sim/format.hpp"

namespace midsize::replay {
namespace {

/// A speed factor as people write it ("4", "0.5").
std::string speed_words(double factor) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", factor);
  return buf;
}

namespace asio = boost::asio;
using tcp = asio::ip::tcp;
using Clock = std::chrono::steady_clock;

constexpr double kMinSpeed = 0.1, kMaxSpeed = 100.0;
constexpr int kMaxFramesPerSecond = 200;  // from one session; more are dropped

/// One thing to send: a world frame or an event, framed once at start.
struct Item {
  double t_s = 0.0;
  std::uint64_t cycle = 0;
  bool world = false;
  std::string frame;
  std::string monitor;  // world frames, with a monitor: the page's frame (wire/monitor_json.hpp)
  std::size_t event = 0;  // events: the index in `events`
};

std::string generated_token() {
  std::random_device rd;
  static const char* hex = "0123456789abcdef";
  std::string t;
  for (int k = 0; k < 16; ++k) t.push_back(hex[rd() % 16]);
  return t;
}

std::string framed(const v1::Envelope& e) {
  std::string out;
  proto::append_frame(e, out);
  return out;
}

std::string error_frame(v1::ErrorCode code, const std::string& message) {
  v1::Envelope e;
  e.mutable_error()->set_code(code);
  e.mutable_error()->set_message(message);
  return framed(e);
}

std::string reply_frame(bool ok, const std::string& message) {
  v1::Envelope e;
  e.mutable_control_reply()->set_ok(ok);
  e.mutable_control_reply()->set_message(message);
  return framed(e);
}

std::string seconds(double t) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f s", t);
  return buf;
}

}  // namespace

struct Player::Impl : std::enable_shared_from_this<Player::Impl> {
  class Session;

  Impl(wire::LogReader log, PlayerOptions o)
      : opt(std::move(o)), acceptor(io), timer(io), end_timer(io), signals(io, SIGINT, SIGTERM) {
    if (!(opt.speed >= kMinSpeed && opt.speed <= kMaxSpeed)) {
      throw std::runtime_error("--speed must be between 0.1 and 100, not " +
                               sim::format_number(opt.speed));
    }
    if (!std::isfinite(opt.from_s)) throw std::runtime_error("--from must be a finite time");
    token = opt.control_token.empty() ? generated_token() : opt.control_token;
    match = log.header().match();
    keep_away = keep_away_of(log);
    log.rewind();
    v1::LogRecord r;
    v1::Envelope env;
    std::string bytes;
    while (log.next(r)) {
      Item item;
      item.t_s = r.sim_time_s();
      item.cycle = r.cycle();
      if (r.has_world()) {
        item.world = true;
        r.world().frame().SerializeToString(&bytes);
        proto::append_envelope_field(v1::Envelope::kWorldFieldNumber, bytes, item.frame);
        world_items.push_back(items.size());
      } else if (r.has_event()) {
        item.event = events.size();
        events.push_back(r.event());
        r.event().SerializeToString(&bytes);
        proto::append_envelope_field(v1::Envelope::kEventFieldNumber, bytes, item.frame);
      } else {
        continue;
      }
      items.push_back(std::move(item));
    }
    if (world_items.empty()) {
      throw std::runtime_error("the recording holds no world record: nothing to play (" +
                               log.report().summary() + ")");
    }
    speed = opt.speed;
    pos = world_index_at(opt.from_s);
    read_summary = log.report().summary();  // the whole file read once
    if (opt.http) index_for_monitor(log);
  }

  /// Each world frame as the page gets it: the truth with what the robots
  /// reported for that cycle and the cameras' detections (as `render` draws them).
  void index_for_monitor(wire::LogReader& log) {
    log.rewind();
    FrameWalker walker(log);
    v1::WorldFrame frame;
    Reports reports;
    std::size_t k = 0;
    while (k < world_items.size() && walker.next(frame, reports)) {
      const wire::TelemetryOf telemetry = [&](std::uint32_t team, std::uint32_t number)
          -> const v1::Telemetry* {
        const auto it = reports.find({team, number});
        return it == reports.end() ? nullptr : &it->second;
      };
      items[world_items[k++]].monitor = wire::monitor_frame(frame, telemetry, walker.detections());
    }
  }

  std::optional<std::string> open_monitor() {
    if (!opt.http) return std::nullopt;
    net::MonitorOptions mo;
    mo.bind_address = opt.http_bind_address.empty() ? opt.bind_address : opt.http_bind_address;
    mo.port = opt.http_port;
    mo.control_token = token;
    net::MonitorHooks hooks;
    hooks.hello = [this] {
      wire::MonitorSource source;
      source.replay = true;
      source.set_piece_keep_away_m = keep_away.set_piece_m;  // the recorded match's referee distances
      source.dropped_ball_keep_away_m = keep_away.dropped_ball_m;
      source.first_s = items[world_items.front()].t_s;
      source.last_s = items[world_items.back()].t_s;
      v1::MatchInfo info = match;
      info.set_sim_time_s(now_sim_s());
      return wire::monitor_hello(info, source, events);
    };
    hooks.frame = [this] {
      const std::string& m = items[last_world].monitor;
      return m.empty() ? std::string("{}") : m;
    };
    hooks.control = [this](const v1::ControlRequest& req) { return control(req); };
    hooks.viewers_changed = [this](std::size_t viewers) {
      if (viewers > 0) watcher_arrived();
    };
    monitor = std::make_unique<net::Monitor>(io, mo, web::assets(), std::move(hooks));
    if (auto err = monitor->listen()) {
      monitor.reset();
      if (opt.http_port_required) return "web monitor: " + *err;
      std::fprintf(stderr, "midsize-replay: web monitor off: %s\n", err->c_str());
    }
    return std::nullopt;
  }

  /// The index in `items` of the first world frame at or after `t_s` (the last one if none).
  std::size_t world_index_at(double t_s) const {
    const auto it = std::lower_bound(world_items.begin(), world_items.end(), t_s,
                                     [&](std::size_t i, double t) { return items[i].t_s < t; });
    return it == world_items.end() ? world_items.back() : *it;
  }

  double now_sim_s() const { return items[std::min(pos, items.size() - 1)].t_s; }

  std::uint16_t listen() {
    if (auto err = net::listen_on(acceptor, opt.bind_address, opt.port)) {
      throw std::runtime_error(*err);
    }
    if (auto err = open_monitor()) throw std::runtime_error(*err);
    return acceptor.local_endpoint().port();
  }

  void accept();
  void start() {
    accept();
    signals.async_wait([self = shared_from_this()](boost::system::error_code ec, int) {
      if (!ec) self->shutdown();
    });
    if (opt.start_paused) {
      paused = true;
      waiting_for_watcher = true;
      std::fprintf(stderr, "midsize-replay: paused at %s until the first observer or page (or a control session's resume)\n",
                   seconds(now_sim_s()).c_str());
    }
    anchor();
    schedule();
  }

  /// An observer or a page came: with start_paused, the first one starts the play.
  void watcher_arrived() {
    if (!waiting_for_watcher) return;
    waiting_for_watcher = false;
    paused = false;
    anchor();
    schedule();
  }

  // --- the clock: items are due at anchor_wall + (t - anchor_sim) / speed ---

  void anchor() {
    anchor_wall = Clock::now();
    anchor_sim_s = now_sim_s();
  }
  Clock::time_point due(const Item& item) const {
    return anchor_wall + std::chrono::duration_cast<Clock::duration>(
                             std::chrono::duration<double>((item.t_s - anchor_sim_s) / speed));
  }

  void schedule() {
    timer.cancel();
    if (paused) return;
    if (finished()) {
      at_end();
      return;
    }
    timer.expires_at(due(items[pos]));
    timer.async_wait([self = shared_from_this()](boost::system::error_code ec) {
      if (!ec) self->tick();
    });
  }

  void tick() {
    const Clock::time_point now = Clock::now();
    while (!finished() && due(items[pos]) <= now) send_next();
    if (finished()) {
      at_end();
      return;
    }
    schedule();
  }

  bool finished() const { return pos >= items.size(); }

  /// Sends the item at `pos` to every welcomed session and moves on.
  void send_next();
  void broadcast(const std::string& frame);

  void at_end() {
    if (opt.hold_at_end) {
      paused = true;
      return;
    }
    shutdown();
  }

  void shutdown();

  // --- control ---------------------------------------------------------------

  /// A control request (a control session's, or the page's with the token): done or refused.
  std::pair<bool, std::string> control(const v1::ControlRequest& req) {
    waiting_for_watcher = false;  // a controller has taken charge: it resumes when it wants
    auto answer = [](bool ok, std::string message) { return std::make_pair(ok, std::move(message)); };
    switch (req.request_case()) {
      case v1::ControlRequest::kPause:
        paused = true;
        timer.cancel();
        return answer(true, "paused at " + seconds(now_sim_s()));
      case v1::ControlRequest::kResume:
        if (finished()) return answer(false, "the recording has been played to its end");
        paused = false;
        anchor();
        schedule();
        return answer(true, "playing from " + seconds(now_sim_s()));
      case v1::ControlRequest::kStepCycles: {
        if (!paused) return answer(false, "step only while paused");
        if (req.step_cycles() == 0 || req.step_cycles() > 100000) {
          return answer(false, "step_cycles must be 1 .. 100000");
        }
        std::uint32_t sent = 0;
        while (!finished() && sent < req.step_cycles()) {
          if (items[pos].world) ++sent;
          send_next();
        }
        // the events recorded with the last frame's cycle go with it
        while (!finished() && !items[pos].world) send_next();
        return answer(true, "stepped " + std::to_string(sent) + " cycles to " +
                                     seconds(items[last_world].t_s));
      }
      case v1::ControlRequest::kSpeed:
        if (!(req.speed() >= kMinSpeed && req.speed() <= kMaxSpeed)) {
          return answer(false, "speed must be between 0.1 and 100");
        }
        speed = req.speed();
        anchor();
        schedule();
        return answer(true, "speed " + speed_words(speed));
      case v1::ControlRequest::kSeekS: {
        if (!std::isfinite(req.seek_s())) return answer(false, "seek_s must be finite");
        pos = world_index_at(req.seek_s());
        send_next();  // the frame sought for, at once, paused or not
        anchor();
        schedule();
        return answer(true, "at " + seconds(items[last_world].t_s) + ", cycle " +
                                     std::to_string(items[last_world].cycle));
      }
      case v1::ControlRequest::kPlaceBall:
      case v1::ControlRequest::kPlaceRobot:
        return answer(false, "a replay cannot change the world: re-run the match instead");
      default:
        return answer(false, "empty control request");
    }
  }

  PlayerOptions opt;
  asio::io_context io;
  tcp::acceptor acceptor;
  asio::steady_timer timer, end_timer;
  asio::signal_set signals;
  std::string token;
  v1::MatchInfo match;
  std::vector<Item> items;
  std::vector<std::size_t> world_items;  // indices of the world frames, in time order
  std::size_t pos = 0;                   // the next item to send
  std::size_t last_world = 0;            // the world frame sent last
  double speed = 1.0;
  bool paused = false;
  bool waiting_for_watcher = false;  // start_paused: no observer or page has come yet
  bool stopping = false;
  std::string read_summary;          // what reading the recording found
  KeepAway keep_away;                // the recorded match's set-piece distances, for the page
  Clock::time_point anchor_wall;
  double anchor_sim_s = 0.0;
  std::set<std::shared_ptr<Session>> sessions;
  std::vector<v1::MatchEvent> events;     // every recorded event, for the page's timeline
  std::unique_ptr<net::Monitor> monitor;  // the web monitor; null without
  PlayerStats stats;
};

/// One observer or control connection; the bytes travel through a net::Session.
class Player::Impl::Session : public std::enable_shared_from_this<Session> {
 public:
  Session(Impl& p, tcp::socket s)
      : p_(p), link_(net::Session::create(std::move(s), {p.opt.max_queue_bytes, 0})) {}

  void start() {
    std::weak_ptr<Session> weak = shared_from_this();
    link_->start(
        [weak](std::string_view bytes) {
          const auto self = weak.lock();
          if (!self) return false;
          self->decoder_.feed(bytes.data(), bytes.size());
          return self->drain();
        },
        [weak] {
          if (const auto self = weak.lock()) self->p_.sessions.erase(self);
        });
  }
  bool welcomed() const { return welcomed_; }

  /// A reader too slow for the queue is dropped: it would hold the whole recording in memory.
  void send(const std::string& frame) { link_->send(frame); }

  /// Sends the error, then closes once it is out.
  void fail(v1::ErrorCode code, const std::string& message) {
    send(error_frame(code, message));
    close_after_flush();
  }

  void close_after_flush() { link_->close_after_flush(); }

 private:
  /// Handles every whole frame buffered; false when the session is over.
  bool drain() {
    for (;;) {
      switch (decoder_.next()) {
        case proto::FrameDecoder::Status::kNeedMore:
          return true;
        case proto::FrameDecoder::Status::kTooLarge:
          fail(v1::ERROR_CODE_FRAME_TOO_LARGE,
               "frame of " + std::to_string(decoder_.announced_length()) +
                   " bytes announced; the limit is " + std::to_string(proto::kMaxFrameBytes));
          return false;
        case proto::FrameDecoder::Status::kBadPrefix:
          fail(v1::ERROR_CODE_MALFORMED_FRAME, "the length prefix is not a varint");
          return false;
        case proto::FrameDecoder::Status::kFrame:
          break;
      }
      v1::Envelope e;
      if (!proto::parse_envelope(decoder_.body(), e)) {
        fail(v1::ERROR_CODE_MALFORMED_FRAME, "the frame is not a midsize.v1.Envelope");
        return false;
      }
      if (!allowed()) continue;
      if (!handle(e)) return false;
    }
  }

  /// At most kMaxFramesPerSecond frames a wall-clock second; the rest are dropped.
  bool allowed() {
    const Clock::time_point now = Clock::now();
    if (now - window_start_ > std::chrono::seconds(1)) {
      window_start_ = now;
      frames_in_window_ = 0;
    }
    if (++frames_in_window_ <= kMaxFramesPerSecond) return true;
    if (frames_in_window_ == kMaxFramesPerSecond + 1) {
      send(error_frame(v1::ERROR_CODE_RATE_LIMITED,
                       "more than " + std::to_string(kMaxFramesPerSecond) +
                           " frames in a second: the extras are dropped"));
    }
    return false;
  }

  bool handle(const v1::Envelope& e) {
    if (!welcomed_) {
      if (!e.has_hello()) {
        ++p_.stats.refused;
        fail(v1::ERROR_CODE_UNEXPECTED_MESSAGE, "the first message must be a Hello");
        return false;
      }
      const v1::Hello& h = e.hello();
      if (h.protocol_version() != proto::kProtocolVersion) {
        ++p_.stats.refused;
        fail(v1::ERROR_CODE_PROTOCOL_VERSION, "protocol version " +
                                                  std::to_string(h.protocol_version()) +
                                                  " is not supported (1 is)");
        return false;
      }
      if (h.role() == v1::ROLE_CONTROL) {
        if (h.token() != p_.token) {
          ++p_.stats.refused;
          fail(v1::ERROR_CODE_BAD_TOKEN, "wrong control token");
          return false;
        }
        control_ = true;
      } else if (h.role() != v1::ROLE_OBSERVER) {
        ++p_.stats.refused;
        fail(v1::ERROR_CODE_UNEXPECTED_MESSAGE,
             "this is a replay: it has no robots to drive and takes no referee commands; "
             "connect as an observer (or control, with the player's token)");
        return false;
      }
      welcomed_ = true;
      if (!control_) p_.watcher_arrived();
      v1::Envelope w;
      w.mutable_welcome()->set_protocol_version(proto::kProtocolVersion);
      *w.mutable_welcome()->mutable_match() = p_.match;
      w.mutable_welcome()->mutable_match()->set_sim_time_s(p_.now_sim_s());
      send(framed(w));
      return true;
    }
    if (e.has_control()) {
      if (!control_) {
        send(error_frame(v1::ERROR_CODE_UNEXPECTED_MESSAGE,
                         "control requests need the control role"));
        return true;
      }
      const auto [ok, what] = p_.control(e.control());
      send(reply_frame(ok, what));
      return true;
    }
    send(error_frame(v1::ERROR_CODE_UNEXPECTED_MESSAGE,
                     "a replay session sends only control requests"));
    return true;
  }

  Impl& p_;
  std::shared_ptr<net::Session> link_;
  proto::FrameDecoder decoder_;
  bool welcomed_ = false, control_ = false;
  Clock::time_point window_start_ = Clock::now();
  int frames_in_window_ = 0;
};

void Player::Impl::accept() {
  acceptor.async_accept([self = shared_from_this()](boost::system::error_code ec, tcp::socket s) {
    if (ec) return;  // the acceptor was closed
    auto session = std::make_shared<Session>(*self, std::move(s));
    if (self->sessions.size() >= self->opt.max_sessions) {
      ++self->stats.refused;  // told why, never read from, never counted among the sessions
      session->fail(v1::ERROR_CODE_SERVER_FULL,
                    "at most " + std::to_string(self->opt.max_sessions) + " sessions");
    } else {
      self->sessions.insert(session);
      ++self->stats.sessions;
      session->start();
    }
    self->accept();
  });
}

void Player::Impl::broadcast(const std::string& frame) {
  // a session may close while it is sent to: iterate over a copy
  const std::vector<std::shared_ptr<Session>> all(sessions.begin(), sessions.end());
  for (const auto& s : all) {
    if (s->welcomed()) s->send(frame);
  }
}

void Player::Impl::send_next() {
  const Item& item = items[pos];
  if (item.world) {
    ++stats.frames_sent;
    last_world = pos;
  }
  ++pos;
  broadcast(item.frame);
  if (monitor) {
    if (item.world) {
      monitor->frame_changed();
    } else {
      monitor->broadcast(wire::monitor_event(events[item.event]));
    }
  }
}

void Player::Impl::shutdown() {
  if (stopping) return;
  stopping = true;
  timer.cancel();
  signals.cancel();
  boost::system::error_code ec;
  acceptor.close(ec);
  if (monitor) monitor->close();
  const std::vector<std::shared_ptr<Session>> all(sessions.begin(), sessions.end());
  for (const auto& s : all) s->close_after_flush();
  // the last frames get a moment to leave, then run() returns
  end_timer.expires_after(std::chrono::milliseconds(300));
  end_timer.async_wait([self = shared_from_this()](boost::system::error_code) { self->io.stop(); });
}

Player::Player(wire::LogReader log, PlayerOptions options)
    : impl_(std::make_shared<Impl>(std::move(log), std::move(options))) {}
Player::~Player() = default;
std::uint16_t Player::listen() { return impl_->listen(); }
const std::string& Player::control_token() const { return impl_->token; }
PlayerStats Player::run() {
  impl_->start();
  impl_->io.run();
  return impl_->stats;
}
void Player::stop() {
  asio::post(impl_->io, [impl = impl_] { impl->shutdown(); });
}
std::string Player::read_summary() const { return impl_->read_summary; }
std::string Player::monitor_url() const {
  return impl_->monitor ? impl_->monitor->url() : std::string();
}
double Player::first_time_s() const { return impl_->items[impl_->world_items.front()].t_s; }
double Player::last_time_s() const { return impl_->items[impl_->world_items.back()].t_s; }

}  // namespace midsize::replay
