// The ground truth in a served match: frames to observers, global state in
// percepts, records in the log, SSL-Vision datagrams, and the same frames
// again from the recording.

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <map>
#include <string>

#include "midsize/client/connection.hpp"
#include "midsize/replay/groundtruth.hpp"
#include "loopback.hpp"
#include "server_process.hpp"
#include "ssl_vision.pb.h"

namespace v1 = midsize::v1;
namespace mr = midsize::replay;
using midsize::client::AgentIdentity;
using midsize::client::AgentSession;
using midsize::client::Connection;
using midsize::client::Received;
using midsize::test::ServerProcess;
using namespace std::chrono_literals;

namespace {

const char* kLiveMatch = R"(match: {name: watched, seed: 5, duration_s: 30}
referee: {mode: off}
groundtruth: {live: true, global_state: true}
teams:
  - {name: blue, token: b, robots: [{number: 1, type: agilo, start: [-2, 0, 0]},
                                    {number: 2, type: sparrow, start: [-3, 1.5, 0]}]}
  - {name: red, color: magenta, token: r, robots: [{number: 3, type: sparrow, start: [2, 0, 180]}]}
)";

/// A UDP socket on loopback that collects datagrams.
struct UdpSink {
  UdpSink() { fd = midsize::test::bound_loopback_socket(SOCK_DGRAM, port); }
  ~UdpSink() { ::close(fd); }
  std::vector<std::string> drain() {
    std::vector<std::string> out;
    char buf[65536];
    pollfd p{fd, POLLIN, 0};
    while (::poll(&p, 1, 200) > 0) {
      const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
      if (n <= 0) break;
      out.emplace_back(buf, static_cast<std::size_t>(n));
    }
    return out;
  }
  int fd = -1;
  std::uint16_t port = 0;
};

}  // namespace

TEST(GroundTruthScenario, ALiveMatchSendsFramesEverywhereAndTheLogReproducesThem) {
  UdpSink ssl;
  ServerProcess srv(kLiveMatch, {"--ssl-vision", "127.0.0.1:" + std::to_string(ssl.port)});
  ASSERT_TRUE(srv.ready()) << srv.log();
  EXPECT_NE(srv.ready_line().find("groundtruth=on"), std::string::npos) << srv.ready_line();
  Connection observer;
  ASSERT_FALSE(observer.connect("127.0.0.1", srv.port()));
  v1::Envelope hello;
  hello.mutable_hello()->set_protocol_version(1);
  hello.mutable_hello()->set_role(v1::ROLE_OBSERVER);
  observer.send(hello);
  AgentSession a1, a2, r3;
  ASSERT_FALSE(a1.join("127.0.0.1", srv.port(), AgentIdentity{"blue", 1, "b", "t", ""}));
  ASSERT_FALSE(a2.join("127.0.0.1", srv.port(), AgentIdentity{"blue", 2, "b", "t", ""}));
  ASSERT_FALSE(r3.join("127.0.0.1", srv.port(), AgentIdentity{"red", 3, "r", "t", ""}));
  v1::Percept p;
  int with_global_state = 0;
  bool global_state_right = false;
  for (int cycle = 0; cycle < 60; ++cycle) {  // 3 s
    for (AgentSession* s : {&a1, &a2, &r3}) {
      ASSERT_EQ(s->next_percept(p, 5s), Received::kEnvelope);
      if (p.has_global_state()) {
        ++with_global_state;
        for (const v1::DetectedRobot& d : p.global_state().robots()) {
          if (s == &a1 && d.team() == 0 && d.number() == 1) {
            global_state_right =
                std::hypot(d.pose().x() - p.own_pose().x(), d.pose().y() - p.own_pose().y()) < 0.5;
          }
        }
      }
      v1::Command c;
      c.set_cycle(p.cycle());
      c.set_v_mps(s == &r3 ? 1.0 : 0.6);
      c.set_omega_radps(s == &a2 ? 0.8 : 0.0);
      s->send(c);
    }
  }
  EXPECT_GT(with_global_state, 100) << "global_state: true puts the frames into percepts";
  EXPECT_TRUE(global_state_right);
  // the observer saw the frames: 15 Hz over 3 s
  std::map<std::uint64_t, v1::GroundTruthFrame> seen;
  v1::Envelope e;
  while (observer.receive(e, 200ms) == Received::kEnvelope) {
    if (e.has_groundtruth()) seen[e.groundtruth().frame_number()] = e.groundtruth();
  }
  EXPECT_GE(seen.size(), 40u);
  for (const auto& [n, f] : seen) {
    EXPECT_EQ(f.robots_size(), 3) << "frame " << n;
    EXPECT_EQ(f.cameras(), 2u);
  }
  EXPECT_EQ(srv.terminate(), 0);
  // SSL-Vision: geometry and one detection frame per camera and frame
  int detections = 0, geometry = 0;
  for (const std::string& d : ssl.drain()) {
    SSL_WrapperPacket pkt;
    ASSERT_TRUE(pkt.ParseFromString(d));
    detections += pkt.has_detection();
    geometry += pkt.has_geometry();
    if (pkt.has_detection() && pkt.detection().robots_yellow_size() > 0) {
      EXPECT_EQ(pkt.detection().robots_yellow(0).robot_id(), 3u) << "red (magenta) as yellow";
    }
  }
  EXPECT_GE(detections, 80);
  EXPECT_GE(geometry, 1);

  // the recording holds the frames, and re-simulating it produces the same ones
  const std::string out = srv.rest_of_stdout();
  const auto at = out.find("midsize-server: log ");
  ASSERT_NE(at, std::string::npos) << out;
  const std::string path = out.substr(at + 20, out.find('\n', at) - at - 20);
  auto log = midsize::wire::LogReader::open(path);
  ASSERT_TRUE(log) << log.error().message();
  std::map<std::uint64_t, std::string> live;
  v1::LogRecord r;
  while (log->next(r)) {
    if (r.has_groundtruth()) {
      live[r.groundtruth().frame().frame_number()] = r.groundtruth().frame().SerializeAsString();
    }
  }
  ASSERT_GE(live.size(), 40u);
  const std::string again = path + ".gt.mslog";
  const mr::GroundTruthReplay g = mr::compute_groundtruth(*log, again);
  ASSERT_FALSE(g.error) << *g.error;
  EXPECT_EQ(g.accuracy.robot_fp, 0u);
  auto copy = midsize::wire::LogReader::open(again);
  ASSERT_TRUE(copy) << copy.error().message();
  std::size_t same = 0;
  while (copy->next(r)) {
    if (!r.has_groundtruth()) continue;
    const auto it = live.find(r.groundtruth().frame().frame_number());
    if (it == live.end()) continue;
    EXPECT_EQ(it->second, r.groundtruth().frame().SerializeAsString())
        << "frame " << it->first << " differs from the live one";
    ++same;
  }
  EXPECT_EQ(same, live.size()) << "the camera output depends only on world state and seed";
}

TEST(GroundTruthScenario, ALiveSetUpThatLeavesTheFieldUnseenRefusesToStart) {
  // the same match with the cameras hung as low as the seed's (3 m)
  std::string low = kLiveMatch;
  low.replace(low.find("groundtruth: {live: true, global_state: true}"),
              std::string("groundtruth: {live: true, global_state: true}").size(),
              "groundtruth: {live: true, cameras: [{position: [-2.6, 0, 3.0], yaw_deg: 90}, "
              "{position: [2.6, 0, 3.0], yaw_deg: 90}]}");
  ServerProcess bad(low, {});
  EXPECT_FALSE(bad.ready());
  EXPECT_EQ(bad.wait_exit(5s), 2);
  EXPECT_NE(bad.log().find("ground truth: the cameras leave part of the field unseen"),
            std::string::npos)
      << bad.log();
}
