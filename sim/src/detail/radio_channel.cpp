#include "detail/radio_channel.hpp"

#include <algorithm>
#include <cstring>

namespace midsize::sim::detail {

RadioChannel::RadioChannel(const RadioDef& def, std::vector<RobotId> members, Rng rng)
    : def_(def), members_(std::move(members)), rng_(rng) {
  for (RobotId m : members_) {
    Inbox in;
    in.owner = m;
    in.pending.reserve(static_cast<std::size_t>(def_.inbox_capacity));
    inboxes_.push_back(std::move(in));
  }
  next_sequence_.assign(members_.size(), 0);
  slots_.resize(std::max<std::size_t>(1, members_.size()) *
                (static_cast<std::size_t>(def_.inbox_capacity) + 2));
  stride_ = static_cast<std::size_t>(std::max(1, def_.max_payload_bytes));
  payload_ = std::make_unique_for_overwrite<std::byte[]>(slots_.size() * stride_);
  const double loss = 1.0 - def_.quality;
  const double outage_share = def_.burstiness * loss;
  const double up_share = 1.0 - outage_share;
  always_up_ = outage_share <= 0.0;
  always_down_ = up_share <= 0.0;
  drop_p_ = up_share > 0.0 ? std::clamp(1.0 - def_.quality / up_share, 0.0, 1.0) : 1.0;
  if (!always_up_ && !always_down_) {
    up_mean_s_ = def_.mean_outage_s * up_share / outage_share;
    // start in the stationary regime: up with probability up_share
    up_ = rng_.uniform() < up_share;
    next_toggle_s_ = rng_.exponential(up_ ? up_mean_s_ : def_.mean_outage_s);
  }
  up_ = always_down_ ? false : (always_up_ ? true : up_);
}

RadioChannel::RadioChannel(const RadioChannel& other) { *this = other; }

RadioChannel& RadioChannel::operator=(const RadioChannel& other) {
  if (this == &other) return *this;
  std::vector<const std::vector<RadioMessage>*> none;
  assign_live(other, none);
  // a whole copy: every slot, read again or not
  slots_ = other.slots_;
  std::memcpy(payload_.get(), other.payload_.get(), slots_.size() * stride_);
  return *this;
}

void RadioChannel::copy_bytes_from(const RadioChannel& other, std::size_t slot) {
  slots_[slot] = other.slots_[slot];
  std::memcpy(bytes_of(slot), other.bytes_of(slot), other.slots_[slot].size);
}

void RadioChannel::assign_live(const RadioChannel& other,
                               std::span<const std::vector<RadioMessage>* const> delivered) {
  def_ = other.def_;
  members_ = other.members_;
  inboxes_ = other.inboxes_;
  // only the slots still to be read: a slot is read through an undelivered
  // ticket or a delivered message's span, and a send overwrites all of it
  if (slots_.size() != other.slots_.size()) slots_.assign(other.slots_.size(), Slot{});
  next_ticket_ = other.next_ticket_;
  next_sequence_ = other.next_sequence_;
  rng_ = other.rng_;
  up_mean_s_ = other.up_mean_s_;
  drop_p_ = other.drop_p_;
  always_up_ = other.always_up_;
  always_down_ = other.always_down_;
  up_ = other.up_;
  next_toggle_s_ = other.next_toggle_s_;
  stats_ = other.stats_;
  if (!payload_ || stride_ != other.stride_) payload_ = std::make_unique_for_overwrite<std::byte[]>(slots_.size() * other.stride_);
  stride_ = other.stride_;
  for (const Inbox& in : other.inboxes_)
    for (const Pending& p : in.pending) {
      const std::size_t k = p.ticket % slots_.size();
      if (slots_[k].ticket == p.ticket) copy_bytes_from(other, k);
    }
  for (const std::vector<RadioMessage>* list : delivered)
    for (const RadioMessage& m : *list) {
      if (m.payload.empty()) continue;
      copy_bytes_from(other, static_cast<std::size_t>(m.payload.data() - other.payload_.get()) / stride_);
    }
}

RadioChannel RadioChannel::live_copy(const RadioChannel& other,
                                     std::span<const std::vector<RadioMessage>* const> delivered) {
  RadioChannel copy;
  copy.assign_live(other, delivered);
  return copy;
}

void RadioChannel::advance_link(double t) {
  if (always_up_ || always_down_) return;
  while (next_toggle_s_ <= t) {
    up_ = !up_;
    next_toggle_s_ += rng_.exponential(up_ ? up_mean_s_ : def_.mean_outage_s);
  }
}

bool RadioChannel::link_up(double t) {
  advance_link(t);
  return up_;
}

void RadioChannel::send(RobotId sender, int sender_number, std::span<const std::byte> payload,
                        double t) {
  const auto member = std::find(members_.begin(), members_.end(), sender) - members_.begin();
  ++stats_.messages_sent;
  stats_.bytes_sent += payload.size();
  const bool up = link_up(t);
  const std::uint64_t ticket = next_ticket_++;
  Slot& slot = slots_[ticket % slots_.size()];
  slot.ticket = ticket;
  slot.header.sender = sender;
  slot.header.sender_number = sender_number;
  slot.header.sequence = next_sequence_[static_cast<std::size_t>(member)]++;
  slot.header.send_time_s = t;
  slot.size = static_cast<std::uint16_t>(payload.size());
  std::memcpy(bytes_of(ticket % slots_.size()), payload.data(), payload.size());
  for (Inbox& in : inboxes_) {  // member order = RobotId order
    if (in.owner == sender) continue;
    // draw for every receiver whatever the link does, so link state and
    // drops stay independent streams of the same draws
    const bool dropped = rng_.uniform() < drop_p_;
    const double jitter =
        def_.latency_jitter_s > 0.0 ? rng_.uniform() * def_.latency_jitter_s : 0.0;
    if (!up) {
      ++stats_.lost_in_outage;
      continue;
    }
    if (dropped) {
      ++stats_.lost_independent;
      continue;
    }
    const Pending p{t + def_.latency_s + jitter, ticket};
    if (in.pending.size() == in.pending.capacity()) {
      in.pending.erase(in.pending.begin());  // the oldest goes: bounded memory
      ++stats_.dropped_inbox_full;
    }
    // keep delivery-time order (ties: send order) under jitter
    auto pos =
        std::upper_bound(in.pending.begin(), in.pending.end(), p.delivery_time_s,
                         [](double when, const Pending& q) { return when < q.delivery_time_s; });
    in.pending.insert(pos, p);
  }
}

void RadioChannel::deliver(RobotId receiver, double t, std::vector<RadioMessage>& out) {
  out.clear();
  for (Inbox& in : inboxes_) {
    if (in.owner != receiver) continue;
    std::size_t due = 0;
    while (due < in.pending.size() && in.pending[due].delivery_time_s <= t + 1e-12) ++due;
    for (std::size_t k = 0; k < due; ++k) {
      const Pending& p = in.pending[k];
      const Slot& slot = slots_[p.ticket % slots_.size()];
      if (slot.ticket != p.ticket) {  // waited so long its slot was reused
        ++stats_.dropped_inbox_full;
        continue;
      }
      RadioMessage m = slot.header;
      m.delivery_time_s = p.delivery_time_s;
      m.payload = std::span<const std::byte>(bytes_of(p.ticket % slots_.size()), slot.size);
      out.push_back(m);
      ++stats_.deliveries;
      stats_.bytes_delivered += slot.size;
    }
    in.pending.erase(in.pending.begin(), in.pending.begin() + static_cast<long>(due));
    return;
  }
}

}  // namespace midsize::sim::detail
