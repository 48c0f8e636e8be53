#include "midsize/server/match_server.hpp"

#include <spdlog/spdlog.h>

#include <boost/asio.hpp>
#include <chrono>
#include <cmath>
#include <deque>
#include <functional>
#include <random>
#include <map>
#include <set>
#include <sstream>

#include "detail/pacing.hpp"
#include "detail/refbox_port.hpp"
#include "midsize/match/match_core.hpp"
#include "midsize/net/listen.hpp"
#include "midsize/net/monitor.hpp"
#include "midsize/net/session.hpp"
#include "midsize/proto/frame.hpp"
#include "midsize/referee/refbox.hpp"
#include "midsize/web/assets.hpp"
#include "midsize/wire/convert.hpp"
#include "midsize/wire/monitor_json.hpp"
#include "midsize/wire/recorder.hpp"
#include "midsize/sim/format.hpp"

namespace midsize::server {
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

std::string random_token() {
  std::random_device rd;  // tokens guard access: not from the match seed
  std::ostringstream os;
  for (int k = 0; k < 4; ++k) os << std::hex << ((rd() & 0xffffu) | 0x10000u);
  return os.str();
}

v1::Envelope error_envelope(v1::ErrorCode code, const std::string& message) {
  v1::Envelope e;
  e.mutable_error()->set_code(code);
  e.mutable_error()->set_message(message);
  return e;
}

}  // namespace

struct MatchServer::Impl : std::enable_shared_from_this<MatchServer::Impl> {
  class Session;
  /// Error code -> (the simulated second of its last CLIENT_ERROR event, errors counted since).
  using ErrorEventBudget = std::map<int, std::pair<std::int64_t, int>>;

  Impl(asio::io_context& io_, const sim::MatchModel& m, ServerOptions o)
      : io(io_),
        model(m),
        opt(std::move(o)),
        acceptor(io_),
        core(m),
        pacing(io_, opt.mode, m.rates.control_cycle_s, opt.cycle_timeout_s, opt.speed, pacing_hooks()),
        join_timer(io_),
        end_timer(io_),
        heartbeat_timer(io_),
        progress_timer(io_) {
    for (int t = 0; t < 2; ++t) {
      if (opt.team_tokens[t].empty()) opt.team_tokens[t] = m.teams[t].token;
      if (opt.team_tokens[t].empty()) opt.team_tokens[t] = random_token();
    }
    if (opt.control_token.empty()) opt.control_token = m.control_token;
    if (opt.control_token.empty()) opt.control_token = random_token();
    if (opt.referee_token.empty()) opt.referee_token = m.referee_token;
    if (opt.referee_token.empty()) opt.referee_token = random_token();
    // what the core applied goes to the log; what it refused of a command, to the robot
    core.set_input_log([this](const sim::WorldState& w, const v1::InputRecord& in) {
      if (recorder) recorder->input(w, in);
    });
    core.set_command_results([this](sim::RobotId robot, const sim::CommandResult& r) {
      const SessionPtr s = owner[robot.value].lock();
      if (auto refusal = wire::command_refusal(r); refusal && s) {
        s->fail(v1::ERROR_CODE_BAD_COMMAND, *refusal, false);
      }
    });
    refresh_referee_state();
    const std::size_t n = m.robots.size();
    owner.resize(n);
    inactive.assign(n, false);
    missed.assign(n, 0);
    timed_out_once.assign(n, false);
    answered.assign(n, ~0ULL);
    percept_sent_at.resize(n);
    heartbeat_sent_at.resize(n);
    percept_bytes.resize(n);
    percept_sent_cycle.assign(n, ~0ULL);
    total_cycles = static_cast<std::uint64_t>(std::llround(m.duration_s / m.rates.control_cycle_s));
    match_info = wire::match_info(m, opt.mode);
  }

  // --- sessions -------------------------------------------------------------

  /// One connection and what the server knows of it: its role, its robot,
  /// its frame rate. The bytes travel through a net::Session.
  class Session : public std::enable_shared_from_this<Session> {
   public:
    Session(tcp::socket s, std::shared_ptr<Impl> srv)
        : link_(net::Session::create(std::move(s), {srv->opt.max_queue_bytes,
                                                     srv->opt.socket_send_buffer_bytes})),
          server_(std::move(srv)),
          hello_timer_(server_->io),
          peer(link_->peer()),
          address(peer.substr(0, peer.rfind(':'))) {
      v1::Envelope last = error_envelope(
          v1::ERROR_CODE_SLOW_READER, "outgoing queue over " +
                                          std::to_string(server_->opt.max_queue_bytes) +
                                          " bytes: this session is dropped (read faster)");
      std::string framed;
      proto::append_frame(last, framed);
      link_->set_last_words(std::move(framed));
    }

    void start() {
      // weak: the link's handlers must not keep this session (and the server) alive
      std::weak_ptr<Session> weak = shared_from_this();
      hello_timer_.expires_after(std::chrono::duration_cast<Clock::duration>(
          std::chrono::duration<double>(server_->opt.hello_timeout_s)));
      hello_timer_.async_wait([weak](boost::system::error_code ec) {
        const auto self = weak.lock();
        if (ec || !self || self->welcomed) return;
        self->fail(v1::ERROR_CODE_HELLO_TIMEOUT,
                   "no Hello within " + sim::format_number(self->server_->opt.hello_timeout_s) +
                       " s: connection closed",
                   true);
      });
      link_->start(
          [weak](std::string_view bytes) {
            const auto self = weak.lock();
            return self && self->on_bytes(bytes);
          },
          [weak] {
            if (const auto self = weak.lock()) self->server_->on_closed(self);
          });
    }

    void send(const v1::Envelope& e) {
      if (link_->closing()) return;
      frame_scratch_.clear();  // reused: no allocation per frame
      proto::append_frame(e, frame_scratch_);
      send_frame(frame_scratch_);
    }

    /// Sends one already framed Envelope.
    void send_frame(std::string_view frame) {
      if (!link_->send(frame)) {
        const std::string why = "outgoing queue over " +
                                std::to_string(server_->opt.max_queue_bytes) +
                                " bytes: slow reader dropped (SLOW_READER sent)";
        spdlog::warn("{}: {}", peer, why);
        ++server_->stats.client_errors;
        server_->client_error(*this, v1::ERROR_CODE_SLOW_READER, why);
      }
    }

    /// Sends an Error naming the problem; with `close`, ends the session once it is written.
    void fail(v1::ErrorCode code, const std::string& message, bool close) {
      spdlog::warn("{}: {} ({})", peer, message, v1::ErrorCode_Name(code));
      ++server_->stats.client_errors;
      server_->client_error(*this, code, message);
      send(error_envelope(code, message));
      if (close) link_->close_after_flush();
    }

    void close_after_flush() { link_->close_after_flush(); }
    void close_now() {
      hello_timer_.cancel();
      link_->close_now();
    }
    void welcome() {
      welcomed = true;
      hello_timer_.cancel();
    }

   private:
    std::shared_ptr<net::Session> link_;
    std::shared_ptr<Impl> server_;
    asio::steady_timer hello_timer_;

   public:
    const std::string peer;
    const std::string address;  // the peer without its port
    v1::Role role = v1::ROLE_UNSPECIFIED;
    int robot = -1;  // agent: RobotId value
    bool welcomed = false;
    std::uint64_t rate_cycle = ~0ULL;  // cycle the frame count belongs to
    int frames_in_cycle = 0;
    bool rate_error_sent = false;
    ErrorEventBudget error_events;  // its CLIENT_ERROR events: one per code and simulated second

   private:
    bool on_bytes(std::string_view bytes) {
      decoder_.feed(bytes.data(), bytes.size());
      return dispatch_frames();
    }

    /// Hands every whole frame to the server; false once the session is closing.
    bool dispatch_frames() {
      for (;;) {
        if (link_->closing()) return false;
        const auto status = decoder_.next();
        if (status == proto::FrameDecoder::Status::kNeedMore) return true;
        if (status == proto::FrameDecoder::Status::kTooLarge) {
          fail(v1::ERROR_CODE_FRAME_TOO_LARGE,
               "frame of " + std::to_string(decoder_.announced_length()) +
                   " bytes announced, limit " + std::to_string(proto::kMaxFrameBytes),
               true);
          return false;
        }
        if (status == proto::FrameDecoder::Status::kBadPrefix) {
          fail(v1::ERROR_CODE_MALFORMED_FRAME, "length prefix is not a valid varint", true);
          return false;
        }
        v1::Envelope& e = parsed_;  // reused: parsing keeps its allocations
        if (!proto::parse_envelope(decoder_.body(), e)) {
          fail(v1::ERROR_CODE_MALFORMED_FRAME, "frame body is not a midsize.v1.Envelope", true);
          return false;
        }
        server_->on_frame(shared_from_this(), e);
      }
    }

    proto::FrameDecoder decoder_;
    std::string frame_scratch_;
    v1::Envelope parsed_;
  };
  using SessionPtr = std::shared_ptr<Session>;

  // --- the web monitor (docs/monitor.md) -----------------------------------------

  /// A busy port named by the user fails the start; the default one only warns.
  std::optional<std::string> open_monitor() {
    if (!opt.http) return std::nullopt;
    net::MonitorOptions mo;
    mo.bind_address = opt.http_bind_address.empty() ? opt.bind_address : opt.http_bind_address;
    mo.port = opt.http_port;
    mo.control_token = opt.control_token;
    net::MonitorHooks hooks;
    std::weak_ptr<Impl> weak = shared_from_this();
    hooks.hello = [weak] {
      const auto self = weak.lock();
      return self ? self->monitor_hello() : std::string("{}");
    };
    hooks.frame = [weak] {
      const auto self = weak.lock();
      return self ? self->monitor_frame() : std::string("{}");
    };
    hooks.control = [weak](const v1::ControlRequest& req) {
      const auto self = weak.lock();
      if (!self) return std::make_pair(false, std::string("the match is over"));
      return self->control(req);
    };
    hooks.viewers_changed = [weak](std::size_t) {
      const auto self = weak.lock();
      if (!self || self->state != v1::GAME_STATE_PRE_GAME || self->opt.wait_for_viewers == 0) return;
      const bool all = std::all_of(self->owner.begin(), self->owner.end(),
                                   [](const auto& o) { return o.lock() != nullptr; });
      // posted: the viewer that came is welcomed before the match starts
      if (all) asio::post(self->io, [self] {
        if (self->state == v1::GAME_STATE_PRE_GAME) self->start_when_watched();
      });
    };
    monitor = std::make_unique<net::Monitor>(io, mo, web::assets(), hooks);
    auto err = monitor->listen();
    if (err && opt.http_port_fallback && mo.port != 0) {
      spdlog::warn("web monitor: {}; a free port instead", *err);
      mo.port = 0;
      monitor = std::make_unique<net::Monitor>(io, mo, web::assets(), std::move(hooks));
      err = monitor->listen();
    }
    if (err) {
      monitor.reset();
      if (opt.http_port_required) return "web monitor: " + *err;
      spdlog::warn("web monitor off: {} (the match runs without it; --http-port 0 picks a free "
                   "port)", *err);
      return std::nullopt;
    }
    latest_telemetry.resize(model.robots.size());
    spdlog::info("web monitor at {}", monitor->url());
    return std::nullopt;
  }

  std::string monitor_hello() const {
    v1::MatchInfo info = match_info;
    info.set_sim_time_s(core.state().time_s);
    wire::MonitorSource source;
    source.set_piece_keep_away_m = model.referee.opponent_distance_m;
    source.dropped_ball_keep_away_m = model.referee.dropped_ball_distance_m;
    return wire::monitor_hello(info, source,
                               std::vector<v1::MatchEvent>(recent_events.begin(), recent_events.end()));
  }

  std::string monitor_frame() {
    v1::Envelope frame = world_frame();
    // the server's state now (paused by control, say): the referee's copy is refreshed per cycle
    frame.mutable_world()->set_state(state);
    frame.mutable_world()->mutable_referee()->set_state(state);
    std::vector<std::optional<v1::Telemetry>> parsed(latest_telemetry.size());
    const wire::TelemetryOf telemetry = [&](std::uint32_t team, std::uint32_t number)
        -> const v1::Telemetry* {
      const std::optional<sim::RobotId> robot = wire::find_robot(model, team, number);
      if (!robot || latest_telemetry[robot->value].empty()) return nullptr;
      auto& slot = parsed[robot->value];
      if (!slot) {
        slot.emplace();
        if (!slot->ParseFromString(latest_telemetry[robot->value])) return nullptr;
      }
      return &*slot;
    };
    const match::Cameras* gt = core.cameras();
    return wire::monitor_frame(frame.world(), telemetry, gt && gt->latest() ? &*gt->latest() : nullptr);
  }

  /// An event for the page: to every viewer now, and into the next viewers' hello.
  void monitor_event(const v1::MatchEvent& e) {
    if (!monitor) return;
    recent_events.push_back(e);
    if (recent_events.size() > kMonitorRecentEvents) recent_events.pop_front();
    monitor->broadcast(wire::monitor_event(e));
  }
  static constexpr std::size_t kMonitorRecentEvents = 200;

  // --- accepting --------------------------------------------------------------

  std::optional<std::string> listen() {
    pacing.bind_owner(shared_from_this());
    if (auto err = net::listen_on(acceptor, opt.bind_address, opt.port)) return err;
    if (opt.refbox) {
      for (int t = 0; t < 2; ++t) {
        std::weak_ptr<Impl> weak = shared_from_this();
        refbox[t] = std::make_unique<detail::RefBoxPort>(
            io, refbox_team_id(t),
            [weak, t](const std::string& peer, const std::string& json,
                      const std::optional<std::string>& refusal) {
              if (auto self = weak.lock()) self->on_refbox_worldstate(t, peer, json, refusal);
            });
        const std::uint16_t port = opt.refbox_ports[t]
                                       ? *opt.refbox_ports[t]
                                       : static_cast<std::uint16_t>(model.referee.refbox_port[t]);
        if (auto err = refbox[t]->listen(port)) {
          return "RefBox port of " + model.teams[t].name + ": " + *err;
        }
      }
    }
    const bool want_gt = opt.groundtruth == ServerOptions::GroundTruth::kOn ||
                         (opt.groundtruth == ServerOptions::GroundTruth::kAuto &&
                          (opt.mode == sim::MatchMode::kRealtime || model.groundtruth.live));
    if (want_gt) {
      match::CameraOptions cameras;
      cameras.ssl_vision = opt.ssl_vision;
      cameras.worker = opt.mode == sim::MatchMode::kRealtime;
      if (auto err = core.enable_cameras(cameras)) {
        const std::string& error = *err;
        // asked for by name: the match cannot start without it; implied by realtime: it runs
        // without
        if (opt.groundtruth == ServerOptions::GroundTruth::kOn || model.groundtruth.live) {
          return "ground truth: " + error;
        }
        spdlog::warn("ground truth off: {}", error);
      } else {
        spdlog::info("ground truth on: {} cameras at {} Hz{}", model.groundtruth.cameras.size(),
                     model.groundtruth.rate_hz,
                     opt.ssl_vision ? ", SSL-Vision datagrams to " +
                                          (opt.ssl_vision->multicast ? std::string("224.5.23.2")
                                                                     : opt.ssl_vision->address) +
                                          ":" + std::to_string(opt.ssl_vision->port)
                                    : std::string());
      }
    }
    if (auto err = open_monitor()) return err;
    if (opt.wait_for_viewers > 0 && !monitor) {
      return "--wait-for-viewers needs the web monitor, which does not run";
    }
    if (opt.record) {
      std::ostringstream options;
      options << "mode=" << (opt.mode == sim::MatchMode::kSync ? "sync" : "realtime")
              << " speed=" << opt.speed << " cycle_timeout_s="
              << (opt.cycle_timeout_s ? sim::format_number(*opt.cycle_timeout_s) : "off")
              << " max_missed=" << opt.max_missed_cycles << " join_timeout_s="
              << (opt.join_timeout_s ? sim::format_number(*opt.join_timeout_s) : "off");
      Result<std::unique_ptr<wire::Recorder>> opened = wire::Recorder::open(
          opt.record_dir, model, match_info, opt.mode, opt.speed, options.str());
      if (!opened) return opened.error().message();
      recorder = std::move(*opened);
      spdlog::info("recording to {}", recorder->path());
    }
    do_accept();
    schedule_heartbeat();
    if (opt.progress && opt.progress_every_s > 0) schedule_progress();
    if (opt.join_timeout_s) {
      join_timer.expires_after(std::chrono::duration_cast<Clock::duration>(
          std::chrono::duration<double>(*opt.join_timeout_s)));
      join_timer.async_wait([self = shared_from_this()](boost::system::error_code e) {
        if (!e && self->state == v1::GAME_STATE_PRE_GAME) {
          self->start_match("join timeout: unclaimed robots stand still");
        }
      });
    }
    if (model.robots.empty())
      asio::post(io, [self = shared_from_this()] { self->start_match("no robots"); });
    return std::nullopt;
  }

  void do_accept() {
    acceptor.async_accept([self = shared_from_this()](boost::system::error_code ec, tcp::socket s) {
      if (ec) return;  // acceptor closed
      ++self->stats.connections;
      auto session = std::make_shared<Session>(std::move(s), self);
      if (auto full = self->refuse_connection(*session)) {
        session->fail(v1::ERROR_CODE_SERVER_FULL, *full, true);
      } else {
        self->sessions.insert(session);
        spdlog::info("{}: connected", session->peer);
        session->start();
      }
      self->do_accept();
    });
  }

  /// Why a new connection cannot be taken now (its role is not known yet):
  /// too many waiting for their Hello, or too many from one remote address.
  std::optional<std::string> refuse_connection(const Session& fresh) const {
    int pending = 0, same_address = 0;
    for (const SessionPtr& s : sessions) {
      pending += !s->welcomed;
      same_address += s->address == fresh.address;
    }
    if (pending >= opt.max_pending) {
      return "server full: " + std::to_string(pending) +
             " connections have not yet sent their Hello (--max-pending); try again";
    }
    boost::system::error_code ec;
    const auto address = asio::ip::make_address(fresh.address, ec);
    if (!ec && !address.is_loopback() && same_address >= opt.max_connections_per_address) {
      return "server full: " + std::to_string(same_address) + " sessions from " + fresh.address +
             " (--max-per-address)";
    }
    return std::nullopt;
  }

  /// Observer, control and referee sessions share --max-connections; agents are not counted.
  std::optional<std::string> refuse_role(const Session& fresh) const {
    int watchers = 0;
    for (const SessionPtr& s : sessions) watchers += s.get() != &fresh && s->welcomed && watches(*s);
    if (watchers < opt.max_connections) return std::nullopt;
    return "server full: " + std::to_string(watchers) +
           " observer, control and referee sessions (--max-connections); agents have their own "
           "slots";
  }

  void on_closed(const SessionPtr& s) {
    if (!sessions.erase(s)) return;
    spdlog::info("{}: disconnected", s->peer);
    if (s->robot >= 0 && owner[static_cast<std::size_t>(s->robot)].lock() == s) {
      owner[static_cast<std::size_t>(s->robot)].reset();
      release_robot(s->robot, "session of " + s->peer + " closed");
    }
  }

  // --- dispatch ---------------------------------------------------------------

  void on_frame(const SessionPtr& s, const v1::Envelope& e) {
    ++stats.frames_in;
    const std::uint64_t cycle = core.state().cycle;
    if (s->rate_cycle != cycle) {
      s->rate_cycle = cycle;
      s->frames_in_cycle = 0;
      s->rate_error_sent = false;
    }
    // a robot's first answer for the cycle is never rate-limited: a burst
    // sent before the cycle started (its answer and repeats of it) must not
    // use up the quota its answer to the new cycle needs
    const bool first_answer = e.has_command() && s->role == v1::ROLE_AGENT &&
                              e.command().cycle() == cycle &&
                              answered[static_cast<std::size_t>(s->robot)] != cycle;
    if (++s->frames_in_cycle > opt.max_frames_per_cycle && !first_answer) {
      ++stats.frames_dropped_rate;
      if (!s->rate_error_sent) {
        s->rate_error_sent = true;
        s->fail(v1::ERROR_CODE_RATE_LIMITED,
                "more than " + std::to_string(opt.max_frames_per_cycle) + " frames in cycle " +
                    std::to_string(cycle) + ": extra frames dropped",
                false);
      }
      return;
    }
    if (!s->welcomed) {
      if (!e.has_hello()) {
        s->fail(v1::ERROR_CODE_UNEXPECTED_MESSAGE, "the first message must be a Hello", true);
        return;
      }
      on_hello(s, e.hello());
      return;
    }
    switch (e.body_case()) {
      case v1::Envelope::kCommand:
        on_command(s, e.command());
        break;
      case v1::Envelope::kControl:
        on_control(s, e.control());
        break;
      case v1::Envelope::kRefereeRequest:
        on_referee_request(s, e.referee_request());
        break;
      default:
        s->fail(v1::ERROR_CODE_UNEXPECTED_MESSAGE,
                "unexpected message (field " + std::to_string(e.body_case()) + ") after Hello",
                false);
    }
  }

  void on_hello(const SessionPtr& s, const v1::Hello& h) {
    if (h.protocol_version() != proto::kProtocolVersion) {
      s->fail(v1::ERROR_CODE_PROTOCOL_VERSION,
              "protocol version " + std::to_string(h.protocol_version()) +
                  " not supported (server speaks " + std::to_string(proto::kProtocolVersion) + ")",
              true);
      return;
    }
    v1::Envelope w;
    v1::Welcome* welcome = w.mutable_welcome();
    welcome->set_protocol_version(proto::kProtocolVersion);
    switch (h.role()) {
      case v1::ROLE_AGENT: {
        const wire::AgentClaim claim = wire::resolve_agent(
            model, opt.team_tokens, h.team(), h.player_number(), h.token(), h.robot_type());
        if (!claim.robot) {
          s->fail(claim.refusal, claim.message, true);
          return;
        }
        const int team = claim.team->value;
        const int robot = claim.robot->value;
        if (owner[static_cast<std::size_t>(robot)].lock()) {
          s->fail(v1::ERROR_CODE_ROBOT_CLAIMED,
                  "player " + std::to_string(h.player_number()) + " of '" + h.team() +
                      "' is controlled by a live session",
                  true);
          return;
        }
        s->role = v1::ROLE_AGENT;
        s->robot = robot;
        s->welcome();
        owner[static_cast<std::size_t>(robot)] = s;
        inactive[static_cast<std::size_t>(robot)] = false;
        missed[static_cast<std::size_t>(robot)] = 0;
        welcome->set_team(static_cast<std::uint32_t>(team));
        welcome->set_number(h.player_number());
        *welcome->mutable_match() = match_info;
        welcome->mutable_match()->set_sim_time_s(core.state().time_s);
        s->send(w);
        emit(v1::EVENT_KIND_ROBOT_CLAIMED, claim.robot,
             "claimed by " + (h.client_name().empty() ? s->peer : h.client_name()));
        if (state == v1::GAME_STATE_PRE_GAME) {
          bool all = true;
          for (const auto& o : owner) all = all && o.lock() != nullptr;
          if (all) {
            start_when_watched();
          } else {
            spdlog::info("{} {} claimed; {}", model.teams[static_cast<std::size_t>(team)].name,
                         h.player_number(), waiting_for());
          }
        } else if (state == v1::GAME_STATE_RUNNING || state == v1::GAME_STATE_PAUSED) {
          not_reproducible(claim.robot,
                           "claimed mid-match: the cycle it joins at depends on the wall clock");
          send_percept(static_cast<std::size_t>(robot));  // it can answer the current cycle
          if (recorder) {
            recorder->percept(core.state(), static_cast<std::size_t>(robot),
                              percept_bytes[static_cast<std::size_t>(robot)]);
          }
        }
        return;
      }
      case v1::ROLE_CONTROL:
      case v1::ROLE_REFEREE:
        if (h.token() != (h.role() == v1::ROLE_CONTROL ? opt.control_token : opt.referee_token)) {
          s->fail(v1::ERROR_CODE_BAD_TOKEN,
                  h.role() == v1::ROLE_CONTROL ? "wrong control token" : "wrong referee token",
                  true);
          return;
        }
        [[fallthrough]];
      case v1::ROLE_OBSERVER:
        if (auto full = refuse_role(*s)) {
          s->fail(v1::ERROR_CODE_SERVER_FULL, *full, true);
          return;
        }
        s->role = h.role();
        s->welcome();
        *welcome->mutable_match() = match_info;
        welcome->mutable_match()->set_sim_time_s(core.state().time_s);
        s->send(w);
        s->send(world_frame());
        return;
      default:
        s->fail(v1::ERROR_CODE_UNEXPECTED_MESSAGE,
                "Hello.role must be agent, observer, control or referee", true);
    }
  }

  void on_command(const SessionPtr& s, const v1::Command& c) {
    if (s->role != v1::ROLE_AGENT) {
      s->fail(v1::ERROR_CODE_NOT_YOUR_ROBOT, "this session controls no robot", false);
      return;
    }
    const sim::RobotDef& mine = model.robots[static_cast<std::size_t>(s->robot)];
    if (c.number() != 0 &&
        (c.team() != mine.team.value || static_cast<int>(c.number()) != mine.number)) {
      s->fail(v1::ERROR_CODE_NOT_YOUR_ROBOT,
              "command for team " + std::to_string(c.team()) + " player " +
                  std::to_string(c.number()) + ": this session controls team " +
                  std::to_string(mine.team.value) + " player " + std::to_string(mine.number),
              false);
      return;
    }
    if (state != v1::GAME_STATE_RUNNING && state != v1::GAME_STATE_PAUSED) return;  // robots wait
    const auto r = static_cast<std::size_t>(s->robot);
    core.apply_command(mine.id, c);  // staged: takes effect at the cycle boundary, in robot-id order
    // for the pages: kept only while one watches (a page that comes later has it within a cycle)
    if (monitor && monitor->viewer_count() > 0 && !c.telemetry().empty()) latest_telemetry[r] = c.telemetry();
    inactive[r] = false;
    missed[r] = 0;
    if (c.cycle() == core.state().cycle) {
      if (answered[r] != c.cycle() &&
          stats.percept_to_command_us.size() < ServerStats::kMaxSamples) {
        stats.percept_to_command_us.push_back(
            std::chrono::duration<double, std::micro>(Clock::now() - percept_sent_at[r]).count());
      }
      answered[r] = c.cycle();
      // the last answer of a cycle starts the next one at once (the hot path of
      // a sync match); everywhere else the advance is posted
      pacing.on_answer();
    }
  }

  /// The robot stops: a zero command, staged like a robot's own (and logged when applied).
  void stop_robot(std::size_t r) { core.apply_stop(model.robots[r].id); }

  /// An operator's input: applied by the core now, logged there; the refusal, if any.
  std::optional<std::string> apply_operator(const std::function<void(v1::InputRecord&)>& fill,
                                            std::optional<sim::RobotId> robot = std::nullopt) {
    v1::InputRecord in;
    if (robot) wire::to_input(model, *robot, in);
    fill(in);
    std::optional<std::string> refusal = core.apply(in);
    if (!refusal && !in.has_speed()) {  // a speed changes no world
      not_reproducible(robot, "an operator's " + std::string(operator_input_name(in)) +
                                  " took effect between two cycles the wall clock chose");
    }
    return refusal;
  }

  static const char* operator_input_name(const v1::InputRecord& in) {
    if (in.has_place_ball()) return "ball placement";
    if (in.has_place_robot()) return "robot placement";
    if (in.has_referee()) return "referee command";
    return "input";
  }

  /// `frame_ready`: frame_bytes already holds this moment's world frame.
  void record_world(bool frame_ready = false) {
    if (!recorder || world_recorded_cycle == core.state().cycle) return;
    world_recorded_cycle = core.state().cycle;
    if (!frame_ready) serialize_world_frame();
    recorder->world(core.simulation(), frame_bytes);  // flushes once per simulated second
    check_recorder();
  }

  /// A failed write is said at once; the match goes on or ends as the user chose.
  void check_recorder() {
    if (!recorder || !recorder->failed() || stats.record_error) return;
    stats.record_error = *recorder->error();
    const bool stop = opt.on_record_error == ServerOptions::OnRecordError::kStop;
    spdlog::error("recording failed at {:.2f} s: {}; {}", core.state().time_s, *stats.record_error,
                  stop ? "the match ends (--on-record-error stop)"
                       : "the match goes on unrecorded (--on-record-error continue)");
    emit(v1::EVENT_KIND_RECORD_ERROR, std::nullopt,
         *stats.record_error + (stop ? "; the match ends" : "; the match goes on unrecorded"));
    if (stop) {
      pacing.stop();
      asio::post(io, [self = shared_from_this()] { self->end_match(); });
    }
  }

  void on_refbox_worldstate(int team, const std::string& peer, const std::string& json,
                            const std::optional<std::string>& refusal) {
    if (recorder) recorder->refbox(core.state(), team, peer, json, refusal);
    if (!refusal) {
      ++stats.refbox_worldstates_accepted;
      return;
    }
    ++stats.refbox_worldstates_refused;
    ++stats.client_errors;
    spdlog::warn("refbox {} ({}): worldstate refused: {}", peer, model.teams[team].name, *refusal);
    emit(v1::EVENT_KIND_CLIENT_ERROR, std::nullopt,
         "RefBox client " + peer + " of " + model.teams[team].name +
             ": worldstate refused: " + *refusal);
  }

  void on_referee_request(const SessionPtr& s, const v1::RefereeRequest& req) {
    if (s->role != v1::ROLE_REFEREE) {
      s->fail(v1::ERROR_CODE_UNEXPECTED_MESSAGE, "referee commands need the referee role", false);
      return;
    }
    const std::optional<referee::Command> command = wire::from_wire(req.command());
    if (!command) {
      s->fail(v1::ERROR_CODE_BAD_REQUEST,
              "unknown referee command " + std::to_string(static_cast<int>(req.command())), false);
      return;
    }
    if (state != v1::GAME_STATE_RUNNING && state != v1::GAME_STATE_PAUSED) {
      s->fail(v1::ERROR_CODE_REFEREE_REFUSED,
              std::string(referee::command_name(*command)) + " refused: the match is not running",
              false);
      return;
    }
    const int team = req.for_both_teams() ? referee::kBothTeams : static_cast<int>(req.team());
    if (team != referee::kBothTeams && team != 0 && team != 1) {
      s->fail(v1::ERROR_CODE_BAD_REQUEST, "team must be 0 or 1", false);
      return;
    }
    if (auto refusal = apply_operator([&](v1::InputRecord& in) { *in.mutable_referee() = req; })) {
      s->fail(v1::ERROR_CODE_REFEREE_REFUSED, *refusal, false);
      return;
    }
    v1::Envelope reply;
    reply.mutable_control_reply()->set_ok(true);
    reply.mutable_control_reply()->set_message(std::string(referee::command_name(*command)) +
                                               " given");
    s->send(reply);
    publish_referee();
  }

  void on_control(const SessionPtr& s, const v1::ControlRequest& req) {
    if (s->role != v1::ROLE_CONTROL) {
      s->fail(v1::ERROR_CODE_UNEXPECTED_MESSAGE, "control requests need the control role", false);
      return;
    }
    const auto [ok, what] = control(req);
    if (!ok) {
      s->fail(v1::ERROR_CODE_BAD_REQUEST, what, false);
      return;
    }
    v1::Envelope reply;
    reply.mutable_control_reply()->set_ok(true);
    reply.mutable_control_reply()->set_message(what);
    s->send(reply);
  }

  /// A control request, from a control session or the monitor's page (both
  /// checked the control token): done or refused, in words.
  std::pair<bool, std::string> control(const v1::ControlRequest& req) {
    auto result = control_once(req);
    if (monitor) monitor->frame_changed();  // paused, stepped, placed: the page shows it
    return result;
  }

  std::pair<bool, std::string> control_once(const v1::ControlRequest& req) {
    auto answer = [](bool ok, std::string msg) { return std::make_pair(ok, std::move(msg)); };
    switch (req.request_case()) {
      case v1::ControlRequest::kPause:
        if (state != v1::GAME_STATE_RUNNING)
          return answer(false, "pause: the match is not running");
        state = v1::GAME_STATE_PAUSED;
        pacing.stop();
        emit(v1::EVENT_KIND_PAUSED, std::nullopt, "paused by control");
        return answer(true, "paused");
      case v1::ControlRequest::kResume:
        if (state != v1::GAME_STATE_PAUSED) return answer(false, "resume: the match is not paused");
        state = v1::GAME_STATE_RUNNING;
        emit(v1::EVENT_KIND_RESUMED, std::nullopt, "resumed by control");
        pacing.start();
        return answer(true, "resumed");
      case v1::ControlRequest::kStepCycles: {
        if (state != v1::GAME_STATE_PAUSED) return answer(false, "step: pause the match first");
        if (req.step_cycles() == 0 || req.step_cycles() > 100000) {
          return answer(false, "step: 1 to 100000 cycles");
        }
        for (std::uint32_t k = 0; k < req.step_cycles() && state == v1::GAME_STATE_PAUSED; ++k) {
          advance();
        }
        return answer(true, "stepped to cycle " + std::to_string(core.state().cycle));
      }
      case v1::ControlRequest::kSpeed:
        if (auto refusal = apply_operator([&](v1::InputRecord& in) { in.set_speed(req.speed()); })) {
          return answer(false, *refusal);
        }
        opt.speed = req.speed();
        pacing.set_speed(opt.speed);
        if (state == v1::GAME_STATE_RUNNING) pacing.start();
        return answer(true, "speed " + speed_words(opt.speed));
      case v1::ControlRequest::kPlaceBall:
        if (auto refusal = apply_operator(
                [&](v1::InputRecord& in) { *in.mutable_place_ball() = req.place_ball(); })) {
          return answer(false, *refusal);
        }
        emit(v1::EVENT_KIND_PLACED, std::nullopt, "ball placed by control");
        return answer(true, "ball placed");
      case v1::ControlRequest::kPlaceRobot: {
        const auto& r = req.place_robot();
        const std::optional<sim::RobotId> robot = wire::find_robot(model, r.team(), r.number());
        if (!robot) return answer(false, "place_robot: no such team and player");
        if (auto refusal = apply_operator(
                [&](v1::InputRecord& in) { *in.mutable_place_robot() = r.pose(); }, robot)) {
          return answer(false, *refusal);
        }
        emit(v1::EVENT_KIND_PLACED, robot, "robot placed by control");
        return answer(true, "robot placed");
      }
      case v1::ControlRequest::kSeekS:
        return answer(false, "a live match cannot seek; seek is for replays (midsize-replay play)");
      default:
        return answer(false, "empty control request");
    }
  }

  // --- the match loop -----------------------------------------------------------

  /// Every robot is claimed: the match starts, once as many pages watch as asked for.
  void start_when_watched() {
    const std::size_t watching = monitor ? monitor->viewer_count() : 0;
    if (opt.wait_for_viewers > 0 && watching < static_cast<std::size_t>(opt.wait_for_viewers)) {
      spdlog::info("every robot is claimed; waiting for {} more monitor viewer(s) (--wait-for-viewers)",
                   opt.wait_for_viewers - static_cast<int>(watching));
      return;
    }
    start_match(opt.wait_for_viewers > 0
                    ? "every robot is claimed and " + std::to_string(watching) + " pages watch"
                    : std::string("every robot is claimed"));
  }

  void start_match(const std::string& why) {
    if (state != v1::GAME_STATE_PRE_GAME) return;
    join_timer.cancel();
    state = v1::GAME_STATE_RUNNING;
    for (std::size_t r = 0; r < owner.size(); ++r) {
      if (!owner[r].lock()) inactive[r] = true;  // unclaimed: stands still
    }
    started_at = Clock::now();
    emit(v1::EVENT_KIND_MATCH_STARTED, std::nullopt, why);
    if (opt.mode == sim::MatchMode::kRealtime) {
      not_reproducible(std::nullopt,
                       "realtime mode: cycles follow the wall clock, so the cycle a command takes "
                       "effect in depends on the machine and the network");
    }
    const auto unclaimed = std::count_if(owner.begin(), owner.end(),
                                         [](const auto& o) { return o.lock() == nullptr; });
    if (unclaimed > 0 && !model.robots.empty()) {
      not_reproducible(std::nullopt, "the match started on the join time-out (wall clock) with " +
                                         std::to_string(unclaimed) + " of " +
                                         std::to_string(owner.size()) + " robots unclaimed");
    }
    core.start();
    publish_referee();
    send_cycle_outputs();
    pacing.start();
  }

  bool active(std::size_t r) const { return !inactive[r] && owner[r].lock() != nullptr; }

  /// What a cycle is, for the pacing (detail/pacing.hpp), which says when one runs.
  detail::Pacing::Hooks pacing_hooks() {
    detail::Pacing::Hooks h;
    h.running = [this] { return state == v1::GAME_STATE_RUNNING; };
    h.cycle = [this] { return core.state().cycle; };
    h.all_answered = [this] { return all_answered(); };
    h.advance = [this](bool send) { advance(send); };
    h.send_outputs = [this] { send_cycle_outputs(); };
    h.timed_out = [this] { on_cycle_timeout(); };
    h.lateness = [this](double ms) {
      if (stats.realtime_lateness_ms.size() < ServerStats::kMaxSamples) {
        stats.realtime_lateness_ms.push_back(ms);
      }
    };
    return h;
  }

  void on_cycle_timeout() {
    for (std::size_t r = 0; r < owner.size(); ++r) {
      if (!active(r) || answered[r] == core.state().cycle) continue;
      ++stats.cycle_timeouts;
      emit(v1::EVENT_KIND_CYCLE_TIMEOUT, model.robots[r].id,
           "no command within " + sim::format_number(*opt.cycle_timeout_s) + " s: last command kept");
      if (!timed_out_once[r]) {  // every robot's first time-out is a reason
        timed_out_once[r] = true;
        not_reproducible(model.robots[r].id,
                         "a cycle time-out (wall clock) let the match go on without this robot's "
                         "command: its last one was kept");
      }
      if (++missed[r] >= opt.max_missed_cycles) {
        inactive[r] = true;
        stop_robot(r);
        emit(v1::EVENT_KIND_ROBOT_INACTIVE, model.robots[r].id,
             std::to_string(missed[r]) + " cycles missed: robot stopped");
      }
    }
  }

  /// Sync: every active robot has answered the current cycle.
  bool all_answered() const {
    const std::uint64_t cycle = core.state().cycle;
    for (std::size_t r = 0; r < owner.size(); ++r) {
      if (active(r) && answered[r] != cycle) return false;
    }
    return true;
  }

  void advance(bool send = true) {
    if (stats.record_error && opt.on_record_error == ServerOptions::OnRecordError::kStop) return;
    core.advance_cycle();
    ++stats.cycles;
    publish_referee();
    // realtime: recorded now, before commands that arrive in the lead take effect in this
    // cycle; sync: after the percepts are out, off the critical path (send_cycle_outputs)
    if (!send) record_world();
    if (core.state().cycle >= total_cycles || core.game_over()) {
      if (send) record_world();
      process_groundtruth(/*last=*/true);
      end_match();
      return;
    }
    if (send) send_cycle_outputs();
    process_groundtruth();
  }

  /// The camera frames of the cycle just stepped: rendered and detected now
  /// that the percepts are out, then to observers, the log and SSL-Vision.
  void process_groundtruth(bool last = false) {
    match::Cameras* gt = core.cameras();
    if (!gt) return;
    for (v1::GroundTruthRecord& rec : last ? gt->finish() : gt->process()) {
      ++stats.groundtruth_frames;
      if (recorder) recorder->groundtruth(core.state(), rec);
      // framed once for every observer, as the world frames are
      gt_frame.clear();
      proto::append_envelope_field(v1::Envelope::kGroundtruthFieldNumber,
                                   rec.frame().SerializeAsString(), gt_frame);
      for (const SessionPtr& s : sessions) {
        if (watches(*s)) s->send_frame(gt_frame);
      }
    }
    stats.ssl_vision_datagrams = gt->ssl_datagrams();
    stats.groundtruth_dropped = gt->dropped();
  }

  /// The referee's decisions since the last call go to observers and both
  /// RefBox ports; its state is what the next percepts carry.
  void publish_referee() {
    for (const referee::Event& e : core.take_referee_events()) {
      v1::Envelope env;
      wire::to_wire(e, core.state(), *env.mutable_event());
      if (recorder) recorder->event(core.state(), env.event());
      monitor_event(env.event());
      spdlog::info("referee t={:.2f} {}{}{}: {}", e.time_s, e.proposal ? "(proposal) " : "",
                   referee::command_name(e.command),
                   e.team >= 0 ? " " + model.teams[e.team].name : std::string(), e.reason);
      for (const SessionPtr& s : sessions) {
        if (watches(*s)) {
          s->send(env);
        }
      }
      if (e.proposal || e.command == referee::Command::kNone) continue;
      gameover_sent = gameover_sent || e.command == referee::Command::kGameOver;
      const std::string message = referee::refbox::command_message(
          e.command, e.team >= 0 ? refbox_team_id(e.team) : std::string());
      for (auto& port : refbox) {
        if (port) port->broadcast(message);
      }
    }
    refresh_referee_state();
  }

  void refresh_referee_state() { wire::to_wire(core.referee().state(), state, referee_wire); }

  const std::string& refbox_team_id(int team) const { return model.referee.refbox_team_id[team]; }

  void send_cycle_outputs() {
    for (std::size_t r = 0; r < owner.size(); ++r) {
      if (owner[r].lock()) send_percept(r);
    }
    // the world frame is built and serialized once, for every observer and the log
    const bool watched = std::any_of(sessions.begin(), sessions.end(),
                                     [](const SessionPtr& s) { return watches(*s); });
    if (watched || recorder) serialize_world_frame();
    if (watched) {
      world_frame_envelope.clear();
      proto::append_envelope_field(v1::Envelope::kWorldFieldNumber, frame_bytes,
                                   world_frame_envelope);
      for (const SessionPtr& s : sessions) {
        if (watches(*s)) {
          s->send_frame(world_frame_envelope);
        }
      }
    }
    if (monitor) monitor->frame_changed();  // built only when a page is ready for it
    if (recorder) {
      // recording waits until every robot has its percept: it is off the cycle's critical path
      record_world(/*frame_ready=*/true);
      for (std::size_t r = 0; r < owner.size(); ++r) {
        if (percept_sent_cycle[r] == core.state().cycle) {
          recorder->percept(core.state(), r, percept_bytes[r]);
        }
      }
    }
  }

  /// Observer, control and referee sessions all see the world frames and events.
  static bool watches(const Session& s) {
    return s.role == v1::ROLE_OBSERVER || s.role == v1::ROLE_CONTROL || s.role == v1::ROLE_REFEREE;
  }

  void serialize_world_frame() { world_frame().world().SerializeToString(&frame_bytes); }

  void send_percept(std::size_t r) {
    SessionPtr s = owner[r].lock();
    if (!s) return;
    v1::Percept& p = percept_scratch;
    p.Clear();
    wire::to_wire(core.percept(sim::RobotId{static_cast<std::uint8_t>(r)}), referee_wire, p);
    const match::Cameras* gt = core.cameras();
    if (gt && model.groundtruth.global_state && gt->latest())
      *p.mutable_global_state() = *gt->latest();
    // serialized once, for the robot (framed as Envelope.percept = 4) and the log alike
    std::string& bytes = percept_bytes[r];
    p.SerializeToString(&bytes);
    percept_frame.clear();
    proto::append_envelope_field(v1::Envelope::kPerceptFieldNumber, bytes, percept_frame);
    s->send_frame(percept_frame);
    percept_sent_cycle[r] = core.state().cycle;
    percept_sent_at[r] = Clock::now();
  }

  v1::Envelope world_frame() const {
    v1::Envelope e;
    wire::to_wire(model, core.state(), referee_wire, *e.mutable_world());
    for (int k = 0; k < e.world().robots_size(); ++k) {
      e.mutable_world()->mutable_robots(k)->set_active(active(static_cast<std::size_t>(k)));
    }
    return e;
  }

  void release_robot(int robot, const std::string& why) {
    const auto r = static_cast<std::size_t>(robot);
    stop_robot(r);
    emit(v1::EVENT_KIND_ROBOT_RELEASED, model.robots[r].id, why + ": robot stopped");
    if (state == v1::GAME_STATE_RUNNING || state == v1::GAME_STATE_PAUSED) {
      not_reproducible(model.robots[r].id,
                       "released mid-match: the cycle it stopped at depends on the wall clock");
    }
    pacing.maybe_advance();  // no longer waited for
  }

  void emit(v1::EventKind kind, std::optional<sim::RobotId> robot, const std::string& text) {
    v1::Envelope e;
    v1::MatchEvent* ev = e.mutable_event();
    wire::to_event(model, core.state(), kind, robot, text, *ev);
    spdlog::info("event t={:.2f} {} {}{}", ev->sim_time_s(), v1::EventKind_Name(kind),
                 robot ? "robot " + std::to_string(robot->value) + ": " : "", text);
    for (const SessionPtr& s : sessions) {
      if (watches(*s)) s->send(e);
    }
    if (recorder) recorder->event(core.state(), e.event());
    monitor_event(e.event());
  }

  // --- heartbeats ------------------------------------------------------------------

  /// An agent that has had no percept for a heartbeat interval (paused, a
  /// sync cycle waiting for another robot, pre-game) hears that the server is
  /// alive and why it waits, so it keeps its robot instead of reconnecting.
  void schedule_heartbeat() {
    // ticks at half the interval: no agent goes longer than 1.5 intervals unheard
    heartbeat_timer.expires_after(std::chrono::duration_cast<Clock::duration>(
        std::chrono::duration<double>(0.5 * opt.heartbeat_interval_s)));
    heartbeat_timer.async_wait([weak = weak_from_this()](boost::system::error_code ec) {
      const auto self = weak.lock();
      if (ec || !self || self->state == v1::GAME_STATE_ENDED) return;
      self->send_heartbeats();
      self->schedule_heartbeat();
    });
  }

  /// Progress for whoever runs the server, every `progress_every_s` wall
  /// seconds (for people only: nothing the match does depends on it).
  void schedule_progress() {
    progress_timer.expires_after(std::chrono::duration_cast<Clock::duration>(
        std::chrono::duration<double>(opt.progress_every_s)));
    progress_timer.async_wait([weak = weak_from_this()](boost::system::error_code ec) {
      const auto self = weak.lock();
      if (ec || !self || self->state == v1::GAME_STATE_ENDED) return;
      const sim::RefereeDef& r = self->model.referee;
      self->opt.progress(self->core.state().time_s, 2.0 * r.half_duration_s + r.half_time_break_s);
      self->schedule_progress();
    });
  }

  void send_heartbeats() {
    const auto now = Clock::now();
    const auto interval = std::chrono::duration_cast<Clock::duration>(
        std::chrono::duration<double>(opt.heartbeat_interval_s));
    std::optional<v1::Envelope> beat;
    for (std::size_t r = 0; r < owner.size(); ++r) {
      const SessionPtr s = owner[r].lock();
      if (!s || now - std::max(percept_sent_at[r], heartbeat_sent_at[r]) < interval) continue;
      if (!beat) {
        beat.emplace();
        v1::Heartbeat* h = beat->mutable_heartbeat();
        h->set_state(state);
        h->set_sim_time_s(core.state().time_s);
        h->set_waiting_for(waiting_for());
      }
      s->send(*beat);
      heartbeat_sent_at[r] = now;
    }
  }

  /// Why no cycle runs, in words.
  std::string waiting_for() const {
    if (state == v1::GAME_STATE_PAUSED) return "paused by control";
    std::string robots;
    for (std::size_t r = 0; r < owner.size(); ++r) {
      const bool waited = state == v1::GAME_STATE_PRE_GAME
                              ? owner[r].lock() == nullptr
                              : active(r) && answered[r] != core.state().cycle;
      if (!waited) continue;
      const sim::RobotDef& d = model.robots[r];
      robots += (robots.empty() ? "" : ", ") + model.teams[d.team.value].name + " " +
                std::to_string(d.number);
    }
    if (state == v1::GAME_STATE_PRE_GAME) return "robots to be claimed: " + robots;
    return robots.empty() ? "the next cycle" : "the answers of " + robots;
  }

  /// What a client did wrong goes to observers and the log as a CLIENT_ERROR
  /// event: one per session, error code and simulated second at most (a
  /// client that errs every frame must not flood the log); the next one says
  /// how many were only counted.
  void client_error(Session& s, v1::ErrorCode code, const std::string& message) {
    const auto second = static_cast<std::int64_t>(std::floor(core.state().time_s + 1e-9));
    // connections that never said Hello (refused, silent) share one budget:
    // a flood of connections must not flood the log either
    auto& budget = s.welcomed ? s.error_events : anonymous_error_events;
    auto [it, fresh] = budget.try_emplace(static_cast<int>(code), second - 1, 0);
    if (!fresh && it->second.first == second) {
      ++it->second.second;
      return;
    }
    const int suppressed = it->second.second;
    it->second = {second, 0};
    std::optional<sim::RobotId> robot;
    if (s.role == v1::ROLE_AGENT && s.robot >= 0) robot = model.robots[s.robot].id;
    std::string text = s.peer + ": " + v1::ErrorCode_Name(code) + ": " + message;
    if (suppressed > 0) {
      text += " (" + std::to_string(suppressed) + " more of this kind counted before, not shown)";
    }
    emit(v1::EVENT_KIND_CLIENT_ERROR, robot, text);
  }

  /// Something that depends on the wall clock changed the match: a second
  /// run with the same seed and bots could differ from this one. Said once
  /// per occurrence, with the cycle, to observers and the log.
  void not_reproducible(std::optional<sim::RobotId> robot, const std::string& why) {
    std::string line = "cycle " + std::to_string(core.state().cycle) + ": ";
    if (robot) {
      const sim::RobotDef& def = model.robots[robot->value];
      line += model.teams[def.team.value].name + " " + std::to_string(def.number) + ": ";
    }
    stats.not_reproducible.push_back(line + why);
    emit(v1::EVENT_KIND_NOT_REPRODUCIBLE, robot, why);
  }

  void end_match() {
    if (state == v1::GAME_STATE_ENDED) return;
    state = v1::GAME_STATE_ENDED;
    refresh_referee_state();
    stats.running_wall_s = std::chrono::duration<double>(Clock::now() - started_at).count();
    pacing.stop();
    join_timer.cancel();
    heartbeat_timer.cancel();
    progress_timer.cancel();
    emit(v1::EVENT_KIND_MATCH_ENDED, std::nullopt,
         "match over after " + sim::format_number(core.state().time_s) + " s");
    // agents hear of the end too, so a bot can tell it from a dropped connection
    v1::Envelope over;
    wire::to_event(model, core.state(), v1::EVENT_KIND_MATCH_ENDED, std::nullopt, "match over",
                   *over.mutable_event());
    for (const SessionPtr& s : sessions) {
      if (s->role == v1::ROLE_AGENT) s->send(over);
    }
    const v1::Envelope frame = world_frame();
    for (const SessionPtr& s : sessions) {
      if (watches(*s)) s->send(frame);
    }
    boost::system::error_code ec;
    acceptor.close(ec);
    const std::vector<SessionPtr> all(sessions.begin(), sessions.end());
    for (const SessionPtr& s : all) s->close_after_flush();
    // a match ended by its duration or a signal ends for the teams' base stations too
    if (!gameover_sent) {
      const std::string over = referee::refbox::command_message(referee::Command::kGameOver, "");
      for (auto& port : refbox) {
        if (port) port->broadcast(over);
      }
      gameover_sent = true;
    }
    for (auto& port : refbox) {
      if (port) port->close();
    }
    if (monitor) {
      monitor->frame_changed();
      // the last frame leaves first; a page that has not taken it goes anyway
      monitor->close();
    }
    if (recorder) {
      recorder->flush();  // the last records: their failure is reported too
      check_recorder();
      record_path = recorder->finish(core.referee().state().score[0],
                                     core.referee().state().score[1]);
      spdlog::info("recorded to {}", record_path);
      recorder.reset();
    }
    if (opt.stop_at_end) {
      // give the last frames a moment to leave, then let run() return
      end_timer.expires_after(std::chrono::milliseconds(300));
      end_timer.async_wait(
          [self = shared_from_this()](boost::system::error_code) { self->io.stop(); });
    }
  }

  asio::io_context& io;
  const sim::MatchModel& model;
  ServerOptions opt;
  tcp::acceptor acceptor;
  match::MatchCore core;  // the match: simulation, referee, cameras
  v1::RefereeState referee_wire;  // the referee's state as the next percepts carry it
  std::unique_ptr<detail::RefBoxPort> refbox[2];
  bool gameover_sent = false;  // the teams' ports have heard GAMEOVER
  ErrorEventBudget anonymous_error_events;  // the CLIENT_ERROR events of connections without a Hello
  std::unique_ptr<wire::Recorder> recorder;  // null with --no-record
  std::string gt_frame;                        // scratch: a framed GroundTruthFrame envelope
  std::string record_path;                     // the log's final path, once the match ended
  detail::Pacing pacing;  // when the next cycle runs
  asio::steady_timer join_timer, end_timer, heartbeat_timer, progress_timer;
  v1::GameState state = v1::GAME_STATE_PRE_GAME;
  std::vector<std::weak_ptr<Session>> owner;  // by RobotId
  std::vector<bool> inactive;           // claimed robots that stopped answering, unclaimed ones
  std::vector<int> missed;              // consecutive cycle timeouts
  std::vector<bool> timed_out_once;     // a cycle time-out has fired for the robot
  std::vector<std::uint64_t> answered;  // last cycle each robot answered
  std::vector<Clock::time_point> percept_sent_at;  // when each robot's percept was written
  std::vector<Clock::time_point> heartbeat_sent_at;  // when each robot's agent last heard a Heartbeat
  std::set<SessionPtr> sessions;
  std::uint64_t total_cycles = 0;
  Clock::time_point started_at;
  v1::MatchInfo match_info;
  std::unique_ptr<net::Monitor> monitor;           // the web monitor; null without
  std::vector<std::string> latest_telemetry;        // by RobotId: the last command's, for the page
  std::deque<v1::MatchEvent> recent_events;         // the last events, for a new page's hello
  v1::Percept percept_scratch;
  std::vector<std::string> percept_bytes;         // by RobotId: the last percept, serialized
  std::vector<std::uint64_t> percept_sent_cycle;  // by RobotId: the cycle it was sent in
  std::uint64_t world_recorded_cycle = ~0ULL;     // the last cycle with a world record
  std::string percept_frame, frame_bytes, world_frame_envelope;
  ServerStats stats;
};

MatchServer::MatchServer(boost::asio::io_context& io, const sim::MatchModel& model,
                         ServerOptions options)
    : impl_(std::make_shared<Impl>(io, model, std::move(options))) {}

MatchServer::~MatchServer() {
  // break the server <-> session reference cycle; handlers still queued in
  // the io_context hold the rest and go with it
  const std::vector<Impl::SessionPtr> all(impl_->sessions.begin(), impl_->sessions.end());
  for (const auto& s : all) s->close_now();
  impl_->sessions.clear();
  boost::system::error_code ec;
  impl_->acceptor.close(ec);
  impl_->pacing.stop();
  impl_->join_timer.cancel();
  impl_->end_timer.cancel();
  impl_->heartbeat_timer.cancel();
  impl_->progress_timer.cancel();
  impl_->monitor.reset();
}

std::optional<std::string> MatchServer::listen() { return impl_->listen(); }
std::uint16_t MatchServer::port() const { return impl_->acceptor.local_endpoint().port(); }
std::string MatchServer::monitor_url() const {
  return impl_->monitor ? impl_->monitor->url() : std::string();
}
std::uint16_t MatchServer::refbox_port(int team) const {
  return impl_->refbox[team] ? impl_->refbox[team]->port() : 0;
}
const ServerOptions& MatchServer::options() const { return impl_->opt; }
const ServerStats& MatchServer::stats() const { return impl_->stats; }

void MatchServer::stop() {
  if (impl_->state != v1::GAME_STATE_ENDED) impl_->end_match();
}

bool MatchServer::groundtruth_live() const { return impl_->core.cameras() != nullptr; }

std::string MatchServer::record_path() const {
  if (impl_->recorder) return impl_->recorder->path();
  return impl_->record_path;
}

std::string MatchServer::summary() const {
  const sim::WorldState& w = impl_->core.state();
  std::ostringstream os;
  os << "midsize-server: match '" << impl_->model.name << "' ended at " << w.time_s
     << " s sim time, " << impl_->stats.cycles << " cycles, " << impl_->stats.connections
     << " connections, " << impl_->stats.client_errors << " client errors, "
     << impl_->stats.cycle_timeouts << " cycle timeouts, "
     << (impl_->stats.reproducible()
             ? std::string("reproducible")
             : "NOT reproducible (" + std::to_string(impl_->stats.not_reproducible.size()) +
                   (impl_->stats.not_reproducible.size() == 1 ? " reason" : " reasons") +
                   ", first: " + impl_->stats.not_reproducible.front() + ")")
     << ", score "
     << impl_->model.teams[0].name << " " << impl_->core.referee().state().score[0] << ":"
     << impl_->core.referee().state().score[1] << " " << impl_->model.teams[1].name;
  if (impl_->core.cameras()) {
    os << ", ground truth " << impl_->stats.groundtruth_frames << " frames ("
       << impl_->stats.groundtruth_dropped << " dropped, " << impl_->stats.ssl_vision_datagrams
       << " SSL-Vision datagrams)";
  }
  if (impl_->stats.record_error) os << ", RECORDING FAILED: " << *impl_->stats.record_error;
  os << ", world hash " << std::hex << impl_->core.hash();
  return os.str();
}

}  // namespace midsize::server
