#include "midsize/net/listen.hpp"

namespace midsize::net {

namespace asio = boost::asio;
using tcp = asio::ip::tcp;

std::optional<std::string> listen_on(tcp::acceptor& acceptor, const std::string& address,
                                     std::uint16_t port) {
  boost::system::error_code ec;
  const auto ip = asio::ip::make_address(address, ec);
  if (ec) return "bad address '" + address + "': " + ec.message();
  const tcp::endpoint ep(ip, port);
  acceptor.open(ep.protocol(), ec);
  if (!ec) acceptor.set_option(tcp::acceptor::reuse_address(true), ec);
  if (!ec) acceptor.bind(ep, ec);
  if (!ec) acceptor.listen(asio::socket_base::max_listen_connections, ec);
  if (!ec) return std::nullopt;
  boost::system::error_code ignored;
  acceptor.close(ignored);
  return "cannot listen on " + address + ":" + std::to_string(port) + ": " + ec.message();
}

}  // namespace midsize::net
