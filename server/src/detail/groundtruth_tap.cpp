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
  GroundTruthTap* self = t.get();
  t->trigger_ = std::make_unique<groundtruth::FrameTrigger>(
      *t->system_, [self](const sim::WorldState& w, std::uint64_t frame) {
        self->pending_.push_back({frame, w});  // rendered later, off the cycle's critical path
      });
  return t;
}

std::vector<v1::GroundTruthRecord> GroundTruthTap::process() {
  std::vector<v1::GroundTruthRecord> out;
  while (!pending_.empty()) {
    const Pending& p = pending_.front();
    const groundtruth::Frame f = system_->capture(p.state, p.frame);
    if (ssl_) ssl_->send(f, *model_, system_->cameras());
    v1::GroundTruthRecord rec;
    wire::to_record(*model_, f, p.state, rec);
    latest_ = rec.frame();
    out.push_back(std::move(rec));
    pending_.pop_front();
  }
  return out;
}

}  // namespace midsize::server::detail
