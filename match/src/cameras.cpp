#include "midsize/match/cameras.hpp"

#include <chrono>

#include "midsize/groundtruth/groundtruth.hpp"
#include "midsize/groundtruth/ssl_vision.hpp"
#include "midsize/wire/convert.hpp"

namespace midsize::match {

Result<std::unique_ptr<Cameras>> Cameras::create(const sim::MatchModel& model,
                                                 const CameraOptions& options) {
  std::unique_ptr<Cameras> c(new Cameras());
  c->model_ = &model;
  c->options_ = options;
  Result<std::unique_ptr<groundtruth::System>> system = groundtruth::System::create(model);
  if (!system) return system.error();
  c->system_ = std::move(*system);
  if (options.ssl_vision) {
    Result<std::unique_ptr<groundtruth::SslVisionSender>> ssl =
        groundtruth::SslVisionSender::open(*options.ssl_vision);
    if (!ssl) return ssl.error();
    c->ssl_ = std::move(*ssl);
  }
  Cameras* self = c.get();
  c->trigger_ = std::make_unique<groundtruth::FrameTrigger>(
      *c->system_, [self](const sim::WorldState& w, std::uint64_t frame) {
        const double now_unix_s = std::chrono::duration<double>(
                                      std::chrono::system_clock::now().time_since_epoch())
                                      .count();
        // rendered later, off the cycle's critical path
        self->pending_.push_back({frame, w, now_unix_s});
      });
  if (options.worker) c->thread_ = std::thread([self] { self->work(); });
  return c;
}

Cameras::~Cameras() {
  if (!thread_.joinable()) return;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  thread_.join();
}

void Cameras::after_step(const sim::WorldState& w) { trigger_->after_step(w); }

std::uint64_t Cameras::frames() const { return trigger_->frames(); }

std::uint64_t Cameras::ssl_datagrams() const { return ssl_ ? ssl_->datagrams_sent() : 0; }

v1::GroundTruthRecord Cameras::render(const Pending& p) {
  const groundtruth::Frame f = system_->capture(p.state, p.frame);
  if (ssl_) ssl_->send(f, *model_, system_->cameras(), p.captured_unix_s);
  if (options_.on_frame && !options_.worker) options_.on_frame(f, p.state);
  v1::GroundTruthRecord rec;
  wire::to_record(*model_, f, p.state, rec);
  return rec;
}

void Cameras::work() {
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

std::uint64_t Cameras::dropped() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return dropped_;
}

std::vector<v1::GroundTruthRecord> Cameras::process() {
  std::vector<v1::GroundTruthRecord> out;
  if (!options_.worker) {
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

std::vector<v1::GroundTruthRecord> Cameras::finish() {
  std::vector<v1::GroundTruthRecord> out = process();
  if (!options_.worker) return out;
  std::unique_lock<std::mutex> lock(mutex_);
  idle_.wait(lock, [&] { return queue_.empty() && !busy_; });
  for (v1::GroundTruthRecord& r : done_) out.push_back(std::move(r));
  done_.clear();
  if (!out.empty()) latest_ = out.back().frame();
  return out;
}

}  // namespace midsize::match
