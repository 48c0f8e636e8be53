#pragma once
/// Which bot program plays which robot type, and whole matches of bots in
/// this process (server::InProcessMatch): for benchmarks, experiments and
/// tests that need many matches fast.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "midsize/agents/bot.hpp"
#include "midsize/sim/match_model.hpp"

namespace midsize::agents {

enum class BotKind { kAgilo, kSparrow };
const char* bot_program(BotKind kind);  // "midsize-agilo" or "midsize-sparrow"

/// The bot for a robot type: by its name (agilo…, sparrow…), else by its
/// ball handler (guide rail: AGILO, front pocket: Sparrow).
BotKind bot_for_type(const std::string& name, bool guide_rail);
/// What the brains are told beyond the bot's options (the AGILO's approach).
struct BrainChoices {
  bool refine = false;           // the refined approach (--refine on)
  bool assert_subgoals = false;  // the asserted approach (--assert on)
};
/// The brain of `kind`, with its type's shipped models where `choices` need
/// them; a type without them throws std::invalid_argument, naming the file.
Bot::BrainFactory brain_factory(BotKind kind, BrainChoices choices = {});
/// Every robot of the model's bot, in robot-id order.
std::vector<BotKind> bots_of(const sim::MatchModel& model);

struct InProcessResult {
  std::uint32_t score[2] = {0, 0};
  double sim_time_s = 0;
  std::uint64_t cycles = 0;
  std::string log_path;  // "" when not recorded
  std::optional<std::string> record_error;  // the log is incomplete: why
  std::uint64_t radio_bytes[2] = {0, 0};
  RadioCounters radio[2];
};

struct InProcessOptions {
  std::string record_dir;  // "" records nothing
  BotOptions bot;
  BrainChoices brains;  // the AGILOs' approach (--refine, --assert)
};

/// Plays the model's match to its end with the bots of bots_of(); throws
/// std::runtime_error when the match cannot be set up (log, cameras).
InProcessResult play_in_process(const sim::MatchModel& model, const InProcessOptions& options = {});

}  // namespace midsize::agents
