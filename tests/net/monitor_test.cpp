// The web monitor's endpoint on a real socket: what it serves, how frames
// and events travel, the control token, and every kind of bad input —
// each answered with a clear status or close code while the other viewers
// go on. The page itself is tested in a browser (tests/browser).
#include <gtest/gtest.h>

// Asio 1.74's headers use std::exchange without including <utility>.
#include <utility>

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <fstream>
#include <future>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "midsize/net/monitor.hpp"
#include "midsize/net/viewer_message.hpp"
#include "midsize/web/assets.hpp"

namespace {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;
using json = nlohmann::json;
using midsize::net::Monitor;
using midsize::net::MonitorOptions;

/// A monitor on its own io thread, with hooks the test can see.
class LiveMonitor {
 public:
  explicit LiveMonitor(MonitorOptions o = {}) {
    o.port = 0;
    if (o.control_token.empty()) o.control_token = "secret-token";
    midsize::net::MonitorHooks hooks;
    hooks.hello = [] { return std::string(R"({"type":"hello","source":"test"})"); };
    hooks.frame = [this] {
      ++frames_built_;
      return "{\"n\":" + std::to_string(frame_number_) + "}";
    };
    hooks.control = [this](const midsize::v1::ControlRequest& r) {
      ++controls_;
      return std::make_pair(true, std::string(r.has_pause() ? "paused" : "done"));
    };
    monitor_ = std::make_unique<Monitor>(io_, o, midsize::web::assets(), hooks);
    const auto err = monitor_->listen();
    EXPECT_FALSE(err) << *err;
    thread_ = std::thread([this] {
      auto guard = asio::make_work_guard(io_);
      io_.run();
    });
  }
  /// Runs f on the monitor's thread and waits for it.
  template <typename F>
  auto on_io(F f) -> decltype(f()) {
    std::packaged_task<decltype(f())()> task(std::move(f));
    auto result = task.get_future();
    asio::post(io_, [&task] { task(); });
    return result.get();
  }
  ~LiveMonitor() {
    on_io([this] { monitor_.reset(); });
    io_.stop();
    thread_.join();
  }
  void new_frame() {
    on_io([this] {
      ++frame_number_;
      monitor_->frame_changed();
    });
  }
  void broadcast(std::string m) { on_io([&] { monitor_->broadcast(m); }); }
  std::uint16_t port() const { return monitor_->port(); }
  midsize::net::MonitorStats stats() { return on_io([this] { return monitor_->stats(); }); }
  std::size_t viewers() { return on_io([this] { return monitor_->viewer_count(); }); }
  int controls() { return on_io([this] { return controls_; }); }

 private:
  asio::io_context io_;
  std::unique_ptr<Monitor> monitor_;
  std::thread thread_;
  int frame_number_ = 0, frames_built_ = 0, controls_ = 0;
};

/// One blocking HTTP request; the response (status 0: the connection closed without one).
http::response<http::string_body> request(std::uint16_t port, http::request<http::string_body> req) {
  asio::io_context io;
  beast::tcp_stream s(io);
  s.connect(tcp::endpoint(asio::ip::address_v4::loopback(), port));
  s.expires_after(std::chrono::seconds(10));
  req.set(http::field::host, "127.0.0.1:" + std::to_string(port));
  req.prepare_payload();
  http::write(s, req);
  beast::flat_buffer b;
  http::response<http::string_body> res;
  beast::error_code ec;
  http::read(s, b, res, ec);
  return res;
}

http::response<http::string_body> get(std::uint16_t port, const std::string& target) {
  return request(port, http::request<http::string_body>(http::verb::get, target, 11));
}

/// Raw bytes in, whatever comes back until the server closes.
std::string raw_exchange(std::uint16_t port, const std::string& bytes) {
  asio::io_context io;
  tcp::socket s(io);
  s.connect(tcp::endpoint(asio::ip::address_v4::loopback(), port));
  asio::write(s, asio::buffer(bytes));
  std::string out;
  beast::error_code ec;
  std::array<char, 4096> buf{};
  for (;;) {
    const std::size_t n = s.read_some(asio::buffer(buf), ec);
    if (ec) break;
    out.append(buf.data(), n);
  }
  return out;
}

/// A well-formed upgrade to the monitor's WebSocket.
std::string upgrade(const std::string& origin = "") {
  return "GET /ws HTTP/1.1\r\nHost: 127.0.0.1\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
         "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n" +
         (origin.empty() ? "" : "Origin: " + origin + "\r\n") + "\r\n";
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

/// A WebSocket viewer as a tool (not a browser) would be: no Origin.
class Viewer {
 public:
  explicit Viewer(std::uint16_t port, const std::string& origin = "") : ws_(io_) {
    beast::get_lowest_layer(ws_).connect(tcp::endpoint(asio::ip::address_v4::loopback(), port));
    if (!origin.empty()) {
      ws_.set_option(websocket::stream_base::decorator(
          [origin](websocket::request_type& r) { r.set(http::field::origin, origin); }));
    }
    ws_.handshake(response_, "127.0.0.1:" + std::to_string(port), "/ws", ec_);
  }
  beast::error_code handshake_error() const { return ec_; }
  /// The next message, or nullopt when the connection ended (or nothing came in `wait`).
  std::optional<json> next(std::chrono::milliseconds wait = std::chrono::milliseconds(3000)) {
    // asynchronous, so the stream's time-out applies (it closes the socket)
    beast::get_lowest_layer(ws_).expires_after(wait);
    beast::flat_buffer b;
    ws_.async_read(b, [this](beast::error_code ec, std::size_t) { ec_ = ec; });
    io_.restart();
    io_.run();
    beast::get_lowest_layer(ws_).expires_never();
    if (ec_) return std::nullopt;
    return json::parse(beast::buffers_to_string(b.data()));
  }
  /// The next message of a type, skipping others.
  std::optional<json> next_of(const std::string& type) {
    for (int k = 0; k < 50; ++k) {
      auto m = next();
      if (!m) return std::nullopt;
      if ((*m)["type"] == type) return m;
    }
    return std::nullopt;
  }
  void send(const std::string& text, bool binary = false) {
    ws_.binary(binary);
    ws_.write(asio::buffer(text), ec_);
  }
  void ack(std::uint64_t seq) { send(json({{"ack", seq}}).dump()); }
  beast::error_code error() const { return ec_; }
  websocket::close_reason close_reason() const { return ws_.reason(); }

 private:
  asio::io_context io_;
  websocket::stream<beast::tcp_stream> ws_;
  websocket::response_type response_;
  beast::error_code ec_;
};

TEST(Monitor, ServesThePageFromTheBinaryAndNothingElse) {
  LiveMonitor m;
  const auto page = get(m.port(), "/");
  EXPECT_EQ(page.result(), http::status::ok);
  EXPECT_EQ(page.body(), read_file(MIDSIZE_WEB_DIR "/index.html"));
  EXPECT_EQ(std::string(page[http::field::content_type]), "text/html; charset=utf-8");
  EXPECT_NE(std::string(page["Content-Security-Policy"]).find("default-src 'self'"), std::string::npos);
  EXPECT_EQ(get(m.port(), "/monitor.js").body(), read_file(MIDSIZE_WEB_DIR "/monitor.js"));
  EXPECT_EQ(get(m.port(), "/monitor.css").body(), read_file(MIDSIZE_WEB_DIR "/monitor.css"));
  EXPECT_EQ(get(m.port(), "/?x=1").result(), http::status::ok);  // a query changes nothing
  for (const char* outside : {"/etc/passwd", "/../CMakeLists.txt", "/%2e%2e/web/index.html",
                              "/index.html/..", "//monitor.js", "/ws"}) {
    EXPECT_EQ(get(m.port(), outside).result(), http::status::not_found) << outside;
  }
  {
    asio::io_context io;
    beast::tcp_stream st(io);
    st.connect(tcp::endpoint(asio::ip::address_v4::loopback(), m.port()));
    http::request<http::empty_body> head(http::verb::head, "/", 11);
    head.set(http::field::host, "127.0.0.1");
    http::write(st, head);
    beast::flat_buffer b;
    http::response_parser<http::empty_body> p;
    p.skip(true);  // a HEAD response has no body to read
    http::read(st, b, p);
    EXPECT_EQ(p.get().result(), http::status::ok);
    EXPECT_EQ(p.get()[http::field::content_length], std::to_string(read_file(MIDSIZE_WEB_DIR "/index.html").size()));
  }
  auto post = http::request<http::string_body>(http::verb::post, "/", 11);
  post.body() = "x";
  EXPECT_EQ(request(m.port(), post).result(), http::status::method_not_allowed);
}

TEST(Monitor, OversizedHeadersAndBodiesAndGarbageGetAStatusAndTheMonitorGoesOn) {
  LiveMonitor m;
  auto big_header = http::request<http::string_body>(http::verb::get, "/", 11);
  big_header.set("X-Filler", std::string(20000, 'a'));
  EXPECT_EQ(request(m.port(), big_header).result(), http::status::request_header_fields_too_large);
  auto big_body = http::request<http::string_body>(http::verb::get, "/", 11);
  big_body.body() = std::string(5000, 'b');
  EXPECT_EQ(request(m.port(), big_body).result(), http::status::payload_too_large);
  const std::string garbage = raw_exchange(m.port(), std::string("\x16\x03\x01\x02\x00\x01\xff\r\n\r\n", 11));
  EXPECT_EQ(garbage.rfind("HTTP/1.1 400", 0), 0u) << garbage;
  EXPECT_EQ(get(m.port(), "/").result(), http::status::ok);  // and it still serves
}

TEST(Monitor, AWebSocketUpgradeWithABadKeyOrFromAnotherSiteIsRefused) {
  LiveMonitor m;
  const std::string bad_key =
      "GET /ws HTTP/1.1\r\nHost: 127.0.0.1\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
      "Sec-WebSocket-Key: short\r\nSec-WebSocket-Version: 13\r\n\r\n";
  const std::string answer = raw_exchange(m.port(), bad_key);
  EXPECT_EQ(answer.rfind("HTTP/1.1 400", 0), 0u) << answer;
  const std::string elsewhere =
      "GET /chat HTTP/1.1\r\nHost: 127.0.0.1\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
      "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n\r\n";
  EXPECT_EQ(raw_exchange(m.port(), elsewhere).rfind("HTTP/1.1 404", 0), 0u);
  Viewer foreign(m.port(), "http://evil.example");
  EXPECT_TRUE(foreign.handshake_error());
  EXPECT_EQ(raw_exchange(m.port(), upgrade("http://evil.example")).rfind("HTTP/1.1 403", 0), 0u);
  Viewer own(m.port(), "http://127.0.0.1:" + std::to_string(m.port()));
  EXPECT_FALSE(own.handshake_error()) << own.handshake_error().message();
}

TEST(Monitor, AViewerGetsTheHelloThenOnlyTheLatestFrameOnceItAcknowledgedTheLast) {
  LiveMonitor m;
  Viewer v(m.port());
  ASSERT_FALSE(v.handshake_error());
  const auto hello = v.next();
  ASSERT_TRUE(hello);
  EXPECT_EQ((*hello)["type"], "hello");
  const auto first = v.next();
  ASSERT_TRUE(first);
  EXPECT_EQ((*first)["type"], "frame");
  for (int k = 0; k < 30; ++k) m.new_frame();  // a match far faster than the page
  EXPECT_FALSE(v.next(std::chrono::milliseconds(200))) << "a frame came before the ack";
}

TEST(Monitor, FramesFollowAcknowledgementsAtMostAtTheRateCap) {
  MonitorOptions o;
  o.max_frames_per_s = 20.0;
  LiveMonitor m(o);
  Viewer v(m.port());
  ASSERT_TRUE(v.next_of("hello"));
  auto f = v.next_of("frame");
  ASSERT_TRUE(f);
  const auto t0 = std::chrono::steady_clock::now();
  int got = 0;
  for (int k = 0; k < 10; ++k) {
    v.ack((*f)["seq"].get<std::uint64_t>());
    m.new_frame();
    f = v.next();
    ASSERT_TRUE(f) << "frame " << k;
    EXPECT_EQ((*f)["type"], "frame");
    EXPECT_EQ((*f)["data"]["n"], k + 1) << "the latest frame";
    ++got;
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(got, 10);
  EXPECT_GE(s, 9 / 20.0 - 0.01) << "ten frames at 20 a second take at least 0.45 s";
}

TEST(Monitor, ControlNeedsTheTokenAndARefusalSaysWhy) {
  LiveMonitor m;
  Viewer v(m.port());
  ASSERT_TRUE(v.next_of("hello"));
  v.send(R"({"id":1,"control":{"pause":true}})");
  auto r = v.next_of("reply");
  ASSERT_TRUE(r);
  EXPECT_EQ((*r)["id"], 1);
  EXPECT_FALSE((*r)["ok"].get<bool>());
  EXPECT_NE((*r)["message"].get<std::string>().find("control token"), std::string::npos);
  v.send(R"({"id":2,"token":"guess","control":{"pause":true}})");
  r = v.next_of("reply");
  ASSERT_TRUE(r);
  EXPECT_FALSE((*r)["ok"].get<bool>());
  EXPECT_EQ((*r)["message"], "wrong control token");
  EXPECT_EQ(m.controls(), 0);
  v.send(R"({"id":3,"token":"secret-token","control":{"pause":true}})");
  r = v.next_of("reply");
  ASSERT_TRUE(r);
  EXPECT_TRUE((*r)["ok"].get<bool>());
  EXPECT_EQ((*r)["message"], "paused");
  EXPECT_EQ(m.controls(), 1);
  EXPECT_EQ(m.stats().controls_refused, 2u);
}

TEST(Monitor, AMalformedBinaryOrOversizedMessageClosesOnlyThatViewer) {
  LiveMonitor m;
  Viewer bystander(m.port());
  ASSERT_TRUE(bystander.next_of("hello"));
  auto frame = bystander.next_of("frame");
  ASSERT_TRUE(frame);
  struct Case {
    std::string text;
    bool binary;
    websocket::close_code code;
  };
  const Case cases[] = {
      {"{not json", false, websocket::close_code::bad_payload},
      {R"({"control":{"launch":true}})", false, websocket::close_code::bad_payload},
      {R"({"ack":-1})", false, websocket::close_code::bad_payload},
      {std::string("\x00\xff\x13garbage", 10), true, websocket::close_code::unknown_data},
      {std::string(midsize::net::kMaxViewerMessageBytes + 1000, ' '), false,
       websocket::close_code::too_big},
  };
  for (const Case& c : cases) {
    Viewer v(m.port());
    ASSERT_TRUE(v.next_of("hello"));
    v.send(c.text, c.binary);
    while (v.next()) {
    }
    EXPECT_EQ(v.error(), websocket::error::closed) << v.error().message();
    EXPECT_EQ(v.close_reason().code, c.code) << c.text.substr(0, 40) << ": " << v.close_reason().reason;
    EXPECT_FALSE(v.close_reason().reason.empty()) << "the close says why";
  }
  bystander.ack((*frame)["seq"].get<std::uint64_t>());
  m.new_frame();
  EXPECT_TRUE(bystander.next_of("frame")) << "the other viewer goes on";
  EXPECT_EQ(m.stats().viewers_dropped, std::size(cases));
}

TEST(Monitor, AViewerThatStopsReadingIsDroppedAndTheOthersGoOn) {
  MonitorOptions o;
  o.max_queue_bytes = 64 * 1024;
  LiveMonitor m(o);
  Viewer stalled(m.port());
  ASSERT_TRUE(stalled.next_of("hello"));
  Viewer reader(m.port());
  ASSERT_TRUE(reader.next_of("hello"));
  ASSERT_EQ(m.viewers(), 2u);
  const std::string event = R"({"type":"event","text":")" + std::string(8000, 'e') + "\"}";
  for (int k = 0; k < 2000 && m.viewers() == 2; ++k) {  // up to 16 MB: past the socket buffers
    m.broadcast(event);
    ASSERT_TRUE(reader.next_of("event"));
  }
  EXPECT_EQ(m.viewers(), 1u) << "the stalled viewer is dropped";
  EXPECT_GE(m.stats().viewers_dropped, 1u);
  m.broadcast(event);
  EXPECT_TRUE(reader.next_of("event"));
}

TEST(Monitor, AHundredConnectionsAtOnceAreAnsweredAndMemoryStaysBounded) {
  MonitorOptions o;
  o.max_connections = 40;
  o.max_viewers = 8;
  LiveMonitor m(o);
  Viewer watching(m.port());
  ASSERT_TRUE(watching.next_of("hello"));
  asio::io_context io;
  std::vector<tcp::socket> idle;
  for (int k = 0; k < 100; ++k) {
    idle.emplace_back(io);
    idle.back().connect(tcp::endpoint(asio::ip::address_v4::loopback(), m.port()));
  }
  // those past the limit are told so at once and closed; the rest wait for their request
  int busy = 0;
  for (tcp::socket& s : idle) {
    s.non_blocking(true);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  for (tcp::socket& s : idle) {
    std::array<char, 256> buf{};
    beast::error_code ec;
    const std::size_t n = s.read_some(asio::buffer(buf), ec);
    if (n > 0 && std::string(buf.data(), n).rfind("HTTP/1.1 503", 0) == 0) ++busy;
  }
  EXPECT_GE(busy, 100 - 40 + 1);  // 39 places left beside the viewer
  EXPECT_EQ(m.stats().http_refused, static_cast<std::uint64_t>(busy));
  EXPECT_EQ(get(m.port(), "/").result(), http::status::service_unavailable);
  std::vector<std::unique_ptr<Viewer>> more;
  idle.clear();  // the idle ones leave: places free again
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_EQ(get(m.port(), "/").result(), http::status::ok);
  for (int k = 0; k < 7; ++k) more.push_back(std::make_unique<Viewer>(m.port()));
  Viewer ninth(m.port());
  EXPECT_TRUE(ninth.handshake_error());
  EXPECT_EQ(raw_exchange(m.port(), upgrade()).rfind("HTTP/1.1 503", 0), 0u);
  auto f = watching.next_of("frame");
  ASSERT_TRUE(f);
  watching.ack((*f)["seq"].get<std::uint64_t>());
  m.new_frame();
  EXPECT_TRUE(watching.next_of("frame")) << "the first viewer goes on";
}

TEST(Monitor, ABusyPortIsNamedInTheError) {
  LiveMonitor first;
  asio::io_context io;
  MonitorOptions o;
  o.port = first.port();
  Monitor second(io, o, midsize::web::assets(), {});
  const auto err = second.listen();
  ASSERT_TRUE(err);
  EXPECT_NE(err->find(std::to_string(first.port())), std::string::npos) << *err;
}

TEST(ViewerMessage, DecodesAcksAndEveryControlRequest) {
  using namespace midsize::net;
  auto ack = decode_viewer_message(R"({"ack":42})");
  ASSERT_TRUE(std::holds_alternative<ViewerAck>(ack));
  EXPECT_EQ(std::get<ViewerAck>(ack).frame, 42u);
  auto c = decode_viewer_message(
      R"({"id":7,"token":"t","control":{"place_robot":{"team":1,"number":3,"x":1.5,"y":-2,"deg":90}}})");
  ASSERT_TRUE(std::holds_alternative<ViewerControl>(c)) << std::get<ViewerMessageError>(c).reason;
  const auto& pr = std::get<ViewerControl>(c).request.place_robot();
  EXPECT_EQ(pr.team(), 1u);
  EXPECT_EQ(pr.number(), 3u);
  EXPECT_DOUBLE_EQ(pr.pose().y(), -2.0);
  EXPECT_NEAR(pr.pose().theta(), M_PI / 2, 1e-12);
  EXPECT_EQ(std::get<ViewerControl>(c).id, 7u);
  EXPECT_EQ(std::get<ViewerControl>(decode_viewer_message(R"({"control":{"step":5}})")).request.step_cycles(), 5u);
  EXPECT_DOUBLE_EQ(std::get<ViewerControl>(decode_viewer_message(R"({"control":{"seek":12.5}})")).request.seek_s(), 12.5);
  EXPECT_DOUBLE_EQ(std::get<ViewerControl>(decode_viewer_message(R"({"control":{"speed":2}})")).request.speed(), 2.0);
  const auto ball = decode_viewer_message(R"({"control":{"place_ball":{"x":1,"y":2}}})");
  EXPECT_DOUBLE_EQ(std::get<ViewerControl>(ball).request.place_ball().position().x(), 1.0);
}

TEST(ViewerMessage, RefusesEverythingElseNamingTheField) {
  using namespace midsize::net;
  const std::pair<const char*, const char*> bad[] = {
      {"", "not JSON"},
      {"[1,2]", "JSON object"},
      {R"({"hello":1})", "a message is"},
      {R"({"ack":1.5})", "'ack'"},
      {R"({"ack":1,"x":2})", "unknown key 'x'"},
      {R"({"control":{"step":0}})", "'step'"},
      {R"({"control":{"step":100001}})", "'step'"},
      {R"({"control":{"pause":false}})", "'pause' must be true"},
      {R"({"control":{"pause":true,"resume":true}})", "exactly one"},
      {R"({"control":{"speed":"fast"}})", "'speed'"},
      {R"({"control":{"place_ball":{"x":1}}})", "'y' is missing"},
      {R"({"control":{"place_ball":{"x":1,"y":1e999}}})", "not JSON"},
      {R"({"control":{"place_robot":{"team":2,"number":1,"x":0,"y":0,"deg":0}}})", "'team'"},
      {R"({"control":{"pause":true},"token":7})", "'token'"},
      {R"({"control":{"pause":true},"id":-3})", "'id'"},
  };
  for (const auto& [text, why] : bad) {
    const ViewerMessage m = decode_viewer_message(text);
    ASSERT_TRUE(std::holds_alternative<ViewerMessageError>(m)) << text;
    EXPECT_NE(std::get<ViewerMessageError>(m).reason.find(why), std::string::npos)
        << text << " -> " << std::get<ViewerMessageError>(m).reason;
  }
  EXPECT_TRUE(std::holds_alternative<ViewerMessageError>(
      decode_viewer_message(std::string(kMaxViewerMessageBytes + 1, ' '))));
}

}  // namespace
