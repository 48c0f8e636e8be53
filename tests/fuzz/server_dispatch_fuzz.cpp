// Fuzz target: message dispatch. The input is sent as it is to a real
// MatchServer on loopback (same thread, one io_context); whatever it holds,
// the server must answer or close that connection and keep serving: a second,
// well-behaved client must still be welcomed afterwards.
#include <utility>  // before Boost 1.74 Asio, which uses std::exchange without it

#include <boost/asio.hpp>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <memory>

#include "midsize/proto/frame.hpp"
#include "midsize/server/match_server.hpp"
#include "midsize/sim/match_loader.hpp"

namespace asio = boost::asio;
using tcp = asio::ip::tcp;

namespace {

const midsize::sim::MatchModel& model() {
  static const midsize::sim::MatchModel m =
      *midsize::sim::load_match_string(
           "match: {duration_s: 1000}\nfield: {preset: msl}\n"
           "teams:\n  - {name: blue, token: b, robots: [{number: 1, type: agilo, start: [-2, 0, "
           "0]}]}\n"
           "  - {name: red, token: r, robots: [{number: 1, type: sparrow, start: [2, 0, 0]}]}\n"
           "server: {control_token: c}\n");
  return m;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  asio::io_context io;
  midsize::server::ServerOptions opt;
  opt.port = 0;
  opt.refbox_ports[0] = opt.refbox_ports[1] = 0;  // any free ports: fuzz runs may overlap
  opt.stop_at_end = false;
  opt.record = false;  // no log file per input
  opt.http = false;    // nor a web monitor
  midsize::server::MatchServer server(io, model(), opt);
  if (auto err = server.listen()) {
    std::fprintf(stderr, "server_dispatch fuzz: %s\n", err->c_str());
    __builtin_trap();  // a run that cannot listen must not pass silently
  }
  const tcp::endpoint ep(asio::ip::address_v4::loopback(), server.port());
  // libFuzzer's timer signal can interrupt a blocking connect: try again then
  auto connect = [&](tcp::socket& s) {
    boost::system::error_code ec;
    for (int attempt = 0; attempt < 10; ++attempt) {
      s.close(ec);
      s.connect(ep, ec);
      if (ec != asio::error::interrupted) break;
    }
    if (ec) {
      std::fprintf(stderr, "server_dispatch fuzz: connect: %s\n", ec.message().c_str());
      __builtin_trap();
    }
  };

  tcp::socket bad(io);
  connect(bad);
  asio::write(bad, asio::buffer(data, size));
  io.run_for(std::chrono::milliseconds(5));

  // the server still serves a proper observer
  tcp::socket good(io);
  connect(good);
  midsize::v1::Envelope hello;
  hello.mutable_hello()->set_protocol_version(1);
  hello.mutable_hello()->set_role(midsize::v1::ROLE_OBSERVER);
  std::string frame;
  midsize::proto::append_frame(hello, frame);
  asio::write(good, asio::buffer(frame));
  midsize::proto::FrameDecoder decoder;
  std::array<char, 4096> buf{};
  bool welcomed = false;
  for (int k = 0; k < 200 && !welcomed; ++k) {
    io.run_for(std::chrono::milliseconds(1));
    boost::system::error_code ec;
    good.non_blocking(true);
    const std::size_t n = good.read_some(asio::buffer(buf), ec);
    if (!ec) decoder.feed(buf.data(), n);
    while (decoder.next() == midsize::proto::FrameDecoder::Status::kFrame) {
      midsize::v1::Envelope e;
      if (midsize::proto::parse_envelope(decoder.body(), e) && e.has_welcome()) welcomed = true;
    }
  }
  if (!welcomed) __builtin_trap();
  return 0;
}
