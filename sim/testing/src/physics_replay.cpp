#include "midsize/sim/testing/physics_replay.hpp"

#include "detail/physics_world.hpp"

namespace midsize::sim {

struct PhysicsReplay::Impl {
  const MatchModel& model;
  detail::PhysicsWorld physics;
};

PhysicsReplay::PhysicsReplay(const MatchModel& model, const WorldState& start)
    : impl_(std::make_unique<Impl>(Impl{model, detail::build_physics_world(model)})) {
  detail::PhysicsWorld& p = impl_->physics;
  for (std::size_t i = 0; i < p.robots.size(); ++i) {
    const Pose2& now = start.robots[i].pose;
    const b2Body* body = p.robots[i];
    if (!(body->GetPosition() != detail::to_b2(now.x, now.y)) &&
        normalize_angle(body->GetAngle()) == now.theta) {
      continue;  // never placed
    }
    p.robots[i]->SetTransform(detail::to_b2(now.x, now.y), static_cast<float>(now.theta));
    p.robots[i]->SetLinearVelocity({0.0f, 0.0f});
    p.robots[i]->SetAngularVelocity(0.0f);
    p.robots[i]->SetAwake(true);
  }
  if (p.ball->GetPosition() != detail::to_b2(start.ball.position.x, start.ball.position.y)) {
    p.ball->SetTransform(detail::to_b2(start.ball.position.x, start.ball.position.y), 0.0f);
    p.ball->SetAwake(true);
  }
}

PhysicsReplay::~PhysicsReplay() = default;

void PhysicsReplay::step(const BodyInput* inputs, std::size_t count) {
  detail::PhysicsWorld& p = impl_->physics;
  p.ball->SetLinearVelocity({inputs[0].vx, inputs[0].vy});
  p.ball->SetAngularVelocity(inputs[0].omega);
  for (std::size_t i = 0; i + 1 < count && i < p.robots.size(); ++i) {
    p.robots[i]->SetLinearVelocity({inputs[i + 1].vx, inputs[i + 1].vy});
    p.robots[i]->SetAngularVelocity(inputs[i + 1].omega);
  }
  p.world->Step(static_cast<float>(impl_->model.rates.physics_step_s),
                impl_->model.rates.velocity_iterations, impl_->model.rates.position_iterations);
}

bool PhysicsReplay::matches(const WorldState& state) const {
  const detail::PhysicsWorld& p = impl_->physics;
  const b2Vec2 b = p.ball->GetPosition();
  if (b.x != static_cast<float>(state.ball.position.x) ||
      b.y != static_cast<float>(state.ball.position.y)) {
    return false;
  }
  for (std::size_t i = 0; i < p.robots.size(); ++i) {
    const b2Vec2 r = p.robots[i]->GetPosition();
    if (r.x != static_cast<float>(state.robots[i].pose.x) ||
        r.y != static_cast<float>(state.robots[i].pose.y)) {
      return false;
    }
  }
  return true;
}

}  // namespace midsize::sim
