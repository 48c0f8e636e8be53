#pragma once
/// Opening a listening socket, the one way every midsize server does it.

// Asio 1.74's headers use std::exchange without including <utility>.
#include <utility>

#include <boost/asio/ip/tcp.hpp>
#include <cstdint>
#include <optional>
#include <string>

namespace midsize::net {

/// Opens, binds (reusing the address) and listens on ADDRESS:PORT (port 0:
/// one the system picks); on failure the acceptor stays closed and the
/// words say why ("bad address 'x'", "cannot listen on 127.0.0.1:28700:
/// Address already in use").
std::optional<std::string> listen_on(boost::asio::ip::tcp::acceptor& acceptor,
                                     const std::string& address, std::uint16_t port);

}  // namespace midsize::net
