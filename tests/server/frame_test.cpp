#include "midsize/proto/frame.hpp"

#include <gtest/gtest.h>

namespace mp = midsize::proto;
namespace v1 = midsize::v1;

TEST(Frame, RoundTripsAnEnvelopeFedByteByByte) {
  v1::Envelope e;
  e.mutable_command()->set_v_mps(1.25);
  e.mutable_command()->set_radio_payload(std::string(300, 'x'));  // a two-byte length prefix
  std::string wire;
  mp::append_frame(e, wire);
  mp::append_frame(e, wire);
  mp::FrameDecoder d;
  int frames = 0;
  for (char c : wire) {
    d.feed(&c, 1);
    while (d.next() == mp::FrameDecoder::Status::kFrame) {
      v1::Envelope out;
      ASSERT_TRUE(mp::parse_envelope(d.body(), out));
      EXPECT_DOUBLE_EQ(out.command().v_mps(), 1.25);
      ++frames;
    }
  }
  EXPECT_EQ(frames, 2);
  EXPECT_EQ(d.buffered(), 0u);
}

TEST(Frame, OversizedLengthIsRefusedBeforeTheBody) {
  mp::FrameDecoder d;
  d.feed("\x81\x80\x04", 3);  // 65537
  EXPECT_EQ(d.next(), mp::FrameDecoder::Status::kTooLarge);
  EXPECT_EQ(d.announced_length(), 65537u);
}

TEST(Frame, OverlongVarintIsRefused) {
  mp::FrameDecoder d;
  d.feed("\x80\x80\x80\x80\x80\x01", 6);
  EXPECT_EQ(d.next(), mp::FrameDecoder::Status::kBadPrefix);
}

TEST(Frame, PartialFrameWaitsForMore) {
  mp::FrameDecoder d;
  d.feed("\x05\x01\x02", 3);
  EXPECT_EQ(d.next(), mp::FrameDecoder::Status::kNeedMore);
  d.feed("\x03\x04\x05", 3);
  EXPECT_EQ(d.next(), mp::FrameDecoder::Status::kFrame);
  EXPECT_EQ(d.body().size(), 5u);
}
