#include "midsize/agents/radio.hpp"

#include <cmath>
#include <cstdlib>

namespace midsize::agents {
namespace {

constexpr std::int64_t kMaxCoordinateMm = 50'000;  // no field is 100 m long
constexpr std::int64_t kMaxSpeedMmps = 20'000;
constexpr std::int64_t kMaxThetaMrad = 3'142 * 2;

bool within(std::int64_t v, std::int64_t limit) { return std::llabs(v) <= limit; }

bool plausible(const v1::SharedBelief& m) {
  const v1::RadioPose& p = m.pose();
  if (!m.has_pose() || !within(p.x_mm(), kMaxCoordinateMm) || !within(p.y_mm(), kMaxCoordinateMm) ||
      !within(p.theta_mrad(), kMaxThetaMrad) || !within(p.vx_mmps(), kMaxSpeedMmps) ||
      !within(p.vy_mmps(), kMaxSpeedMmps) || std::abs(p.rho_permille()) > 1000)
    return false;
  if (m.has_ball()) {
    const v1::RadioBall& b = m.ball();
    if (!within(b.x_mm(), kMaxCoordinateMm) || !within(b.y_mm(), kMaxCoordinateMm) ||
        !within(b.vx_mmps(), kMaxSpeedMmps) || !within(b.vy_mmps(), kMaxSpeedMmps) ||
        std::abs(b.rho_permille()) > 1000)
      return false;
  }
  if (m.opponents_size() > 4) return false;
  // one time per time model, none beyond an hour
  if (m.approach_times_ms_size() > 4) return false;
  for (std::uint32_t t : m.approach_times_ms())
    if (t > 3'600'000) return false;
  for (const v1::RadioOpponent& o : m.opponents())
    if (!within(o.x_mm(), kMaxCoordinateMm) || !within(o.y_mm(), kMaxCoordinateMm)) return false;
  return v1::Intention_IsValid(m.intention());
}

}  // namespace

std::string encode(const v1::SharedBelief& message) { return message.SerializeAsString(); }

std::optional<v1::SharedBelief> RadioInbox::accept(const v1::RadioMessage& message, double now_s) {
  v1::SharedBelief m;
  if (message.payload().size() > 1024 || !m.ParseFromString(message.payload()) ||
      m.sender() != message.sender_number() || !teammates_.contains(m.sender()) || !plausible(m)) {
    ++counters_.garbage;
    return std::nullopt;
  }
  const double stamp_s = m.stamp_ms() / 1000.0;
  // (session, sequence) orders a sender's messages: a restarted sender's new
  // session is newer than anything its predecessor sent
  const std::pair<std::uint32_t, std::uint32_t> order{m.session_ms(), m.sequence()};
  const auto last = last_sequence_.find(m.sender());
  if ((last != last_sequence_.end() && order <= last->second) || now_s - stamp_s > timeout_s_ ||
      stamp_s > now_s + 0.5) {
    ++counters_.stale;
    return std::nullopt;
  }
  last_sequence_[m.sender()] = order;
  ++counters_.accepted;
  return m;
}

}  // namespace midsize::agents
