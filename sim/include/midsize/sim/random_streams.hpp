#pragma once
/// Every random stream of midsize, in one place. All randomness of a match
/// comes from its one master seed (MatchModel::seed); each consumer draws
/// from a stream of its own, whose start state is derived from the seed, the
/// stream and an index (robot, team or camera), so adding a stream or a
/// draw never shifts another. The generators themselves are ours
/// (sim/src/detail/random.hpp: xoshiro256** seeded through splitmix64, our
/// own normal and exponential transforms), so results do not depend on the
/// standard library. The derivations below are the ones the streams have
/// always had: recorded matches and golden hashes stay valid.

#include <cstdint>

namespace midsize::sim {

/// splitmix64: advances `state` by the golden-ratio increment and returns
/// the mixed value. Seeds every generator; also a stream's whole generator
/// where a few draws are all it needs (the coin toss, the camera noise).
inline std::uint64_t splitmix64(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

enum class Stream : std::uint64_t {
  kCommandNoise = 0x100,    // sim: motor noise on each command, + robot index
  kPerception = 0x200,      // sim: percept errors (Gauss-Markov, detection), + robot index
  kRadio = 0x300,           // sim: radio loss, outages, latency jitter, + team index
  kScriptedPlayers = 0x900, // sim/testing: the scripted players' zones and start poses
  kBenchmark = 0x7,         // bench: inputs of the perception timing
  kCoinToss = 0x400,        // referee: which team kicks off first
  kCameraNoise = 0x500,     // groundtruth: each camera's sensor-noise table, + camera id
  kEvaluationPoses = 0x600, // groundtruth eval: the static test's random placements
};

/// The start state of stream `s` for `index` (a robot, team or camera):
/// what the stream's generator is seeded with.
constexpr std::uint64_t stream_state(std::uint64_t master_seed, Stream s,
                                     std::uint64_t index = 0) {
  switch (s) {
    case Stream::kCoinToss:
      return master_seed ^ 0x636f696e746f7373ULL;  // "cointoss"
    case Stream::kCameraNoise:
      return master_seed ^ (0x6a09e667f3bcc909ULL * (index + 1));
    case Stream::kEvaluationPoses:
      return master_seed * 0x9e3779b97f4a7c15ULL + 12345 + index;
    default:  // the simulation's families: one id per family member
      return master_seed ^
             (0xd1b54a32d192ed03ULL * (static_cast<std::uint64_t>(s) + index + 1));
  }
}

/// Where camera `camera`'s frame `frame` starts reading its noise table: a
/// state of the camera-noise stream per frame, so every image is a function
/// of the state, the model, the seed and the frame number.
constexpr std::uint64_t camera_frame_state(std::uint64_t master_seed, int camera,
                                           std::uint64_t frame) {
  return master_seed ^ (frame * 0x9e3779b97f4a7c15ULL) ^ (static_cast<std::uint64_t>(camera) << 56);
}

}  // namespace midsize::sim
