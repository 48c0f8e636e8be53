#pragma once
// Builds the Box2D world of a match: barrier, goals, ball and robots. Shared
// by the simulation and by the bare-physics replay so both step the very
// same world.

#include <box2d/box2d.h>

#include <memory>
#include <span>
#include <vector>

#include "midsize/sim/match_model.hpp"

namespace midsize::sim::detail {

/// Body user data: what a body is, for the contact listener.
enum BodyTag : std::uintptr_t { kStaticTag = 0, kBallTag = 1, kRobotTagBase = 2 };

struct PhysicsWorld {
  std::unique_ptr<b2World> world;
  b2Body* ball = nullptr;
  std::vector<b2Body*> robots;  // RobotId order
};

/// Where a dynamic body is created: Box2D's own floats.
struct BodyPlacement {
  b2Vec2 position;
  float angle = 0;
};

/// Ball on the centre spot at rest, robots at their start poses; or, given
/// `at` (the ball first, then the robots in RobotId order), every dynamic body
/// created where it says — a restore builds its world in place, so no body is
/// moved (and its broad-phase proxy re-inserted) after it is made.
PhysicsWorld build_physics_world(const MatchModel& model, std::span<const BodyPlacement> at = {});

/// Restoring a body to a pose: Box2D works in float; the sim keeps doubles.
inline b2Vec2 to_b2(double x, double y) { return {static_cast<float>(x), static_cast<float>(y)}; }

/// Standard gravity, m/s^2, for rolling resistance.
inline constexpr double kGravity = 9.81;

}  // namespace midsize::sim::detail
