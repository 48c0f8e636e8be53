#include "midsize/groundtruth/ssl_vision.hpp"

// Asio 1.74's headers use std::exchange without including <utility>.
#include <utility>

#include <Eigen/Geometry>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <boost/asio.hpp>
#include <numbers>

namespace midsize::groundtruth {
namespace {

namespace asio = boost::asio;

float mm(double m) { return static_cast<float>(1000.0 * m); }
int imm(double m) { return static_cast<int>(std::lround(1000.0 * m)); }

}  // namespace

namespace {

/// Samples of the distorted radius (normalized) from the image centre to its corner.
std::vector<double> distorted_radii(const Camera& c) {
  const double corner = std::hypot(0.5 * c.width(), 0.5 * c.height()) / c.focal_px();
  std::vector<double> r;
  for (int k = 1; k <= 200; ++k) r.push_back(corner * k / 200.0);
  return r;
}

double undistorted_radius(const Camera& c, double rd) { return c.undistort({rd, 0.0}).norm(); }

}  // namespace

double legacy_distortion(const Camera& c) {
  // the worst pixel error over the image is what a receiver suffers: minimise
  // it (it is convex in a) by golden-section search, from the least-squares fit
  double num = 0.0, den = 0.0;
  for (const double rd : distorted_radii(c)) {
    const double rd3 = rd * rd * rd;
    num += (undistorted_radius(c, rd) - rd) * rd3;
    den += rd3 * rd3;
  }
  const double least_squares = den > 0.0 ? std::max(0.0, num / den) : 0.0;
  double lo = 0.0, hi = 2.0 * least_squares + 1e-6;
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  double x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo);
  double f1 = legacy_residual_px(c, x1), f2 = legacy_residual_px(c, x2);
  for (int k = 0; k < 60; ++k) {
    if (f1 < f2) {
      hi = x2;
      x2 = x1;
      f2 = f1;
      x1 = hi - g * (hi - lo);
      f1 = legacy_residual_px(c, x1);
    } else {
      lo = x1;
      x1 = x2;
      f1 = f2;
      x2 = lo + g * (hi - lo);
      f2 = legacy_residual_px(c, x2);
    }
  }
  return 0.5 * (lo + hi);
}

double legacy_residual_px(const Camera& c, double a) {
  double worst = 0.0;
  for (const double rd : distorted_radii(c)) {
    // the legacy model undistorts only with a > 0 (ssl-vision ignores a <= 0)
    const double ru_legacy = a > 0.0 ? rd * (1.0 + a * rd * rd) : rd;
    worst = std::max(worst, c.focal_px() * std::abs(ru_legacy - undistorted_radius(c, rd)));
  }
  return worst;
}

SSL_DetectionFrame to_ssl(const CameraFrame& frame, std::uint64_t frame_number,
                          double t_capture_s, double t_sent_s, const sim::MatchModel& model) {
  SSL_DetectionFrame f;
  f.set_frame_number(static_cast<std::uint32_t>(frame_number));
  f.set_t_capture(t_capture_s);
  f.set_t_sent(t_sent_s);
  f.set_camera_id(static_cast<std::uint32_t>(frame.camera));
  for (const BallDetection& b : frame.balls) {
    SSL_DetectionBall* o = f.add_balls();
    o->set_confidence(static_cast<float>(b.confidence));
    o->set_area(static_cast<std::uint32_t>(b.area_px));
    o->set_x(mm(b.x_m));
    o->set_y(mm(b.y_m));
    o->set_z(0.0f);
    o->set_pixel_x(static_cast<float>(b.pixel_u));
    o->set_pixel_y(static_cast<float>(b.pixel_v));
  }
  for (const RobotDetection& r : frame.robots) {
    const bool magenta = model.teams[r.team].color == sim::TeamColor::kMagenta;
    SSL_DetectionRobot* o = magenta ? f.add_robots_yellow() : f.add_robots_blue();
    o->set_confidence(static_cast<float>(r.confidence));
    o->set_robot_id(r.number);
    o->set_x(mm(r.x_m));
    o->set_y(mm(r.y_m));
    o->set_orientation(static_cast<float>(r.theta_rad));
    o->set_pixel_x(static_cast<float>(r.pixel_u));
    o->set_pixel_y(static_cast<float>(r.pixel_v));
    o->set_height(mm(r.height_m));
  }
  return f;
}

SSL_GeometryData ssl_geometry(const sim::MatchModel& model, const std::vector<Camera>& cameras) {
  SSL_GeometryData g;
  const sim::FieldDef& f = model.field;
  SSL_GeometryFieldSize* s = g.mutable_field();
  s->set_field_length(imm(f.length_m));
  s->set_field_width(imm(f.width_m));
  s->set_goal_width(imm(f.goal_width_m));
  s->set_goal_depth(imm(f.goal_depth_m));
  s->set_boundary_width(imm(f.boundary_m));
  s->set_penalty_area_depth(imm(f.penalty_area_depth_m));
  s->set_penalty_area_width(imm(f.penalty_area_width_m));
  s->set_center_circle_radius(imm(f.centre_circle_radius_m));
  s->set_line_thickness(imm(f.line_width_m));
  s->set_goal_center_to_penalty_mark(imm(f.penalty_mark_distance_m));
  s->set_goal_height(imm(f.goal_height_m));
  s->set_ball_radius(mm(model.ball.radius_m));
  double robot_radius = 0.0;
  for (const sim::RobotTypeDef& t : model.robot_types) {
    robot_radius = std::max(robot_radius, 0.5 * std::hypot(t.length_m, t.width_m));
  }
  s->set_max_robot_radius(mm(robot_radius));
  const double hx = f.half_length(), hy = f.half_width();
  auto line = [&](const char* name, double x0, double y0, double x1, double y1,
                  SSL_FieldShapeType type) {
    SSL_FieldLineSegment* l = s->add_field_lines();
    l->set_name(name);
    l->mutable_p1()->set_x(mm(x0));
    l->mutable_p1()->set_y(mm(y0));
    l->mutable_p2()->set_x(mm(x1));
    l->mutable_p2()->set_y(mm(y1));
    l->set_thickness(mm(f.line_width_m));
    l->set_type(type);
  };
  line("TopTouchLine", -hx, hy, hx, hy, TopTouchLine);
  line("BottomTouchLine", -hx, -hy, hx, -hy, BottomTouchLine);
  line("LeftGoalLine", -hx, -hy, -hx, hy, LeftGoalLine);
  line("RightGoalLine", hx, -hy, hx, hy, RightGoalLine);
  line("HalfwayLine", 0, -hy, 0, hy, HalfwayLine);
  const double pd = f.penalty_area_depth_m, pw = 0.5 * f.penalty_area_width_m;
  line("LeftPenaltyStretch", -hx + pd, -pw, -hx + pd, pw, LeftPenaltyStretch);
  line("RightPenaltyStretch", hx - pd, -pw, hx - pd, pw, RightPenaltyStretch);
  // named as ssl-vision's own field names them: "left" and "right" as seen
  // from each goal looking into the field, so the left field's left side is y < 0
  line("LeftFieldLeftPenaltyStretch", -hx, -pw, -hx + pd, -pw, LeftFieldLeftPenaltyStretch);
  line("LeftFieldRightPenaltyStretch", -hx, pw, -hx + pd, pw, LeftFieldRightPenaltyStretch);
  line("RightFieldRightPenaltyStretch", hx, -pw, hx - pd, -pw, RightFieldRightPenaltyStretch);
  line("RightFieldLeftPenaltyStretch", hx, pw, hx - pd, pw, RightFieldLeftPenaltyStretch);
  SSL_FieldCircularArc* arc = s->add_field_arcs();
  arc->set_name("CenterCircle");
  arc->mutable_center()->set_x(0);
  arc->mutable_center()->set_y(0);
  arc->set_radius(mm(f.centre_circle_radius_m));
  arc->set_a1(0);
  arc->set_a2(static_cast<float>(2.0 * std::numbers::pi));
  arc->set_thickness(mm(f.line_width_m));
  arc->set_type(CenterCircle);
  for (const Camera& c : cameras) {
    SSL_GeometryCameraCalibration* k = g.add_calib();
    k->set_camera_id(static_cast<std::uint32_t>(c.id()));
    k->set_focal_length(static_cast<float>(c.focal_px()));
    k->set_principal_point_x(0.5f * static_cast<float>(c.width()));
    k->set_principal_point_y(0.5f * static_cast<float>(c.height()));
    k->set_distortion(static_cast<float>(legacy_distortion(c)));
    const Eigen::Quaterniond q(c.rotation());  // world to camera
    k->set_q0(static_cast<float>(q.x()));
    k->set_q1(static_cast<float>(q.y()));
    k->set_q2(static_cast<float>(q.z()));
    k->set_q3(static_cast<float>(q.w()));
    const Eigen::Vector3d t = -(c.rotation() * c.position());  // world origin in camera frame
    k->set_tx(mm(t.x()));
    k->set_ty(mm(t.y()));
    k->set_tz(mm(t.z()));
    k->set_derived_camera_world_tx(mm(c.position().x()));
    k->set_derived_camera_world_ty(mm(c.position().y()));
    k->set_derived_camera_world_tz(mm(c.position().z()));
    k->set_pixel_image_width(static_cast<std::uint32_t>(c.width()));
    k->set_pixel_image_height(static_cast<std::uint32_t>(c.height()));
  }
  return g;
}

struct SslVisionSender::Impl {
  asio::io_context io;
  asio::ip::udp::socket socket{io};
  asio::ip::udp::endpoint to;
  std::atomic<std::uint64_t> sent{0}, errors{0};  // read from other threads
  std::uint64_t frames = 0;
  std::string bytes;
  SslVisionTarget::Clock clock = SslVisionTarget::Clock::kUnix;
};

SslVisionSender::SslVisionSender() : impl_(std::make_unique<Impl>()) {}
SslVisionSender::~SslVisionSender() = default;

Result<std::unique_ptr<SslVisionSender>> SslVisionSender::open(const SslVisionTarget& target) {
  std::unique_ptr<SslVisionSender> s(new SslVisionSender());
  Impl& im = *s->impl_;
  boost::system::error_code ec;
  const auto address = asio::ip::make_address(target.multicast ? "224.5.23.2" : target.address, ec);
  if (ec || !address.is_v4()) {
    return Error{"bad SSL-Vision address '" + target.address + "' (an IPv4 address)"};
  }
  im.to = asio::ip::udp::endpoint(address, target.port);
  im.clock = target.clock;
  im.socket.open(asio::ip::udp::v4(), ec);
  if (!ec && target.multicast) {
    // on the loopback interface only, and no further than this machine
    im.socket.set_option(asio::ip::multicast::outbound_interface(asio::ip::address_v4::loopback()),
                         ec);
    if (!ec) im.socket.set_option(asio::ip::multicast::hops(1), ec);
    if (!ec) im.socket.set_option(asio::ip::multicast::enable_loopback(true), ec);
  }
  if (!ec) im.socket.non_blocking(true, ec);
  if (ec) {
    return Error{"cannot open the SSL-Vision UDP socket: " + ec.message()};
  }
  return s;
}

void SslVisionSender::send(const Frame& frame, const sim::MatchModel& model,
                           const std::vector<Camera>& cameras, double captured_unix_s) {
  Impl& im = *impl_;
  const double sent_unix_s =
      std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  const bool sim_time = im.clock == SslVisionTarget::Clock::kSim;
  auto put = [&](const SSL_WrapperPacket& p) {
    p.SerializeToString(&im.bytes);
    boost::system::error_code ec;
    im.socket.send_to(asio::buffer(im.bytes), im.to, 0, ec);
    ec ? ++im.errors : ++im.sent;  // a full socket buffer drops the datagram, as UDP does
  };
  if (im.frames % 45 == 0) {  // geometry every 3 s at 15 Hz
    SSL_WrapperPacket p;
    *p.mutable_geometry() = ssl_geometry(model, cameras);
    put(p);
  }
  ++im.frames;
  for (const CameraFrame& c : frame.cameras) {
    SSL_WrapperPacket p;
    *p.mutable_detection() =
        to_ssl(c, frame.number, sim_time ? frame.capture_time_s : captured_unix_s,
               sim_time ? frame.capture_time_s : sent_unix_s, model);
    put(p);
  }
}

std::uint64_t SslVisionSender::datagrams_sent() const { return impl_->sent; }
std::uint64_t SslVisionSender::send_errors() const { return impl_->errors; }

}  // namespace midsize::groundtruth
