#include "detail/pacing.hpp"

#include <boost/asio/post.hpp>
#include <cmath>

namespace midsize::server::detail {

Pacing::Pacing(boost::asio::io_context& io, sim::MatchMode mode, double control_cycle_s,
               std::optional<double> cycle_timeout_s, double speed, Hooks hooks)
    : io_(io),
      mode_(mode),
      control_cycle_s_(control_cycle_s),
      cycle_timeout_s_(cycle_timeout_s),
      speed_(speed),
      hooks_(std::move(hooks)),
      cycle_timer_(io),
      timeout_timer_(io) {}

void Pacing::start() {
  if (mode_ == sim::MatchMode::kRealtime) {
    t0_ = Clock::now();
    k0_ = hooks_.cycle();
    schedule_realtime();
  } else {
    arm_cycle_timeout();
    maybe_advance();
  }
}

void Pacing::stop() {
  cycle_timer_.cancel();
  timeout_timer_.cancel();
}

// --- sync ---------------------------------------------------------------------

void Pacing::on_answer() {
  if (mode_ != sim::MatchMode::kSync || !hooks_.running() || !hooks_.all_answered()) return;
  hooks_.advance(/*send=*/true);
  after_sync_advance();
}

void Pacing::maybe_advance() {
  if (mode_ != sim::MatchMode::kSync || advance_posted_ || !hooks_.running() ||
      !hooks_.all_answered()) {
    return;
  }
  advance_posted_ = true;
  boost::asio::post(io_, [this, keep = owner_.lock()] {
    advance_posted_ = false;
    // a command may have advanced the cycle meanwhile
    if (!hooks_.running() || !hooks_.all_answered()) return;
    hooks_.advance(/*send=*/true);
    after_sync_advance();
  });
}

void Pacing::after_sync_advance() {
  if (!hooks_.running()) return;
  arm_cycle_timeout();
  maybe_advance();
}

void Pacing::arm_cycle_timeout() {
  if (!cycle_timeout_s_ || mode_ != sim::MatchMode::kSync) return;
  timeout_timer_.expires_after(std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(*cycle_timeout_s_)));
  const std::uint64_t cycle = hooks_.cycle();
  timeout_timer_.async_wait([this, keep = owner_.lock(), cycle](boost::system::error_code ec) {
    if (ec || !hooks_.running() || hooks_.cycle() != cycle) return;
    hooks_.timed_out();
    hooks_.advance(/*send=*/true);
    after_sync_advance();
  });
}

// --- realtime -------------------------------------------------------------------

// Cycle k's percepts are due at t0 + k * cycle / speed. The world is
// advanced realtime_lead() before that, with the commands that arrived by
// then (later ones apply from the next cycle), and the percepts are written
// at the due time, so the cost of stepping does not show as jitter. The lead
// also absorbs a late timer wake-up (seen up to about 3 ms on a loaded 2-core
// machine); it is at most a tenth of the cycle, so a fast speed factor keeps
// most of the cycle for the clients.
Pacing::Clock::duration Pacing::realtime_lead() const {
  const auto tenth = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(0.1 * control_cycle_s_ / speed_));
  return std::min<Clock::duration>(std::chrono::milliseconds(3), tenth);
}

Pacing::Clock::time_point Pacing::realtime_due() const {
  const double period_s = control_cycle_s_ / speed_;
  const auto k = static_cast<double>(hooks_.cycle() - k0_ + 1);
  return t0_ +
         std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(k * period_s));
}

void Pacing::schedule_realtime() {
  const Clock::time_point due = realtime_due();
  cycle_timer_.expires_at(due - realtime_lead());
  cycle_timer_.async_wait([this, keep = owner_.lock(), due](boost::system::error_code ec) {
    if (ec || !hooks_.running()) return;
    hooks_.advance(/*send=*/false);
    if (!hooks_.running()) return;
    // the last stretch is waited out on the CPU: timer wake-ups are coarser than the goal
    while (Clock::now() < due) {
    }
    hooks_.send_outputs();
    hooks_.lateness(
        std::abs(std::chrono::duration<double, std::milli>(Clock::now() - due).count()));
    schedule_realtime();
  });
}

}  // namespace midsize::server::detail
