#include "detail/refbox_port.hpp"

#include <spdlog/spdlog.h>

#include <chrono>

#include "midsize/net/listen.hpp"
#include "midsize/net/session.hpp"
#include "midsize/referee/refbox.hpp"

namespace midsize::server::detail {

namespace asio = boost::asio;
using tcp = asio::ip::tcp;
namespace refbox = referee::refbox;

namespace {
// a team client that stops reading is dropped once this much waits for it
constexpr std::size_t kMaxQueuedBytes = 1u << 20;
}  // namespace


/// One team client: NUL-delimited JSON in and out through a net::Session.
class RefBoxPort::Client : public std::enable_shared_from_this<Client> {
 public:
  using Set = std::set<std::shared_ptr<Client>>;
  Client(tcp::socket s, std::weak_ptr<Set> owner, WorldStateHandler on_worldstate)
      : link_(net::Session::create(std::move(s), {kMaxQueuedBytes, 0})),
        owner_(std::move(owner)),
        on_worldstate_(std::move(on_worldstate)),
        peer(link_->peer()) {}

  void start() {
    std::weak_ptr<Client> weak = shared_from_this();
    link_->start(
        [weak](std::string_view bytes) {
          const auto self = weak.lock();
          return self && self->on_bytes(bytes);
        },
        [weak] {
          const auto self = weak.lock();
          if (!self) return;
          spdlog::info("refbox {}: disconnected", self->peer);
          if (auto set = self->owner_.lock()) set->erase(self);
        });
  }

  void send(const std::string& message) {
    if (!link_->send(message)) {
      spdlog::warn("refbox {}: not reading, over {} bytes queued: dropped", peer, kMaxQueuedBytes);
    }
  }

  void close_after_flush() { link_->close_after_flush(); }

 private:
  std::shared_ptr<net::Session> link_;
  std::weak_ptr<Set> owner_;
  WorldStateHandler on_worldstate_;
  refbox::MessageSplitter splitter_;
  std::chrono::steady_clock::time_point window_start_{};  // the current second of world states
  int in_window_ = 0;

 public:
  const std::string peer;

 private:
  bool on_bytes(std::string_view bytes) {
    splitter_.feed(bytes.data(), bytes.size());
    std::string message;
    for (;;) {
      const auto status = splitter_.next(message);
      if (status == refbox::MessageSplitter::Status::kNeedMore) return true;
      if (status == refbox::MessageSplitter::Status::kTooLong) {
        spdlog::warn("refbox {}: over {} bytes without a NUL terminator: dropped", peer,
                     refbox::kMaxMessageBytes);
        send(refbox::error_message("message over " + std::to_string(refbox::kMaxMessageBytes) +
                                   " bytes without a NUL terminator: connection closed"));
        close_after_flush();
        return false;
      }
      if (message.empty()) continue;  // a stray NUL
      // world states are checked, logged and shown to observers: a flood must not
      // grow the log or delay the match, so past the rate the rest of the second goes
      const auto now = std::chrono::steady_clock::now();
      if (now - window_start_ >= std::chrono::seconds(1)) {
        window_start_ = now;
        in_window_ = 0;
      }
      if (++in_window_ > kMaxWorldStatesPerSecond) {
        if (in_window_ == kMaxWorldStatesPerSecond + 1) {
          const std::string refusal = "more than " + std::to_string(kMaxWorldStatesPerSecond) +
                                      " world states in a second: the rest of this second is "
                                      "dropped unread";
          send(refbox::error_message("rate limited: " + refusal));
          on_worldstate_(peer, std::string(), refusal);
        }
        continue;
      }
      const std::optional<std::string> refusal = refbox::check_worldstate(message);
      if (refusal) send(refbox::error_message("worldstate refused: " + *refusal));
      on_worldstate_(peer, message, refusal);
    }
  }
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
  if (auto err = net::listen_on(acceptor_, "127.0.0.1", port)) return err;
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
