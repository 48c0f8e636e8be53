#include "midsize/client/connection.hpp"

#include <sys/socket.h>
#include <sys/time.h>

#include <boost/asio.hpp>
#include <cerrno>

#include "midsize/proto/frame.hpp"

namespace midsize::client {

namespace asio = boost::asio;
using tcp = asio::ip::tcp;

struct Connection::Impl {
  asio::io_context io;
  tcp::socket socket{io};
  proto::FrameDecoder decoder;
  std::string out;
  // the SO_RCVTIMEO last set; the kernel timer is re-armed only when it changes
  std::chrono::milliseconds receive_timeout{-1};
};

Connection::Connection() : impl_(std::make_unique<Impl>()) {}
Connection::~Connection() = default;

std::optional<std::string> Connection::connect(const std::string& host, std::uint16_t port) {
  boost::system::error_code ec;
  tcp::resolver resolver(impl_->io);
  const auto endpoints = resolver.resolve(host, std::to_string(port), ec);
  if (ec) return "cannot resolve " + host + ": " + ec.message();
  asio::connect(impl_->socket, endpoints, ec);
  if (ec) return "cannot connect to " + host + ":" + std::to_string(port) + ": " + ec.message();
  impl_->socket.set_option(tcp::no_delay(true), ec);
  impl_->decoder = proto::FrameDecoder();
  impl_->receive_timeout = std::chrono::milliseconds(-1);
  return std::nullopt;
}

bool Connection::send(const v1::Envelope& envelope) {
  impl_->out.clear();
  proto::append_frame(envelope, impl_->out);
  return send_raw(impl_->out);
}

bool Connection::send_raw(std::string_view bytes) {
  boost::system::error_code ec;
  asio::write(impl_->socket, asio::buffer(bytes.data(), bytes.size()), ec);
  return !ec;
}

Received Connection::receive(v1::Envelope& out, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    switch (impl_->decoder.next()) {
      case proto::FrameDecoder::Status::kFrame:
        return proto::parse_envelope(impl_->decoder.body(), out) ? Received::kEnvelope
                                                                 : Received::kBadFrame;
      case proto::FrameDecoder::Status::kTooLarge:
      case proto::FrameDecoder::Status::kBadPrefix:
        return Received::kBadFrame;
      case proto::FrameDecoder::Status::kNeedMore:
        break;
    }
    if (!impl_->socket.is_open()) return Received::kClosed;
    // whole milliseconds, rounded up: the kernel timer is re-armed only when they change
    const auto left =
        std::chrono::ceil<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) return Received::kTimeout;
    // one blocking read with the kernel's time limit: a bot waiting for its
    // percept costs one system call per frame, not a poll and two reads
    if (left != impl_->receive_timeout) {
      const timeval tv{static_cast<time_t>(left.count() / 1000),
                       static_cast<suseconds_t>(left.count() % 1000 * 1000)};
      ::setsockopt(impl_->socket.native_handle(), SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
      impl_->receive_timeout = left;
    }
    char buf[16 * 1024];
    const ssize_t got = ::recv(impl_->socket.native_handle(), buf, sizeof buf, 0);
    if (got > 0) {
      impl_->decoder.feed(buf, static_cast<std::size_t>(got));
      continue;
    }
    if (got == 0 || (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR)) {
      return Received::kClosed;
    }
    // timed out or interrupted: the deadline check above decides
  }
}

void Connection::close() {
  boost::system::error_code ec;
  impl_->socket.shutdown(tcp::socket::shutdown_both, ec);
  impl_->socket.close(ec);
}

bool Connection::is_open() const { return impl_->socket.is_open(); }

std::optional<std::string> AgentSession::join(const std::string& host, std::uint16_t port,
                                              const AgentIdentity& who,
                                              std::chrono::milliseconds timeout) {
  if (conn_.is_open()) conn_.close();
  last_error_.reset();
  match_ended_ = false;
  host_ = host;
  port_ = port;
  if (auto err = conn_.connect(host, port)) return err;
  v1::Envelope hello;
  v1::Hello* h = hello.mutable_hello();
  h->set_protocol_version(proto::kProtocolVersion);
  h->set_role(v1::ROLE_AGENT);
  h->set_team(who.team);
  h->set_player_number(who.number);
  h->set_token(who.token);
  h->set_client_name(who.client_name);
  h->set_robot_type(who.robot_type);
  if (!conn_.send(hello)) return "cannot send Hello";
  v1::Envelope reply;
  switch (conn_.receive(reply, timeout)) {
    case Received::kEnvelope:
      break;
    case Received::kTimeout:
      return "no answer to Hello";
    case Received::kClosed:
      return "server closed the connection";
    case Received::kBadFrame:
      return "server sent a bad frame";
  }
  if (reply.has_error()) {
    last_error_ = reply.error();
    return reply.error().message();
  }
  if (!reply.has_welcome()) return "server answered Hello with something other than Welcome";
  welcome_ = reply.welcome();
  last_heard_ = std::chrono::steady_clock::now();
  return std::nullopt;
}

Received AgentSession::next_percept(v1::Percept& out, std::chrono::milliseconds timeout) {
  v1::Envelope e;
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    const auto left = std::max(std::chrono::milliseconds(0),
                               std::chrono::duration_cast<std::chrono::milliseconds>(
                                   deadline - std::chrono::steady_clock::now()));
    const Received r = conn_.receive(e, left);
    if (r != Received::kEnvelope) return r;
    last_heard_ = std::chrono::steady_clock::now();
    if (e.has_heartbeat()) {
      last_heartbeat_ = e.heartbeat();
      continue;
    }
    if (e.has_percept()) {
      out.Swap(e.mutable_percept());
      return Received::kEnvelope;
    }
    if (e.has_error()) last_error_ = e.error();
    if (e.has_event() && e.event().kind() == v1::EVENT_KIND_MATCH_ENDED) {
      match_ended_ = true;
      return Received::kClosed;
    }
  }
}

bool AgentSession::send(const v1::Command& command) {
  v1::Envelope e;
  *e.mutable_command() = command;
  return conn_.send(e);
}

}  // namespace midsize::client
