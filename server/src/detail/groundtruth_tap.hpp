#pragma once
// The server's ground truth: the camera system watches the physics steps
// and notes the world at each camera cycle's first step. In sync matches
// the frames are rendered and detected after the cycle's percepts are out
// (so what a percept's global state holds is reproducible); in realtime
// matches a worker thread does it, so the cameras never delay a cycle on
// the clock, and a worker that falls behind drops the oldest waiting frame.

#include <condition_variable>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "midsize/groundtruth/groundtruth.hpp"
#include "midsize/groundtruth/ssl_vision.hpp"
#include "midsize/sim/simulation.hpp"
#include "midsize/v1/log.pb.h"

namespace midsize::server::detail {

class GroundTruthTap {
 public:
  /// nullptr with `error` when the match's cameras cannot work. With
  /// `worker`, frames are rendered on a thread of their own.
  static std::unique_ptr<GroundTruthTap> create(
      const sim::MatchModel& model, const std::optional<groundtruth::SslVisionTarget>& ssl,
      bool worker, std::string* error);
  ~GroundTruthTap();
  /// What watches the physics steps (add it to the simulation's observers).
  sim::StepObserver& trigger() { return *trigger_; }
  /// The frames noted since the last call, rendered and detected (inline),
  /// or those the worker has finished; each as the log's record (the frame
  /// and the exact state it was taken at).
  std::vector<v1::GroundTruthRecord> process();
  /// Waits for the worker to finish what it has, then as process().
  std::vector<v1::GroundTruthRecord> finish();
  /// Frames the worker dropped because it fell behind.
  std::uint64_t dropped() const;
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
  std::deque<Pending> pending_;  // noted by the trigger (the io thread)
  std::optional<v1::GroundTruthFrame> latest_;

  v1::GroundTruthRecord render(const Pending& p);
  void work();
  bool worker_ = false;
  std::thread thread_;
  mutable std::mutex mutex_;
  std::condition_variable wake_, idle_;
  std::deque<Pending> queue_;                // for the worker
  std::vector<v1::GroundTruthRecord> done_;  // from the worker
  bool busy_ = false, stopping_ = false;
  std::uint64_t dropped_ = 0;
  static constexpr std::size_t kMaxQueued = 8;
};

}  // namespace midsize::server::detail
