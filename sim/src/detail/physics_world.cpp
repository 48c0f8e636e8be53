#include "detail/physics_world.hpp"

#include "midsize/sim/assert.hpp"

#include <cmath>
#include <numbers>

namespace midsize::sim::detail {
namespace {

void add_box(b2Body* body, double cx, double cy, double hx, double hy, float restitution,
             float friction) {
  b2PolygonShape shape;
  shape.SetAsBox(static_cast<float>(hx), static_cast<float>(hy), to_b2(cx, cy), 0.0f);
  b2FixtureDef fd;
  fd.shape = &shape;
  fd.restitution = restitution;
  fd.friction = friction;
  body->CreateFixture(&fd);
}

void add_static_geometry(b2World& world, const FieldDef& f) {
  b2BodyDef bd;
  bd.type = b2_staticBody;
  bd.userData.pointer = kStaticTag;
  b2Body* body = world.CreateBody(&bd);

  // safety barrier: four thick boards just outside the run-off
  constexpr double kBoard = 0.2;  // half thickness, m; thick so nothing tunnels
  const double bx = f.half_length() + f.boundary_m;
  const double by = f.half_width() + f.boundary_m;
  add_box(body, 0.0, by + kBoard, bx + 2 * kBoard, kBoard, 0.3f, 0.3f);
  add_box(body, 0.0, -by - kBoard, bx + 2 * kBoard, kBoard, 0.3f, 0.3f);
  add_box(body, bx + kBoard, 0.0, kBoard, by, 0.3f, 0.3f);
  add_box(body, -bx - kBoard, 0.0, kBoard, by, 0.3f, 0.3f);

  // goals: square posts on the goal line, soft nets behind it
  constexpr double kNet = 0.01;  // half thickness of a net panel, m
  const double p = f.post_size_m;
  for (double side : {-1.0, 1.0}) {
    const double line_x = side * (f.half_length() - 0.5 * f.line_width_m);
    for (double up : {-1.0, 1.0}) {
      add_box(body, line_x, up * (0.5 * f.goal_width_m + 0.5 * p), 0.5 * p, 0.5 * p, 0.5f, 0.3f);
      // side net from the goal line to the back net
      add_box(body, side * (f.half_length() + 0.5 * f.goal_depth_m),
              up * (0.5 * f.goal_width_m + kNet), 0.5 * f.goal_depth_m, kNet, 0.05f, 0.6f);
    }
    add_box(body, side * (f.half_length() + f.goal_depth_m + kNet), 0.0, kNet,
            0.5 * f.goal_width_m + 2 * kNet, 0.05f, 0.6f);
  }
}

/// Footprint polygon in the robot frame (x forward), chamfered when asked.
b2PolygonShape footprint(const RobotTypeDef& t) {
  const double l = 0.5 * t.length_m;
  const double w = 0.5 * t.width_m;
  const double c = t.chamfer_m;
  b2PolygonShape shape;
  if (c <= 0.0) {
    shape.SetAsBox(static_cast<float>(l), static_cast<float>(w));
    return shape;
  }
  const b2Vec2 v[8] = {to_b2(l, -w + c), to_b2(l, w - c),   to_b2(l - c, w),   to_b2(-l + c, w),
                       to_b2(-l, w - c), to_b2(-l, -w + c), to_b2(-l + c, -w), to_b2(l - c, -w)};
  shape.Set(v, 8);
  return shape;
}

/// The two arms of the ball handler, left (+y) first.
void handler_arms(const RobotTypeDef& t, b2PolygonShape out[2]) {
  constexpr double kArm = 0.02;  // arm thickness, m
  const double x0 = 0.5 * t.length_m;
  const double x1 = x0 + t.handler_depth_m;
  for (int k = 0; k < 2; ++k) {
    const double s = k == 0 ? 1.0 : -1.0;
    if (t.handler == BallHandler::kGuideRail) {
      // a V: from the edge of the flat front out to the mouth
      const double y0 = 0.5 * t.handler_throat_m;
      const double y1 = 0.5 * t.handler_mouth_m;
      const b2Vec2 v[4] = {to_b2(x0, s * y0), to_b2(x1, s * y1), to_b2(x1, s * (y1 + kArm)),
                           to_b2(x0, s * (y0 + kArm))};
      out[k].Set(v, 4);
    } else {
      // parallel bumpers either side of a flat kicker plate
      const double y = 0.5 * t.handler_mouth_m + 0.5 * kArm;
      out[k].SetAsBox(static_cast<float>(0.5 * t.handler_depth_m), static_cast<float>(0.5 * kArm),
                      to_b2(0.5 * (x0 + x1), s * y), 0.0f);
    }
  }
}

}  // namespace

PhysicsWorld build_physics_world(const MatchModel& model, std::span<const BodyPlacement> at) {
  MIDSIZE_ASSERT(at.empty() || at.size() == model.robots.size() + 1);
  PhysicsWorld pw;
  pw.world = std::make_unique<b2World>(b2Vec2(0.0f, 0.0f));  // top-down: no gravity
  pw.world->SetAllowSleeping(true);
  pw.world->SetContinuousPhysics(true);
  add_static_geometry(*pw.world, model.field);

  {
    const BallDef& b = model.ball;
    b2BodyDef bd;
    bd.type = b2_dynamicBody;
    bd.bullet = true;  // continuous collision against robots too: a hard kick must not tunnel
    if (!at.empty()) {
      bd.position = at[0].position;
      bd.angle = at[0].angle;
    }
    bd.angularDamping = static_cast<float>(b.spin_damping_per_s);
    bd.userData.pointer = kBallTag;
    pw.ball = pw.world->CreateBody(&bd);
    b2CircleShape circle;
    circle.m_radius = static_cast<float>(b.radius_m);
    b2FixtureDef fd;
    fd.shape = &circle;
    fd.density = static_cast<float>(b.mass_kg / (std::numbers::pi * b.radius_m * b.radius_m));
    fd.restitution = static_cast<float>(b.restitution);
    fd.friction = static_cast<float>(b.friction);
    pw.ball->CreateFixture(&fd);
  }

  for (const RobotDef& r : model.robots) {
    const RobotTypeDef& t = model.robot_types[static_cast<std::size_t>(r.type_index)];
    b2BodyDef bd;
    bd.type = b2_dynamicBody;
    bd.position = to_b2(r.start.x, r.start.y);
    bd.angle = static_cast<float>(r.start.theta);
    if (!at.empty()) {
      const BodyPlacement& p = at[pw.robots.size() + 1];
      bd.position = p.position;
      bd.angle = p.angle;
    }
    bd.userData.pointer = kRobotTagBase + r.id.value;
    b2Body* body = pw.world->CreateBody(&bd);
    b2PolygonShape shapes[3];
    shapes[0] = footprint(t);
    handler_arms(t, shapes + 1);
    for (const b2PolygonShape& s : shapes) {
      b2FixtureDef fd;
      fd.shape = &s;
      fd.density = 1.0f;
      fd.restitution = 0.1f;
      fd.friction = 0.3f;
      body->CreateFixture(&fd);
    }
    // scale the density so the robot has exactly the type's mass
    b2MassData md;
    body->GetMassData(&md);
    const float scale = static_cast<float>(t.mass_kg) / md.mass;
    md.mass *= scale;
    md.I *= scale;
    body->SetMassData(&md);
    pw.robots.push_back(body);
  }
  return pw;
}

}  // namespace midsize::sim::detail
