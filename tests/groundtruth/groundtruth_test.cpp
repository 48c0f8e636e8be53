// The ground-truth camera system: camera model, coverage, rendering and
// detection against the exact state, bad input, SSL-Vision output.

#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>

#include <utility>  // before Boost 1.74 Asio, which uses std::exchange without it

#include <sys/wait.h>
#include <boost/asio.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <thread>
#include <tuple>

#include "match_fixtures.hpp"
#include "midsize/groundtruth/calibration.hpp"
#include "midsize/groundtruth/evaluation.hpp"
#include "midsize/groundtruth/ssl_vision.hpp"
#include "midsize/sim/match_loader.hpp"
#include "result_fixtures.hpp"

namespace gt = midsize::groundtruth;
namespace ms = midsize::sim;

namespace {

ms::MatchModel default_match() {
  const ms::LoadResult r = ms::load_match_file(ms::default_config_dir() + "/matches/default.yaml");
  EXPECT_TRUE(r) << (r ? "" : r.error().message());
  return *r;
}

/// A world with the match's robots at the given poses, standing, and the ball.
ms::WorldState world_with(const ms::MatchModel& m, const std::vector<ms::Pose2>& poses,
                          ms::Vec2 ball) {
  ms::WorldState w;
  w.robots.resize(m.robots.size());
  for (std::size_t i = 0; i < poses.size() && i < w.robots.size(); ++i) w.robots[i].pose = poses[i];
  for (std::size_t i = poses.size(); i < w.robots.size(); ++i) {
    w.robots[i].pose = {-4.0 + 1.0 * static_cast<double>(i), 2.5, 0.0};
  }
  w.ball.position = ball;
  return w;
}

/// The detection of robot `i` of the model in a frame, if any.
const gt::RobotDetection* find(const gt::Frame& f, const ms::MatchModel& m, std::size_t i) {
  for (const gt::RobotDetection& d : f.robots) {
    if (d.team == static_cast<int>(m.robots[i].team.value) &&
        d.number == static_cast<std::uint32_t>(m.robots[i].number)) {
      return &d;
    }
  }
  return nullptr;
}

}  // namespace

TEST(Camera, ProjectionRoundTripsWithinAMillimetre) {
  for (const char* preset : {"default.yaml", "msl-5v5.yaml"}) {
    const ms::LoadResult r = ms::load_match_file(ms::default_config_dir() + "/matches/" + preset);
    ASSERT_TRUE(r);
    for (const gt::Camera& c : gt::cameras_of(r->groundtruth)) {
      double worst = 0.0;
      for (double z : {0.0, 0.11, 0.6, 0.7}) {
        for (int u = 0; u <= c.width(); u += 39) {
          for (int v = 0; v <= c.height(); v += 29) {  // the corners included
            const auto p = c.to_field(u, v, z);
            ASSERT_TRUE(p);
            const auto px = c.project({p->x(), p->y(), z});
            ASSERT_TRUE(px);
            EXPECT_NEAR(px->x(), u, 1e-6);
            EXPECT_NEAR(px->y(), v, 1e-6);
            const auto back = c.to_field(px->x(), px->y(), z);
            worst = std::max(worst, (*back - *p).norm());
          }
        }
      }
      EXPECT_LT(worst, 1e-3) << preset << " camera " << c.id();
    }
  }
}

TEST(Camera, TheSetUpMustSeeTheWholeField) {
  const ms::MatchModel m = default_match();
  EXPECT_FALSE(
      gt::coverage_problem(gt::cameras_of(m.groundtruth), m.field, 0.7, gt::kPatternRadiusM));
  // one camera sees half the field: the message names the unseen half
  ms::GroundTruthDef one = m.groundtruth;
  one.cameras.resize(1);
  const auto half = gt::coverage_problem(gt::cameras_of(one), m.field, 0.7, gt::kPatternRadiusM);
  ASSERT_TRUE(half);
  EXPECT_NE(half->find("between x 0."), std::string::npos) << *half;
  EXPECT_NE(half->find(".. 5.20 m"), std::string::npos) << *half;
  // the seed's "about 3 m" with a 90° lens on a 4:3 image does not cover it
  ms::GroundTruthDef low = m.groundtruth;
  for (ms::CameraDef& c : low.cameras) c.height_m = 3.0;
  ms::MatchModel lowm = m;
  lowm.groundtruth = low;
  const auto refused = gt::System::create(lowm);
  ASSERT_FALSE(refused);
  const std::string error = refused.error().message();
  EXPECT_NE(error.find("leave part of the field unseen"), std::string::npos) << error;
}

TEST(GroundTruthConfig, TheMatchFileChoosesPresetsAndOverridesAndIsChecked) {
  const std::string teams =
      "teams:\n  - {name: a, robots: [{number: 1, type: agilo}]}\n"
      "  - {name: b, color: magenta, robots: [{number: 1, type: sparrow}]}\n";
  ms::LoadResult r = ms::load_match_string("field: {preset: msl}\n" + teams);
  ASSERT_TRUE(r) << r.error().message();
  EXPECT_EQ(r->groundtruth.preset, "msl");
  EXPECT_EQ(r->groundtruth.cameras.size(), 4u);
  r = ms::load_match_string(
      "groundtruth: {live: true, global_state: true, rate_hz: 30, realism: {noise_sigma: 6}}\n" +
      teams);
  ASSERT_TRUE(r) << r.error().message();
  EXPECT_TRUE(r->groundtruth.live);
  EXPECT_TRUE(r->groundtruth.global_state);
  EXPECT_EQ(r->groundtruth.rate_hz, 30.0);
  EXPECT_EQ(r->groundtruth.noise_sigma, 6.0);
  EXPECT_EQ(r->groundtruth.cameras.size(), 2u) << "the field's preset";
  r = ms::load_match_string("groundtruth: {cameras: [{position: [0, 0, 0.5]}]}\n" + teams);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message().find("height must be 1 to 30 m"), std::string::npos);
  r = ms::load_match_string("groundtruth: {lens: wide}\n" + teams);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message().find("unknown key 'lens'"), std::string::npos);
  r = ms::load_match_string("groundtruth: {preset: attic}\n" + teams);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message().find("unknown groundtruth preset 'attic'"), std::string::npos);
}

TEST(GroundTruth, NumbersTheMarkerCannotEncodeAreRefused) {
  ms::MatchModel m = midsize::test::load_or_fail(
      "teams:\n  - {name: a, robots: [{number: 16, type: agilo}]}\n"
      "  - {name: b, color: magenta, robots: [{number: 1, type: sparrow}]}\n");
  const auto refused = gt::System::create(m);
  ASSERT_FALSE(refused);
  const std::string error = refused.error().message();
  EXPECT_NE(error.find("encodes numbers 1 to 15"), std::string::npos) << error;
}

TEST(GroundTruth, EveryRobotAndTheBallAreFoundInACleanFrame) {
  ms::MatchModel m = default_match();
  m.groundtruth.noise_sigma = 0;
  m.groundtruth.illumination_variation = 0;
  m.groundtruth.exposure_s = 0;
  auto system = midsize::test::created_or_fail(gt::System::create(m));
  ASSERT_TRUE(system);
  const ms::WorldState w = world_with(m,
                                      {{-4.5, 0, 0},
                                       {-2, 1.5, 1},
                                       {-1, -2, -2},
                                       {-0.1, 0.4, 3},
                                       {4.5, 0, 3.1},
                                       {2, -1.5, -1},
                                       {1, 2, 0.5},
                                       {3.5, 2.8, 2}},
                                      {0.6, -0.7});
  const gt::Frame f = system->capture(w, 0);
  for (std::size_t i = 0; i < m.robots.size(); ++i) {
    const gt::RobotDetection* d = find(f, m, i);
    ASSERT_NE(d, nullptr) << "robot " << i;
    EXPECT_LT(std::hypot(d->x_m - w.robots[i].pose.x, d->y_m - w.robots[i].pose.y), 0.005);
    EXPECT_LT(std::abs(std::remainder(d->theta_rad - w.robots[i].pose.theta, 2 * std::numbers::pi)),
              0.01);
    EXPECT_GT(d->confidence, 0.8);
  }
  EXPECT_EQ(f.robots.size(), m.robots.size());
  ASSERT_EQ(f.balls.size(), 1u);
  EXPECT_LT(std::hypot(f.balls[0].x_m - 0.6, f.balls[0].y_m + 0.7), 0.01);
}

TEST(GroundTruth, TheAccuracyGoalsHoldAtDefaultRealism) {
  const ms::MatchModel m = default_match();
  auto system = midsize::test::created_or_fail(gt::System::create(m));
  ASSERT_TRUE(system);
  for (const gt::Accuracy& a :
       {gt::evaluate_static(*system, m, 40), gt::evaluate_dynamic(*system, m, 8.0)}) {
    const nlohmann::json j = a.to_json();
    EXPECT_GT(a.frames, 30u);
    EXPECT_LE(j["pos_err_max_cm"].get<double>(), 2.0) << j.dump();
    EXPECT_LE(j["orient_err_max_deg"].get<double>(), 1.0) << j.dump();
    EXPECT_LE(j["robot_fp_pct"].get<double>(), 0.05) << j.dump();
    EXPECT_LE(j["ball_fp_pct"].get<double>(), 0.05) << j.dump();
    EXPECT_LE(j["robot_fn_pct"].get<double>(), 0.5) << j.dump();
    EXPECT_LE(j["ball_fn_pct"].get<double>(), 0.5) << j.dump();
    EXPECT_EQ(a.identity_swaps, 0u);
    EXPECT_GT(a.expected_balls, 0u);
  }
}

TEST(GroundTruth, TheImagesAreAFunctionOfTheStateTheSeedAndTheFrameNumber) {
  const ms::MatchModel m = default_match();
  auto a = midsize::test::created_or_fail(gt::System::create(m));
  auto b = midsize::test::created_or_fail(gt::System::create(m));
  ASSERT_TRUE(a && b);
  const ms::WorldState w = world_with(m, {{-2, 0, 0.3}}, {1, 1});
  cv::Mat x, y, z;
  a->render(0, w, 7, x);
  b->render(0, w, 7, y);
  a->render(0, w, 8, z);
  EXPECT_EQ(cv::norm(x, y, cv::NORM_INF), 0.0) << "same state, seed and frame: same image";
  EXPECT_GT(cv::norm(x, z, cv::NORM_L1) / static_cast<double>(x.total() * 3), 2.0)
      << "the sensor noise changes from frame to frame";
  ms::MatchModel other = m;
  other.seed = m.seed + 1;
  auto c = midsize::test::created_or_fail(gt::System::create(other));
  c->render(0, w, 7, z);
  EXPECT_GT(cv::norm(x, z, cv::NORM_L1), 0.0) << "another seed, other noise";
}

TEST(GroundTruthBadInput, TouchingRobotsAndRobotsAtTheEdgeGetNoFalseIdentity) {
  const ms::MatchModel m = default_match();
  auto system = midsize::test::created_or_fail(gt::System::create(m));
  ASSERT_TRUE(system);
  const double w0 = m.robot_types[0].width_m;
  // robots 0 and 1 side by side, touching; robot 2 where the last image ends:
  // its marker pattern is cut by the image border
  ms::WorldState w = world_with(m, {{-2, 0, 0}, {-2, w0 + 0.001, 0}, {5.0, 0.0, 0.7}}, {1.5, 1.5});
  while (gt::robot_expected(system->cameras(), w, m, 2) && w.robots[2].pose.x < 8.0) {
    w.robots[2].pose.x += 0.01;
  }
  w.robots[2].pose.x += 0.05;  // a few centimetres of the pattern beyond the border
  ASSERT_LT(w.robots[2].pose.x, m.field.half_length() + m.field.boundary_m) << "inside the barrier";
  const gt::Frame f = system->capture(w, 0);
  gt::Accuracy acc;
  acc.add(f, m, w, system->cameras());
  EXPECT_EQ(acc.robot_fp, 0u);
  EXPECT_EQ(acc.identity_swaps, 0u);
  EXPECT_NE(find(f, m, 0), nullptr);
  EXPECT_NE(find(f, m, 1), nullptr);
  if (const gt::RobotDetection* d = find(f, m, 2)) {
    EXPECT_LT(std::hypot(d->x_m - w.robots[2].pose.x, d->y_m), 0.05) << "if seen, seen right";
  }
}

TEST(GroundTruthBadInput, AHiddenCodeDiscNeverGivesAnotherRobotsNumber) {
  const ms::MatchModel m = default_match();
  auto system = midsize::test::created_or_fail(gt::System::create(m));
  ASSERT_TRUE(system);
  std::uint64_t partial = 0, rejected = 0, found = 0;
  for (int k = 0; k < 4; ++k) {
    // robot 0 (AGILO 1) under camera 0; one of its code discs painted over
    const ms::WorldState w = world_with(m, {{-2.5, 0.3, 0.4 + k}}, {2, -2});
    cv::Mat img;
    system->render(0, w, static_cast<std::uint64_t>(k), img);
    const gt::Camera& cam = system->cameras()[0];
    const double a = w.robots[0].pose.theta + gt::kCodeAnglesDeg[k] * std::numbers::pi / 180.0;
    const auto px = cam.project({w.robots[0].pose.x + gt::kCodeDistanceM * std::cos(a),
                                 w.robots[0].pose.y + gt::kCodeDistanceM * std::sin(a),
                                 m.robot_types[0].height_m});
    ASSERT_TRUE(px);
    cv::circle(img, cv::Point(static_cast<int>(px->x()), static_cast<int>(px->y())), 7,
               cv::Scalar(35, 35, 35), cv::FILLED);
    const gt::CameraFrame f = system->detect(0, img);
    partial += f.counts.partial_patterns;
    rejected += f.counts.rejected_groups;
    for (const gt::RobotDetection& d : f.robots) {
      if (std::hypot(d.x_m - w.robots[0].pose.x, d.y_m - w.robots[0].pose.y) > 0.1) continue;
      EXPECT_EQ(d.team, 0);
      EXPECT_EQ(d.number, 1u) << "never another robot's number";
      EXPECT_LT(d.confidence, 0.5) << "three discs: low confidence";
      ++found;
    }
  }
  EXPECT_EQ(partial + rejected, 4u) << "each hidden disc is counted";
  EXPECT_EQ(partial, found);
}

TEST(GroundTruthBadInput, AColourTableThatDoesNotFitTheLightGivesNoFalseIdentity) {
  const ms::MatchModel m = default_match();
  // a strong colour cast: the table's hue windows no longer fit every colour
  auto system = midsize::test::created_or_fail(gt::System::create(m, gt::ImageOptions{1.5, 1.0, 0.55}));
  ASSERT_TRUE(system);
  const gt::Accuracy a = gt::evaluate_static(*system, m, 20);
  EXPECT_EQ(a.robot_fp, 0u);
  EXPECT_EQ(a.identity_swaps, 0u);
  EXPECT_GT(a.robot_fn + a.counts.rejected_groups + a.counts.partial_patterns, 0u)
      << "what the table misses is counted";
}

TEST(SslVision, DatagramsParseAndCarryMillimetresAndRadians) {
  const ms::MatchModel m = default_match();
  auto system = midsize::test::created_or_fail(gt::System::create(m));
  ASSERT_TRUE(system);
  boost::asio::io_context io;
  boost::asio::ip::udp::socket rx(io, {boost::asio::ip::address_v4::loopback(), 0});
  gt::SslVisionTarget target;
  target.port = rx.local_endpoint().port();
  auto tx = midsize::test::created_or_fail(gt::SslVisionSender::open(target));
  ASSERT_TRUE(tx);
  const ms::WorldState w = world_with(m, {{-2.25, 1.5, 0.5}}, {1.2, -0.4});
  const gt::Frame f = system->capture(w, 0);
  const double before_unix_s =
      std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  tx->send(f, m, system->cameras(), before_unix_s - 0.01);
  EXPECT_EQ(tx->datagrams_sent(), 3u) << "geometry, then one detection frame per camera";
  bool geometry = false, robot = false, ball = false;
  for (int k = 0; k < 3; ++k) {
    char buf[65536];
    const std::size_t n = rx.receive(boost::asio::buffer(buf));
    SSL_WrapperPacket p;
    ASSERT_TRUE(p.ParseFromArray(buf, static_cast<int>(n)));
    if (p.has_geometry()) {
      geometry = true;
      EXPECT_EQ(p.geometry().field().field_length(), 10400);
      EXPECT_EQ(p.geometry().field().field_width(), 6400);
      EXPECT_EQ(p.geometry().calib_size(), 2);
      EXPECT_NEAR(p.geometry().calib(0).derived_camera_world_tz(), 4500.0, 1e-3);
      // ssl-vision's own names: the left field's left penalty stretch lies at y < 0
      for (const SSL_FieldLineSegment& l : p.geometry().field().field_lines()) {
        if (l.name() == "LeftFieldLeftPenaltyStretch" || l.name() == "RightFieldRightPenaltyStretch") {
          EXPECT_LT(l.p1().y(), 0.0) << l.name();
        }
        if (l.name() == "LeftFieldRightPenaltyStretch" || l.name() == "RightFieldLeftPenaltyStretch") {
          EXPECT_GT(l.p1().y(), 0.0) << l.name();
        }
      }
      // a barrel lens in the legacy model ssl-vision's receivers undistort with: a > 0
      EXPECT_GT(p.geometry().calib(0).distortion(), 0.0f);
    }
    if (p.has_detection()) {
      // Unix time, as the protocol defines: captured before it was sent
      EXPECT_NEAR(p.detection().t_capture(), before_unix_s - 0.01, 1e-3);
      EXPECT_GE(p.detection().t_sent(), before_unix_s);
      EXPECT_LT(p.detection().t_sent() - before_unix_s, 5.0);
      for (const SSL_DetectionRobot& r : p.detection().robots_blue()) {
        if (r.robot_id() != 1) continue;
        robot = true;
        EXPECT_NEAR(r.x(), -2250.0, 15.0);
        EXPECT_NEAR(r.y(), 1500.0, 15.0);
        EXPECT_NEAR(r.orientation(), 0.5, 0.02);
      }
      for (const SSL_DetectionBall& b : p.detection().balls()) {
        ball = true;
        EXPECT_NEAR(b.x(), 1200.0, 20.0);
        EXPECT_NEAR(b.y(), -400.0, 20.0);
      }
    }
  }
  EXPECT_TRUE(geometry && robot && ball);
  gt::SslVisionTarget bad;
  bad.address = "not-an-address";
  const auto refused = gt::SslVisionSender::open(bad);
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.error().message().find("bad SSL-Vision address"), std::string::npos);
}

TEST(Calibration, ThePoseComesBackFromTheFieldLinesAndDetectionRunsWithIt) {
  const ms::MatchModel m = default_match();
  auto system = midsize::test::created_or_fail(gt::System::create(m));
  ASSERT_TRUE(system);
  std::vector<gt::Camera> estimates;
  for (const gt::Camera& c : system->cameras()) {
    // a guess 15 cm and 2° off, as a tape-measure installation might be
    const auto r = gt::calibrate(*system, c.id(), gt::perturbed(c, 0.15, 2.0));
    ASSERT_TRUE(r) << r.error().message();
    EXPECT_GE(r->junctions_found, 8);
    EXPECT_LT(r->reprojection_rms_px, 1.0);
    EXPECT_LT(r->position_error_cm, 10.0);
    EXPECT_LT(r->rotation_error_deg, 1.0);
    EXPECT_LT(r->position_error_cm,
              100.0 * (gt::perturbed(c, 0.15, 2.0).position() - c.position()).norm())
        << "better than the guess";
    estimates.push_back(r->estimate);
  }
  system->use_detection_cameras(estimates);
  const gt::Accuracy a = gt::evaluate_static(*system, m, 10);
  EXPECT_EQ(a.robot_fp, 0u);
  EXPECT_EQ(a.robot_fn, 0u);
  EXPECT_LT(a.to_json()["pos_err_max_cm"].get<double>(), 5.0);
  // a guess far off finds too few junctions, and says so
  const auto far_off = gt::calibrate(*system, 0, gt::perturbed(system->cameras()[0], 1.0, 10.0));
  ASSERT_FALSE(far_off);
  EXPECT_NE(far_off.error().message().find("line junctions"), std::string::npos)
      << far_off.error().message();
}

TEST(SslVision, TheMulticastGroupIsReachedOnTheLoopbackInterface) {
  namespace asio = boost::asio;
  const ms::MatchModel m = default_match();
  auto system = midsize::test::created_or_fail(gt::System::create(m));
  ASSERT_TRUE(system);
  asio::io_context io;
  asio::ip::udp::socket rx(io);
  rx.open(asio::ip::udp::v4());
  rx.set_option(asio::ip::udp::socket::reuse_address(true));
  rx.bind({asio::ip::address_v4::any(), 0});
  boost::system::error_code ec;
  rx.set_option(asio::ip::multicast::join_group(asio::ip::make_address_v4("224.5.23.2"),
                                                asio::ip::address_v4::loopback()),
                ec);
  if (ec)
    GTEST_SKIP() << "this machine's loopback interface joins no multicast group: " << ec.message();
  gt::SslVisionTarget target;
  target.multicast = true;
  target.port = rx.local_endpoint().port();
  auto tx = midsize::test::created_or_fail(gt::SslVisionSender::open(target));
  ASSERT_TRUE(tx);
  tx->send(system->capture(world_with(m, {}, {0, 0}), 0), m, system->cameras(), 0.0);
  char buf[65536];
  rx.non_blocking(true);
  std::size_t n = 0;
  for (int k = 0; k < 100 && n == 0; ++k) {
    n = rx.receive(asio::buffer(buf), 0, ec);
    if (ec) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_GT(n, 0u) << "no datagram arrived on 224.5.23.2";
  SSL_WrapperPacket p;
  EXPECT_TRUE(p.ParseFromArray(buf, static_cast<int>(n)));
}

namespace {

/// Runs midsize-groundtruth; its exit status and what it printed.
std::pair<int, std::string> run_tool(const std::string& args) {
  const std::string out = ::testing::TempDir() + "/midsize_groundtruth_tool.txt";
  const int status = std::system(
      (std::string(MIDSIZE_BIN_DIR) + "/midsize-groundtruth " + args + " > " + out + " 2>&1")
          .c_str());
  std::ifstream in(out);
  std::stringstream text;
  text << in.rdbuf();
  return {WEXITSTATUS(status), text.str()};
}

}  // namespace

TEST(GroundTruthTool, ChecksEvaluatesAndRefusesWithReasons) {
  auto [code, text] = run_tool("check");
  EXPECT_EQ(code, 0) << text;
  EXPECT_NE(text.find("the cameras see the whole seed-lab field"), std::string::npos) << text;
  std::tie(code, text) = run_tool("eval --static-frames 8 --dynamic-s 1 --json --quiet");  // progress goes to stderr
  EXPECT_EQ(code, 0) << text;
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  ASSERT_FALSE(j.is_discarded()) << text;
  for (const char* key : {"pos_err_mean_cm", "pos_err_p95_cm", "pos_err_p99_cm", "pos_err_max_cm",
                          "orient_err_mean_deg", "orient_err_p95_deg", "orient_err_p99_deg",
                          "orient_err_max_deg", "robot_fp_pct", "robot_fn_pct", "ball_fp_pct",
                          "ball_fn_pct", "frames", "expected_objects"}) {
    EXPECT_TRUE(j["static"].contains(key)) << key;
    EXPECT_TRUE(j["dynamic"].contains(key)) << key;
  }
  EXPECT_TRUE(j["goals_met"].get<bool>());
  const std::string dir = ::testing::TempDir() + "/midsize_gt_one_camera";
  std::filesystem::create_directories(dir);
  std::ofstream(dir + "/one.yaml")
      << "groundtruth: {cameras: [{position: [-2.6, 0, 4.5], yaw_deg: 90}]}\n"
         "teams:\n  - {name: a, robots: [{number: 1, type: agilo}]}\n"
         "  - {name: b, color: magenta, robots: [{number: 1, type: sparrow}]}\n";
  std::tie(code, text) = run_tool("check --config " + dir + "/one.yaml");
  EXPECT_EQ(code, 2);
  EXPECT_NE(text.find("leave part of the field unseen"), std::string::npos) << text;
  EXPECT_NE(text.find("between x 0.30 .. 5.20 m"), std::string::npos) << text;
  std::tie(code, text) =
      run_tool("eval --dump /proc/no/such/dir --static-frames 1 --dynamic-s 0.1");
  EXPECT_EQ(code, 2) << text;
  EXPECT_NE(text.find("cannot write the images"), std::string::npos) << text;
}

// ssl-vision's legacy camera model has one coefficient and ignores one <= 0;
// sending k1 of the radial model (negative for a barrel lens) left receivers
// with the raw distortion (57 px at the field's far corners). One coefficient
// cannot carry k1 and k2 exactly: the fitted one leaves a quarter of that at
// worst (15 px in the image corners, far less near the centre).
TEST(SslVision, TheLensGoesOutInTheLegacyModelReceiversUndistortWith) {
  const ms::MatchModel m = default_match();
  auto system = midsize::test::created_or_fail(gt::System::create(m));
  ASSERT_TRUE(system);
  const ms::FieldDef& field = m.field;
  for (const gt::Camera& c : system->cameras()) {
    const double a = gt::legacy_distortion(c);
    EXPECT_GT(a, 0.0);
    // where the camera sees the field, how far the legacy undistortion lands from the exact one
    auto worst_on_field = [&](double coefficient) {
      double worst = 0.0;
      for (double x = -field.half_length(); x <= field.half_length(); x += 0.1) {
        for (double y = -field.half_width(); y <= field.half_width(); y += 0.1) {
          const auto px = c.project({x, y, 0.0});
          if (!px || !c.in_image(*px)) continue;
          const Eigen::Vector2d d((px->x() - 0.5 * c.width()) / c.focal_px(),
                                  (px->y() - 0.5 * c.height()) / c.focal_px());
          const double rd = d.norm();
          const double legacy = coefficient > 0.0 ? rd * (1.0 + coefficient * rd * rd) : rd;
          worst = std::max(worst, c.focal_px() * std::abs(legacy - c.undistort(d).norm()));
        }
      }
      return worst;
    };
    const double on_field = worst_on_field(a), before = worst_on_field(c.k1());
    const double whole_image = gt::legacy_residual_px(c, a);
    std::printf("camera %d: legacy a = %.5f; worst residual on the field %.2f px (k1 as sent "
                "before: %.1f px), in the image corners %.2f px\n",
                c.id(), a, on_field, before, whole_image);
    EXPECT_LT(on_field, 0.3 * before) << "camera " << c.id();
    EXPECT_LE(on_field, whole_image + 1e-9);
  }
}
