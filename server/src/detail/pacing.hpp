#pragma once
// When the server's next cycle runs; the server says what a cycle is.
//   sync:     as soon as every active robot has answered the current cycle,
//             or when the optional wall-clock cycle time-out fires;
//   realtime: on the clock, cycle k's percepts due at t0 + k · cycle / speed.
// Everything runs on the io_context's thread.

// Asio 1.74's headers use std::exchange without including <utility>.
#include <utility>

#include <boost/asio/io_context.hpp>
#include <boost/asio/steady_timer.hpp>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>

#include "midsize/sim/match_model.hpp"

namespace midsize::server::detail {

class Pacing {
 public:
  using Clock = std::chrono::steady_clock;

  /// What a cycle is, from the server.
  struct Hooks {
    std::function<bool()> running;              // cycles run now (not pre-game, paused, ended)
    std::function<std::uint64_t()> cycle;       // the world's current cycle
    std::function<bool()> all_answered;         // sync: every active robot answered the cycle
    std::function<void(bool send)> advance;     // one cycle; `send`: its percepts go out at once
    std::function<void()> send_outputs;         // realtime: the percepts, at the due time
    std::function<void()> timed_out;            // sync: the cycle's time-out fired
    std::function<void(double ms)> lateness;    // realtime: how late the percepts went out
  };

  Pacing(boost::asio::io_context& io, sim::MatchMode mode, double control_cycle_s,
         std::optional<double> cycle_timeout_s, double speed, Hooks hooks);

  /// Handlers keep `owner` (the server) alive while they wait, as Asio handlers must.
  void bind_owner(std::weak_ptr<void> owner) { owner_ = std::move(owner); }
  /// (Re)starts the loop from now: at the start, after a resume or a speed change.
  void start();
  /// Cancels what waits (a pause, the end).
  void stop();
  void set_speed(double speed) { speed_ = speed; }
  double speed() const { return speed_; }

  /// Sync: the last answer of a cycle starts the next one at once (the hot
  /// path of a sync match); call it after each answer.
  void on_answer();
  /// Sync: advances, posted, once every active robot has answered (after a
  /// robot was released or a cycle was forced), so a handler never recurses.
  void maybe_advance();

 private:
  /// After a sync cycle advanced: the next one's time-out, and maybe at once the next one.
  void after_sync_advance();
  void arm_cycle_timeout();
  void schedule_realtime();
  Clock::duration realtime_lead() const;
  Clock::time_point realtime_due() const;

  boost::asio::io_context& io_;
  sim::MatchMode mode_;
  double control_cycle_s_;
  std::optional<double> cycle_timeout_s_;
  double speed_;
  Hooks hooks_;
  std::weak_ptr<void> owner_;
  boost::asio::steady_timer cycle_timer_, timeout_timer_;
  bool advance_posted_ = false;
  Clock::time_point t0_;  // realtime: when cycle k0_ began
  std::uint64_t k0_ = 0;
};

}  // namespace midsize::server::detail
