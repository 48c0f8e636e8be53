// The match server's web monitor port: a busy default port is a warning and
// the match runs without the monitor; a port asked for by name fails the
// start naming it; --http-any-if-busy takes a free one; --port 0 is free too.
#include <gtest/gtest.h>

#include <utility>  // before Boost 1.74 Asio, which uses std::exchange without it

#include <boost/asio.hpp>

#include "midsize/server/match_server.hpp"
#include "midsize/sim/match_loader.hpp"

namespace {

namespace asio = boost::asio;
using tcp = asio::ip::tcp;

const midsize::sim::MatchModel& model() {
  static const midsize::sim::MatchModel m = *midsize::sim::load_match_string(
      "match: {duration_s: 10}\nfield: {preset: msl}\n"
      "teams:\n  - {name: blue, robots: [{number: 1, type: agilo, start: [-2, 0, 0]}]}\n"
      "  - {name: red, robots: [{number: 1, type: sparrow, start: [2, 0, 0]}]}\n");
  return m;
}

midsize::server::ServerOptions options(std::uint16_t http_port) {
  midsize::server::ServerOptions o;
  o.port = 0;
  o.refbox = false;
  o.record = false;
  o.groundtruth = midsize::server::ServerOptions::GroundTruth::kOff;
  o.http_port = http_port;
  return o;
}

/// A port someone else listens on.
struct BusyPort {
  asio::io_context io;
  tcp::acceptor acceptor{io, tcp::endpoint(asio::ip::address_v4::loopback(), 0)};
  std::uint16_t port() const { return acceptor.local_endpoint().port(); }
};

TEST(MonitorPort, ABusyDefaultPortLeavesTheMatchWithoutTheMonitor) {
  BusyPort busy;
  asio::io_context io;
  midsize::server::MatchServer server(io, model(), options(busy.port()));
  EXPECT_FALSE(server.listen());
  EXPECT_EQ(server.monitor_url(), "") << "no monitor, and the match can start";
}

TEST(MonitorPort, ABusyPortAskedForByNameFailsTheStartNamingIt) {
  BusyPort busy;
  asio::io_context io;
  auto o = options(busy.port());
  o.http_port_required = true;
  midsize::server::MatchServer server(io, model(), o);
  const auto err = server.listen();
  ASSERT_TRUE(err);
  EXPECT_NE(err->find("web monitor"), std::string::npos) << *err;
  EXPECT_NE(err->find(std::to_string(busy.port())), std::string::npos) << *err;
}

TEST(MonitorPort, ABusyPortWithAnyIfBusyTakesAFreeOne) {
  BusyPort busy;
  asio::io_context io;
  auto o = options(busy.port());
  o.http_port_fallback = true;
  midsize::server::MatchServer server(io, model(), o);
  ASSERT_FALSE(server.listen());
  const std::string url = server.monitor_url();
  ASSERT_EQ(url.rfind("http://127.0.0.1:", 0), 0u) << url;
  EXPECT_EQ(url.find(":" + std::to_string(busy.port()) + "/"), std::string::npos) << url;
}

TEST(MonitorPort, NoHttpMeansNoMonitorAndWaitingForViewersIsRefused) {
  asio::io_context io;
  auto o = options(0);
  o.http = false;
  {
    midsize::server::MatchServer server(io, model(), o);
    EXPECT_FALSE(server.listen());
    EXPECT_EQ(server.monitor_url(), "");
  }
  o.wait_for_viewers = 2;
  midsize::server::MatchServer server(io, model(), o);
  const auto err = server.listen();
  ASSERT_TRUE(err);
  EXPECT_NE(err->find("--wait-for-viewers"), std::string::npos) << *err;
}

}  // namespace
