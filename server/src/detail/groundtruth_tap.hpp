#pragma once
// The server's ground truth: the camera system watches the physics steps,
// notes the world at each camera cycle's first step, and renders and
// detects those frames after the cycle's percepts are out, so the cameras
// never delay a cycle.

#include <deque>
#include <memory>
#include <optional>
#include <string>

#include "midsize/groundtruth/groundtruth.hpp"
#include "midsize/groundtruth/ssl_vision.hpp"
#include "midsize/sim/simulation.hpp"
#include "midsize/v1/log.pb.h"

namespace midsize::server::detail {

class GroundTruthTap {
 public:
  /// nullptr with `error` when the match's cameras cannot work.
  static std::unique_ptr<GroundTruthTap> create(
      const sim::MatchModel& model, const std::optional<groundtruth::SslVisionTarget>& ssl,
      std::string* error);
  /// What watches the physics steps (add it to the simulation's observers).
  sim::StepObserver& trigger() { return *trigger_; }
  /// Renders and detects the frames noted since the last call; each as the
  /// log's record (frame and the exact state it was taken at).
  std::vector<v1::GroundTruthRecord> process();
  /// The latest frame, for percepts that carry the global state.
  const std::optional<v1::GroundTruthFrame>& latest() const { return latest_; }
  std::uint64_t frames() const { return trigger_->frames(); }
  std::uint64_t ssl_datagrams() const { return ssl_ ? ssl_->datagrams_sent() : 0; }

 private:
  GroundTruthTap() = default;
  struct Pending {
    std::uint64_t frame;
    sim::WorldState state;
  };
  const sim::MatchModel* model_ = nullptr;
  std::unique_ptr<groundtruth::System> system_;
  std::unique_ptr<groundtruth::SslVisionSender> ssl_;
  std::unique_ptr<groundtruth::FrameTrigger> trigger_;
  std::deque<Pending> pending_;
  std::optional<v1::GroundTruthFrame> latest_;
};

}  // namespace midsize::server::detail
