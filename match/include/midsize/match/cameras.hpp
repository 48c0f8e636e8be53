#pragma once
/// The match's ground-truth cameras (docs/groundtruth.md), as a MatchCore
/// runs them: the core notes the world at each camera cycle's first physics
/// step; process() renders and detects what was noted, inline (sync matches
/// and re-simulations: after the cycle's percepts are out, so what a
/// percept's global state holds is reproducible) or on a worker thread
/// (realtime: the cameras never delay a cycle on the clock; a worker that
/// falls behind drops the oldest waiting frame).

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "midsize/groundtruth/frame.hpp"
#include "midsize/sim/match_model.hpp"
#include "midsize/sim/result.hpp"
#include "midsize/sim/world_state.hpp"
#include "midsize/v1/log.pb.h"

namespace midsize::groundtruth {
class System;
class FrameTrigger;
class SslVisionSender;
}  // namespace midsize::groundtruth

namespace midsize::match {

struct CameraOptions {
  /// Where the frames also go as SSL-Vision datagrams; unset: nowhere.
  std::optional<groundtruth::SslVisionTarget> ssl_vision;
  /// Render on a thread of its own (realtime matches).
  bool worker = false;
  /// Called with every frame as it is detected, with the state it was taken
  /// at (inline only: the re-simulation's accuracy report).
  std::function<void(const groundtruth::Frame&, const sim::WorldState&)> on_frame;
};

class Cameras {
 public:
  /// The match's cameras; or why they cannot work.
  static Result<std::unique_ptr<Cameras>> create(const sim::MatchModel& model,
                                                 const CameraOptions& options);
  ~Cameras();
  Cameras(const Cameras&) = delete;
  Cameras& operator=(const Cameras&) = delete;

  /// After a physics step: notes the world when a frame is due (MatchCore calls it).
  void after_step(const sim::WorldState& w);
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
  /// Frames noted so far.
  std::uint64_t frames() const;
  std::uint64_t ssl_datagrams() const;
  const groundtruth::System& system() const { return *system_; }

 private:
  Cameras() = default;
  struct Pending {
    std::uint64_t frame;
    sim::WorldState state;
    double captured_unix_s;  // wall clock at the step, for SSL-Vision's t_capture
  };
  v1::GroundTruthRecord render(const Pending& p);
  void work();

  const sim::MatchModel* model_ = nullptr;
  std::unique_ptr<groundtruth::System> system_;
  std::unique_ptr<groundtruth::SslVisionSender> ssl_;
  CameraOptions options_;
  std::unique_ptr<groundtruth::FrameTrigger> trigger_;  // says when a frame is due
  std::deque<Pending> pending_;  // noted at the physics steps (the match's thread)
  std::optional<v1::GroundTruthFrame> latest_;

  std::thread thread_;
  mutable std::mutex mutex_;
  std::condition_variable wake_, idle_;
  std::deque<Pending> queue_;                // for the worker
  std::vector<v1::GroundTruthRecord> done_;  // from the worker
  bool busy_ = false, stopping_ = false;
  std::uint64_t dropped_ = 0;
  static constexpr std::size_t kMaxQueued = 8;
};

}  // namespace midsize::match
