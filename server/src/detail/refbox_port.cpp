#include "detail/refbox_port.hpp"

#include <spdlog/spdlog.h>

#include <array>
#include <deque>

#include "midsize/referee/refbox.hpp"

namespace midsize::server::detail {

namespace asio = boost::asio;
using tcp = asio::ip::tcp;
namespace refbox = referee::refbox;

namespace {
// a team client that stops reading is dropped once this much waits for it
constexpr std::size_t kMaxQueuedBytes = 1u << 20;
}  // namespace

class RefBoxPort::Client : public std::enable_shared_from_this<Client> {
 public:
  using Set = std::set<std::shared_ptr<Client>>;
  Client(tcp::socket s, std::weak_ptr<Set> owner, WorldStateHandler on_worldstate)
      : socket_(std::move(s)), owner_(std::move(owner)), on_worldstate_(on_worldstate) {
    boost::system::error_code ec;
    const auto ep = socket_.remote_endpoint(ec);
    peer = ec ? std::string("?") : ep.address().to_string() + ":" + std::to_string(ep.port());
    socket_.set_option(tcp::no_delay(true), ec);
  }

  void start() { do_read(); }

  void send(const std::string& message) {
    if (closed_) return;
    if (queued_ + message.size() > kMaxQueuedBytes) {
      spdlog::warn("refbox {}: not reading, {} bytes queued: dropped", peer, queued_);
      close_now();
      return;
    }
    queued_ += message.size();
    queue_.push_back(message);
    if (!writing_) do_write();
  }

  void close_after_flush() {
    closing_ = true;
    if (!writing_) close_now();
  }

  std::string peer;

 private:
  void do_read() {
    socket_.async_read_some(asio::buffer(buf_), [self = shared_from_this()](
                                                    boost::system::error_code ec, std::size_t n) {
      if (self->closed_) return;
      if (ec) {
        spdlog::info("refbox {}: disconnected", self->peer);
        self->close_now();
        return;
      }
      self->splitter_.feed(self->buf_.data(), n);
      std::string message;
      for (;;) {
        const auto status = self->splitter_.next(message);
        if (status == refbox::MessageSplitter::Status::kNeedMore) break;
        if (status == refbox::MessageSplitter::Status::kTooLong) {
          spdlog::warn("refbox {}: over {} bytes without a NUL terminator: dropped", self->peer,
                       refbox::kMaxMessageBytes);
          self->send(refbox::error_message("message over " +
                                           std::to_string(refbox::kMaxMessageBytes) +
                                           " bytes without a NUL terminator: connection closed"));
          self->close_after_flush();
          return;
        }
        if (message.empty()) continue;  // a stray NUL
        const std::optional<std::string> refusal = refbox::check_worldstate(message);
        if (refusal) self->send(refbox::error_message("worldstate refused: " + *refusal));
        self->on_worldstate_(self->peer, message, refusal);
      }
      self->do_read();
    });
  }

  void do_write() {
    writing_ = true;
    asio::async_write(socket_, asio::buffer(queue_.front()),
                      [self = shared_from_this()](boost::system::error_code ec, std::size_t) {
                        self->writing_ = false;
                        if (self->closed_) return;
                        if (ec) {
                          self->close_now();
                          return;
                        }
                        self->queued_ -= self->queue_.front().size();
                        self->queue_.pop_front();
                        if (!self->queue_.empty()) {
                          self->do_write();
                        } else if (self->closing_) {
                          self->close_now();
                        }
                      });
  }

  void close_now() {
    if (closed_) return;
    closed_ = true;
    boost::system::error_code ec;
    socket_.shutdown(tcp::socket::shutdown_both, ec);
    socket_.close(ec);
    // posted: broadcast() may be iterating over the set
    asio::post(socket_.get_executor(), [self = shared_from_this()] {
      if (auto set = self->owner_.lock()) set->erase(self);
    });
  }

  tcp::socket socket_;
  std::weak_ptr<Set> owner_;
  WorldStateHandler on_worldstate_;
  std::array<char, 8192> buf_{};
  refbox::MessageSplitter splitter_;
  std::deque<std::string> queue_;
  std::size_t queued_ = 0;
  bool writing_ = false;
  bool closing_ = false;
  bool closed_ = false;
};

RefBoxPort::RefBoxPort(asio::io_context& io, std::string team_id, WorldStateHandler on_worldstate)
    : io_(io),
      acceptor_(io),
      team_id_(std::move(team_id)),
      on_worldstate_(std::move(on_worldstate)),
      clients_(std::make_shared<std::set<std::shared_ptr<Client>>>()) {}

RefBoxPort::~RefBoxPort() {
  boost::system::error_code ec;
  acceptor_.close(ec);
}

std::optional<std::string> RefBoxPort::listen(std::uint16_t port) {
  boost::system::error_code ec;
  const tcp::endpoint ep(asio::ip::address_v4::loopback(), port);
  acceptor_.open(ep.protocol(), ec);
  if (!ec) acceptor_.set_option(tcp::acceptor::reuse_address(true), ec);
  if (!ec) acceptor_.bind(ep, ec);
  if (!ec) acceptor_.listen(asio::socket_base::max_listen_connections, ec);
  if (ec) return "cannot listen on 127.0.0.1:" + std::to_string(port) + ": " + ec.message();
  do_accept();
  return std::nullopt;
}

std::uint16_t RefBoxPort::port() const {
  boost::system::error_code ec;
  return acceptor_.local_endpoint(ec).port();
}

std::size_t RefBoxPort::clients() const { return clients_->size(); }

void RefBoxPort::do_accept() {
  acceptor_.async_accept([this](boost::system::error_code ec, tcp::socket s) {
    if (ec || closed_) return;
    auto client = std::make_shared<Client>(std::move(s), clients_, on_worldstate_);
    if (clients_->size() >= 8) {  // a team has one base station; a few spares for tools
      spdlog::warn("refbox {}: too many clients on this team's port: refused", client->peer);
      client->send(refbox::error_message("too many clients on this team's port"));
      client->close_after_flush();
    } else {
      clients_->insert(client);
      spdlog::info("refbox {}: team {} connected", client->peer, team_id_);
      client->send(refbox::command_message(referee::Command::kWelcome, team_id_));
      client->start();
    }
    do_accept();
  });
}

void RefBoxPort::broadcast(const std::string& message) {
  for (const auto& c : *clients_) c->send(message);
}

void RefBoxPort::close() {
  closed_ = true;
  boost::system::error_code ec;
  acceptor_.close(ec);
  const std::vector<std::shared_ptr<Client>> all(clients_->begin(), clients_->end());
  for (const auto& c : all) c->close_after_flush();
}

}  // namespace midsize::server::detail
