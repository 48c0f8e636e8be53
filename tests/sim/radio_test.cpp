#include "midsize/sim/radio.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cstring>

#include "match_fixtures.hpp"
#include "midsize/sim/simulation.hpp"

namespace ms = midsize::sim;
using midsize::test::load_or_fail;
using midsize::test::match_yaml;

namespace {

/// Team 0: robots 1-3; team 1: one robot. Radio settings from `radio`.
ms::MatchModel radio_match(const std::string& radio) {
  return load_or_fail(
      match_yaml("[{number: 1, type: agilo}, {number: 2, type: agilo}, {number: 3, type: sparrow}]",
                 "[{number: 1, type: sparrow}]", "radio: {" + radio + "}\n"));
}

struct Tally {
  std::uint64_t sent = 0;
  std::uint64_t received[4] = {0, 0, 0, 0};
};

/// Robot 0 sends one message every 0.1 s for `seconds`; counts what each robot receives.
Tally run_sender(ms::Simulation& s, double seconds) {
  Tally t;
  std::array<std::byte, 100> payload{};
  const int cycles = static_cast<int>(seconds / 0.05);
  for (int k = 0; k < cycles; ++k) {
    ms::Command c;
    if (k % 2 == 0) {
      c.radio_payload = payload;
      if (s.submit(ms::RobotId{0}, c).radio == ms::RadioSendStatus::kQueued) ++t.sent;
    }
    s.advance_cycle();
    for (std::uint8_t r = 0; r < 4; ++r) t.received[r] += s.percept(ms::RobotId{r}).radio.size();
  }
  return t;
}

}  // namespace

class RadioQuality : public ::testing::TestWithParam<double> {};

TEST_P(RadioQuality, DeliveryRateMatchesTheConfiguredQuality) {
  const double q = GetParam();
  const ms::MatchModel m =
      radio_match("quality: " + std::to_string(q) + ", burstiness: 0.5, mean_outage_s: 0.5");
  ms::Simulation s(m);
  const Tally t = run_sender(s, 1200.0);
  ASSERT_EQ(t.sent, 12000u);
  for (int r = 1; r <= 2; ++r) {
    EXPECT_NEAR(static_cast<double>(t.received[r]) / static_cast<double>(t.sent), q, 0.04)
        << "teammate " << r;
  }
  EXPECT_EQ(t.received[0], 0u) << "the sender does not hear itself";
  EXPECT_EQ(t.received[3], 0u) << "the opponent hears nothing";
  const ms::RadioStats& st = s.radio_stats(ms::TeamId{0});
  EXPECT_EQ(st.deliveries, t.received[1] + t.received[2]);
  EXPECT_EQ(st.deliveries + st.lost_in_outage + st.lost_independent, 2 * t.sent);
  if (q > 0.0 && q < 1.0) {
    EXPECT_GT(st.lost_in_outage, 0u);
    EXPECT_GT(st.lost_independent, 0u);
  }
}

INSTANTIATE_TEST_SUITE_P(FromNoneToPerfect, RadioQuality, ::testing::Values(0.0, 0.3, 0.7, 1.0));

TEST(Radio, LatencyIsHonouredAndMessagesAreStamped) {
  const ms::MatchModel m = radio_match("latency_s: 0.12");
  ms::Simulation s(m);
  std::array<std::byte, 5> payload = {std::byte{1}, std::byte{2}, std::byte{3}, std::byte{4},
                                      std::byte{5}};
  ms::Command c;
  c.radio_payload = payload;
  ASSERT_EQ(s.submit(ms::RobotId{0}, c).radio, ms::RadioSendStatus::kQueued);
  const double sent_at = s.state().time_s;
  for (int k = 0; k < 2; ++k) {  // 0.1 s: not yet
    s.advance_cycle();
    EXPECT_TRUE(s.percept(ms::RobotId{1}).radio.empty());
  }
  s.advance_cycle();  // 0.15 s: due since 0.12 s
  const auto& got = s.percept(ms::RobotId{1}).radio;
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].sender.value, 0);
  EXPECT_EQ(got[0].sender_number, 1);
  EXPECT_EQ(got[0].sequence, 0u);
  EXPECT_DOUBLE_EQ(got[0].send_time_s, sent_at);
  EXPECT_NEAR(got[0].delivery_time_s, sent_at + 0.12, 1e-12);
  ASSERT_EQ(got[0].payload.size(), 5u);
  EXPECT_EQ(std::memcmp(got[0].payload.data(), payload.data(), 5), 0);
}

TEST(Radio, OversizedAndTooFrequentMessagesAreRefusedAndCounted) {
  const ms::MatchModel m = radio_match("max_payload_bytes: 200");
  ms::Simulation s(m);
  std::array<std::byte, 201> big{};
  ms::Command c;
  c.v_mps = 0.5;
  c.radio_payload = big;
  ms::CommandResult r = s.submit(ms::RobotId{0}, c);
  EXPECT_TRUE(r.accepted) << "the motion part of the command still counts";
  EXPECT_EQ(r.radio, ms::RadioSendStatus::kTooLarge);
  EXPECT_NE(r.reason.find("max_payload_bytes"), std::string_view::npos);
  c.radio_payload = std::span<const std::byte>(big.data(), 200);
  EXPECT_EQ(s.submit(ms::RobotId{0}, c).radio, ms::RadioSendStatus::kQueued);
  s.advance_cycle();  // 50 ms later: under the 100 ms interval
  r = s.submit(ms::RobotId{0}, c);
  EXPECT_EQ(r.radio, ms::RadioSendStatus::kTooSoon);
  s.advance_cycle();
  EXPECT_EQ(s.submit(ms::RobotId{0}, c).radio, ms::RadioSendStatus::kQueued);
  const ms::RadioStats& st = s.radio_stats(ms::TeamId{0});
  EXPECT_EQ(st.rejected_too_large, 1u);
  EXPECT_EQ(st.rejected_too_soon, 1u);
  EXPECT_EQ(st.messages_sent, 2u);
  EXPECT_EQ(st.bytes_sent, 400u);
}

TEST(Radio, FullInboxDropsTheOldestAndCountsIt) {
  const ms::MatchModel m = radio_match("latency_s: 1.0, inbox_capacity: 3, min_interval_s: 0");
  ms::Simulation s(m);
  std::array<std::byte, 4> payload{};
  ms::Command c;
  c.radio_payload = payload;
  for (int k = 0; k < 5; ++k) {
    s.submit(ms::RobotId{0}, c);
    s.advance_cycle();
  }
  midsize::test::drive_for(s, ms::RobotId{3}, {}, 1.0);
  EXPECT_EQ(s.radio_stats(ms::TeamId{0}).dropped_inbox_full, 4u);  // 2 per teammate
}
