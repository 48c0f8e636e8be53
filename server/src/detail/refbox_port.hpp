#pragma once
// The RefBox 2020 endpoint of one team: a loopback TCP port that sends the
// match's referee commands as NUL-terminated JSON and takes the team's
// world states. It carries no token, so it only ever binds to loopback and
// accepts nothing but world states.

#include <utility>  // before Boost 1.74 Asio, which uses std::exchange without it

#include <boost/asio.hpp>
#include <functional>
#include <memory>
#include <optional>
#include <set>
#include <string>

namespace midsize::server::detail {

class RefBoxPort {
 public:
  /// Told of every world state a client sends: the refusal in words, or nullopt.
  using WorldStateHandler = std::function<void(const std::string& peer, const std::string& text,
                                               const std::optional<std::string>& refusal)>;

  /// Teams send world states at about 10 Hz; past this many in a wall-clock
  /// second the rest of that second is dropped unread (one refusal says so).
  static constexpr int kMaxWorldStatesPerSecond = 30;

  RefBoxPort(boost::asio::io_context& io, std::string team_id, WorldStateHandler on_worldstate);
  ~RefBoxPort();

  /// Listens on 127.0.0.1:port (0: any free port); the error in words.
  std::optional<std::string> listen(std::uint16_t port);
  std::uint16_t port() const;
  /// Sends one message (already NUL-terminated) to every connected team client.
  void broadcast(const std::string& message);
  /// Refuses new clients and closes the connected ones once their queue is written.
  void close();
  std::size_t clients() const;

 private:
  class Client;
  void do_accept();

  boost::asio::io_context& io_;
  boost::asio::ip::tcp::acceptor acceptor_;
  std::string team_id_;
  WorldStateHandler on_worldstate_;
  std::shared_ptr<std::set<std::shared_ptr<Client>>> clients_;
  bool closed_ = false;
};

}  // namespace midsize::server::detail
