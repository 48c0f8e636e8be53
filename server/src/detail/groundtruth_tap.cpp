#include "detail/groundtruth_tap.hpp"

#include "midsize/server/wire.hpp"

namespace midsize::server::detail {

std::unique_ptr<GroundTruthTap> GroundTruthTap::create(
    const sim::MatchModel& model, const std::optional<groundtruth::SslVisionTarget>& ssl,
    std::string* error) {
  std::unique_ptr<GroundTruthTap> t(new GroundTruthTap());
  t->model_ = &model;
  t->system_ = groundtruth::System::create(model, error);
  if (!t->system_) return nullptr;
  if (ssl) {
    t->ssl_ = groundtruth::SslVisionSender::open(*ssl, error);
    if (!t->ssl_) return nullptr;
  }
  return t;
}

void GroundTruthTap::after_step(sim::Simulation& sim) {
  // the first step at or after the capture time takes the frame
  if (sim.state().time_s + 1e-9 < system_->capture_time(next_frame_)) return;
  pending_.push_back({next_frame_, sim.state()});
  ++next_frame_;
}

std::vector<v1::GroundTruthRecord> GroundTruthTap::process() {
  std::vector<v1::GroundTruthRecord> out;
  while (!pending_.empty()) {
    const Pending& p = pending_.front();
    const groundtruth::Frame f = system_->capture(p.state, p.frame);
    if (ssl_) ssl_->send(f, *model_, system_->cameras());
    v1::GroundTruthRecord rec;
    wire::to_wire(f, p.state, *rec.mutable_frame());
    wire::to_wire(p.state.ball, *rec.mutable_true_ball());
    for (std::size_t i = 0; i < p.state.robots.size(); ++i) {
      v1::RobotStateMsg* r = rec.add_true_robots();
      r->set_team(model_->robots[i].team.value);
      r->set_number(static_cast<std::uint32_t>(model_->robots[i].number));
      r->mutable_pose()->set_x(p.state.robots[i].pose.x);
      r->mutable_pose()->set_y(p.state.robots[i].pose.y);
      r->mutable_pose()->set_theta(p.state.robots[i].pose.theta);
      r->mutable_velocity()->set_x(p.state.robots[i].velocity.x);
      r->mutable_velocity()->set_y(p.state.robots[i].velocity.y);
      r->set_omega_radps(p.state.robots[i].omega_radps);
    }
    latest_ = rec.frame();
    out.push_back(std::move(rec));
    pending_.pop_front();
  }
  return out;
}

}  // namespace midsize::server::detail
