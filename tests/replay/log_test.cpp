#include "midsize/wire/log.hpp"

#include <gtest/gtest.h>

#include <unistd.h>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "match_fixtures.hpp"
#include "midsize/replay/analysis.hpp"
#include "midsize/sim/model_codec.hpp"
#include "midsize/sim/testing/scripts.hpp"
#include "midsize/sim/simulation.hpp"
#include "result_fixtures.hpp"

namespace mr = midsize::replay;
namespace ms = midsize::sim;
namespace v1 = midsize::v1;

namespace {

std::string temp_path(const std::string& name) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("midsize_log_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// One record of every kind, in a fixed order.
std::vector<v1::LogRecord> every_kind() {
  std::vector<v1::LogRecord> out(7);
  for (std::size_t k = 0; k < out.size(); ++k) {
    out[k].set_sim_time_s(0.05 * static_cast<double>(k));
    out[k].set_cycle(k);
  }
  out[0].mutable_world()->mutable_frame()->mutable_ball()->mutable_position()->set_x(1.25);
  out[0].mutable_world()->set_hash(0x1234567890abcdefULL);
  out[1].mutable_percept()->set_number(3);
  out[1].mutable_percept()->mutable_percept()->set_ball_seen(true);
  out[2].mutable_input()->set_effective_cycle(2);
  out[2].mutable_input()->mutable_command()->set_v_mps(0.75);
  out[2].mutable_input()->mutable_command()->set_telemetry(std::string("belief\0x", 8));
  out[3].mutable_event()->set_kind(v1::EVENT_KIND_REFEREE);
  out[3].mutable_event()->set_text("goal for blue");
  out[4].mutable_radio()->set_bytes_sent(600);
  out[5].mutable_refbox()->set_json("{\"type\":\"worldstate\"}");
  out[5].mutable_refbox()->set_refusal("missing key 'ageMs'");
  out[6].mutable_index()->set_offset(42);
  return out;
}

/// A log of the given records; the byte offsets where each record starts.
std::vector<std::uint64_t> write_log(const std::string& path,
                                     const std::vector<v1::LogRecord>& records) {
  v1::LogHeader h;
  h.set_seed(99);
  h.mutable_match()->set_name("log test");
  auto w = midsize::test::created_or_fail(midsize::wire::LogWriter::create(path, h));
  EXPECT_TRUE(w);
  std::vector<std::uint64_t> offsets;
  for (const auto& r : records) {
    offsets.push_back(w->offset());
    EXPECT_TRUE(w->write(r));
  }
  offsets.push_back(w->offset());
  w->close();
  return offsets;
}

std::vector<v1::LogRecord> read_all(midsize::wire::LogReader& r) {
  std::vector<v1::LogRecord> out;
  v1::LogRecord rec;
  while (r.next(rec)) out.push_back(rec);
  return out;
}

}  // namespace

TEST(LogFormat, EveryRecordKindRoundTrips) {
  const std::string path = temp_path("round_trip.mslog");
  const auto records = every_kind();
  write_log(path, records);
  auto reader = midsize::wire::LogReader::open(path);
  ASSERT_TRUE(reader) << reader.error().message();
  EXPECT_EQ(reader->header().seed(), 99u);
  EXPECT_EQ(reader->header().match().name(), "log test");
  const auto back = read_all(*reader);
  ASSERT_EQ(back.size(), records.size());
  for (std::size_t k = 0; k < records.size(); ++k) {
    EXPECT_EQ(back[k].SerializeAsString(), records[k].SerializeAsString()) << "record " << k;
  }
  EXPECT_EQ(reader->report().summary(), "7 records, all whole");
  // read again from the start: the same records, the report unchanged
  reader->rewind();
  EXPECT_EQ(read_all(*reader).size(), records.size());
  EXPECT_EQ(reader->report().records, 7u);
}

TEST(LogFormat, ATruncatedTailKeepsEveryWholeRecordAndSaysWhereItStops) {
  const std::string path = temp_path("truncated.mslog");
  const auto offsets = write_log(path, every_kind());
  const std::string bytes = slurp(path);
  // cut inside the last record
  const std::size_t cut = static_cast<std::size_t>(offsets[6] + 3);
  auto reader = midsize::wire::LogReader::from_bytes(bytes.substr(0, cut));
  ASSERT_TRUE(reader) << reader.error().message();
  EXPECT_EQ(read_all(*reader).size(), 6u);
  EXPECT_TRUE(reader->report().truncated);
  EXPECT_EQ(reader->report().end_offset, offsets[6]);
  EXPECT_NE(
      reader->report().summary().find("truncated: it stops at byte " + std::to_string(offsets[6])),
      std::string::npos)
      << reader->report().summary();
}

TEST(LogFormat, ACorruptedRecordInTheMiddleIsSkippedAndCounted) {
  const std::string path = temp_path("corrupted.mslog");
  const auto records = every_kind();
  const auto offsets = write_log(path, records);
  std::string bytes = slurp(path);
  // damage the body of record 3 (the CRC no longer matches)
  bytes[static_cast<std::size_t>(offsets[3] + 8)] ^= 0x5a;
  auto reader = midsize::wire::LogReader::from_bytes(bytes);
  ASSERT_TRUE(reader) << reader.error().message();
  const auto back = read_all(*reader);
  ASSERT_EQ(back.size(), records.size() - 1);
  EXPECT_EQ(back[3].SerializeAsString(), records[4].SerializeAsString());
  EXPECT_EQ(reader->report().damaged_stretches, 1u);
  EXPECT_EQ(reader->report().skipped_bytes, offsets[4] - offsets[3]);
  EXPECT_FALSE(reader->report().truncated);
  // garbage inserted between records is skipped the same way
  std::string inserted = slurp(path);
  inserted.insert(static_cast<std::size_t>(offsets[2]), "garbage bytes here");
  auto again = midsize::wire::LogReader::from_bytes(inserted);
  ASSERT_TRUE(again);
  EXPECT_EQ(read_all(*again).size(), records.size());
  EXPECT_EQ(again->report().skipped_bytes, 18u);
}

TEST(LogFormat, FilesThatAreNotLogsAreRefusedWithTheReason) {
  auto refusal = [](const midsize::Result<midsize::wire::LogReader>& r) {
    EXPECT_FALSE(r);
    return r ? std::string() : r.error().message();
  };
  EXPECT_EQ(refusal(midsize::wire::LogReader::from_bytes("")),
            "empty file, not a midsize match log");
  EXPECT_EQ(refusal(midsize::wire::LogReader::from_bytes("match: {name: x}\n")),
            "not a midsize match log (no MSZLOG magic)");
  std::string future(midsize::wire::kLogMagic);
  future += std::string("\x07\x00\x00\x00", 4);
  EXPECT_EQ(refusal(midsize::wire::LogReader::from_bytes(future)),
            "log format version 7 is not supported (this is 1)");
  EXPECT_NE(refusal(midsize::wire::LogReader::open(temp_path("missing.mslog"))).find("cannot open"),
            std::string::npos);
}

TEST(ModelCodec, ADecodedModelSimulatesBitForBitLikeTheOriginal) {
  const ms::MatchModel model = midsize::test::load_or_fail(
      "match: {seed: 31}\nfield: {preset: seed-lab}\nperception: {ball_sigma_per_m: 0.03}\n"
      "teams:\n"
      "  - {name: a, robots: [{number: 1, type: agilo}, {number: 2, type: sparrow}]}\n"
      "  - {name: b, goalie: none, robots: [{number: 1, type: sparrow}, {number: 2, type: agilo}]}\n");
  const midsize::Result<ms::MatchModel> copy = ms::decode_model(ms::encode_model(model));
  ASSERT_TRUE(copy) << copy.error().message();
  EXPECT_EQ(ms::encode_model(*copy), ms::encode_model(model));
  EXPECT_EQ(copy->teams[0].goalie, ms::GoalieRule::kLowestNumber);
  EXPECT_EQ(copy->teams[1].goalie, ms::GoalieRule::kNone);
  ms::Simulation a(model), b(*copy);
  ms::ScriptedPlayers pa(model, ms::ScriptKind::kChase), pb(*copy, ms::ScriptKind::kChase);
  for (int k = 0; k < 200; ++k) {
    pa.command_all(a);
    pb.command_all(b);
    a.advance_cycle();
    b.advance_cycle();
  }
  EXPECT_EQ(a.hash(), b.hash());
  // cut short or from another version: refused with the reason
  const std::string bytes = ms::encode_model(model);
  const midsize::Result<ms::MatchModel> cut = ms::decode_model(bytes.substr(0, bytes.size() / 2));
  ASSERT_FALSE(cut);
  EXPECT_EQ(cut.error().message(), "match model truncated or malformed");
  std::string other = bytes;
  other[0] = 9;
  const midsize::Result<ms::MatchModel> future = ms::decode_model(other);
  ASSERT_FALSE(future);
  EXPECT_EQ(future.error().message(), "match model codec version 9 unknown");
}

// A log written before the distance-dependent ball error (model codec 2)
// still opens, and its match re-simulates cycle for cycle.
TEST(ModelCodec, ALogOfTheEarlierCodecStillReadsAndReSimulates) {
  auto log = midsize::wire::LogReader::open(std::string(MIDSIZE_FUZZ_CORPUS_DIR) +
                                            "/log_reader/short_match.mslog");
  ASSERT_TRUE(log) << log.error().message();
  const mr::ValidationResult v = mr::validate(*log);
  EXPECT_TRUE(v.identical) << v.message;
  EXPECT_GT(v.cycles_checked, 100u);
}
