#include "detail/groundtruth_tap.hpp"

#include "midsize/server/wire.hpp"

namespace midsize::server::detail {

std::unique_ptr<GroundTruthTap> GroundTruthTap::create(
    const sim::MatchModel& model, const std::optional<groundtruth::SslVisionTarget>& ssl,
    bool worker, std::string* error) {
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
  t->worker_ = worker;
  if (worker) t->thread_ = std::thread([self] { self->work(); });
  return t;
}

GroundTruthTap::~GroundTruthTap() {
  if (!thread_.joinable()) return;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  thread_.join();
}

v1::GroundTruthRecord GroundTruthTap::render(const Pending& p) {
  const groundtruth::Frame f = system_->capture(p.state, p.frame);
  if (ssl_) ssl_->send(f, *model_, system_->cameras());
  v1::GroundTruthRecord rec;
  wire::to_record(*model_, f, p.state, rec);
  return rec;
}

void GroundTruthTap::work() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    wake_.wait(lock, [&] { return stopping_ || !queue_.empty(); });
    if (queue_.empty()) return;  // stopping, nothing left
    const Pending p = std::move(queue_.front());
    queue_.pop_front();
    busy_ = true;
    lock.unlock();
    v1::GroundTruthRecord rec = render(p);
    lock.lock();
    busy_ = false;
    done_.push_back(std::move(rec));
    idle_.notify_all();
  }
}

std::uint64_t GroundTruthTap::dropped() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return dropped_;
}

std::vector<v1::GroundTruthRecord> GroundTruthTap::process() {
  std::vector<v1::GroundTruthRecord> out;
  if (!worker_) {
    while (!pending_.empty()) {
      out.push_back(render(pending_.front()));
      pending_.pop_front();
    }
  } else {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      for (Pending& p : pending_) {
        if (queue_.size() >= kMaxQueued) {  // bounded: the oldest waiting frame goes
          queue_.pop_front();
          ++dropped_;
        }
        queue_.push_back(std::move(p));
      }
      out.swap(done_);
    }
    if (!pending_.empty()) wake_.notify_one();
    pending_.clear();
  }
  if (!out.empty()) latest_ = out.back().frame();
  return out;
}

std::vector<v1::GroundTruthRecord> GroundTruthTap::finish() {
  std::vector<v1::GroundTruthRecord> out = process();
  if (!worker_) return out;
  std::unique_lock<std::mutex> lock(mutex_);
  idle_.wait(lock, [&] { return queue_.empty() && !busy_; });
  for (v1::GroundTruthRecord& r : done_) out.push_back(std::move(r));
  done_.clear();
  if (!out.empty()) latest_ = out.back().frame();
  return out;
}

}  // namespace midsize::server::detail
