#include "midsize/match/match_core.hpp"

#include <algorithm>
#include <cmath>

#include "midsize/wire/convert.hpp"

namespace midsize::match {

MatchCore::MatchCore(const sim::MatchModel& model)
    : model_(model), sim_(model), referee_(model) {
  staged_.reserve(2 * model.robots.size());
}

MatchCore::~MatchCore() = default;

std::optional<std::string> MatchCore::enable_cameras(const CameraOptions& options) {
  Result<std::unique_ptr<Cameras>> cameras = Cameras::create(model_, options);
  if (!cameras) return cameras.error().message();
  cameras_ = std::move(*cameras);
  return std::nullopt;
}

void MatchCore::start() { referee_.start(sim_); }

bool MatchCore::inside_barrier(double x_m, double y_m) const {
  return std::abs(x_m) < model_.field.half_length() + model_.field.boundary_m - 0.2 &&
         std::abs(y_m) < model_.field.half_width() + model_.field.boundary_m - 0.2;
}

void MatchCore::log_input(const v1::InputRecord& input) {
  if (input_log_) input_log_(sim_.state(), input);
}

std::optional<std::string> MatchCore::apply(const v1::InputRecord& input) {
  if (input.input_case() != v1::InputRecord::kCommand &&
      input.input_case() != v1::InputRecord::kStopped) {
    operator_input_ = input;
    operator_input_.set_effective_cycle(sim_.state().cycle);
    return apply_operator();
  }
  const std::optional<sim::RobotId> robot = wire::find_robot(model_, input.team(), input.number());
  if (!robot) {
    return "no robot " + std::to_string(input.number()) + " in team " +
           std::to_string(input.team());
  }
  staged_.push_back({*robot, input});
  staged_.back().input.set_effective_cycle(sim_.state().cycle);
  return std::nullopt;
}

void MatchCore::apply_command(sim::RobotId robot, const v1::Command& command) {
  Staged& s = staged_.emplace_back(Staged{robot, {}});
  wire::to_input(model_, robot, s.input);
  *s.input.mutable_command() = command;
  s.input.set_effective_cycle(sim_.state().cycle);
}

void MatchCore::apply_command(sim::RobotId robot, const sim::Command& command) {
  command_scratch_.Clear();
  wire::to_wire(command, command_scratch_);
  apply_command(robot, command_scratch_);
}

void MatchCore::apply_stop(sim::RobotId robot) {
  scratch_.Clear();
  wire::to_input(model_, robot, scratch_);
  scratch_.set_stopped(true);
  apply(scratch_);
}

std::optional<std::string> MatchCore::apply_operator() {
  v1::InputRecord& in = operator_input_;
  auto finite = [](double v) { return std::isfinite(v); };
  switch (in.input_case()) {
    case v1::InputRecord::kPlaceBall: {
      const v1::BallState& b = in.place_ball();
      const double x = b.position().x(), y = b.position().y();
      if (!finite(x) || !finite(y) || !finite(b.velocity().x()) || !finite(b.velocity().y()) ||
          !inside_barrier(x, y)) {
        return "place_ball: position must be finite and inside the barrier";
      }
      log_input(in);
      sim_.place_ball({x, y}, {b.velocity().x(), b.velocity().y()});
      return std::nullopt;
    }
    case v1::InputRecord::kPlaceRobot: {
      const std::optional<sim::RobotId> robot = wire::find_robot(model_, in.team(), in.number());
      if (!robot) return "place_robot: no such team and player";
      const v1::Pose2& p = in.place_robot();
      if (!finite(p.x()) || !finite(p.y()) || !finite(p.theta()) || !inside_barrier(p.x(), p.y())) {
        return "place_robot: pose must be finite and inside the barrier";
      }
      const double theta = sim::normalize_angle(p.theta());
      in.mutable_place_robot()->set_theta(theta);  // logged as applied
      log_input(in);
      sim_.place_robot(*robot, {p.x(), p.y(), theta});
      return std::nullopt;
    }
    case v1::InputRecord::kReferee: {
      const std::optional<referee::Command> command = wire::from_wire(in.referee().command());
      if (!command) {
        return "unknown referee command " + std::to_string(static_cast<int>(in.referee().command()));
      }
      const int team =
          in.referee().for_both_teams() ? referee::kBothTeams : static_cast<int>(in.referee().team());
      if (team != referee::kBothTeams && team != 0 && team != 1) return "team must be 0 or 1";
      if (auto refusal = referee_.manual(sim_, *command, team)) return refusal;
      log_input(in);  // after the referee took it: a refused command changed nothing
      return std::nullopt;
    }
    case v1::InputRecord::kSpeed:
      if (!finite(in.speed()) || in.speed() < 0.1 || in.speed() > 100.0) {
        return "speed must be within 0.1 .. 100";
      }
      log_input(in);  // the pacing's business: the world does not change
      return std::nullopt;
    default:
      return "an input with nothing in it";
  }
}

void MatchCore::advance_cycle() {
  // robot inputs in robot-id order; one robot's in the order it sent them
  std::stable_sort(staged_.begin(), staged_.end(), [](const Staged& a, const Staged& b) {
    return a.robot.value < b.robot.value;
  });
  for (const Staged& s : staged_) {
    log_input(s.input);
    const sim::CommandResult r =
        s.input.has_command() ? sim_.submit(s.robot, wire::from_wire(s.input.command()))
                              : sim_.submit(s.robot, sim::Command{});
    if (command_results_ && s.input.has_command()) command_results_(s.robot, r);
  }
  staged_.clear();
  const int steps = model_.rates.steps_per_cycle();
  for (int k = 0; k < steps; ++k) {
    sim_.step();
    referee_.after_step(sim_);
    if (cameras_) cameras_->after_step(sim_.state());
  }
  sim_.close_cycle();
}

}  // namespace midsize::match
