#pragma once
// Progress of long work, for people, on stderr: "LABEL: 120/1000 episodes,
// 35.2/s, 25 s left". On a terminal one line is rewritten in place (at most
// ten times a second); otherwise a plain line at most every `plain_every_s`
// wall seconds, and always the last one. Wall time here is for people only:
// nothing a result depends on reads it.

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <mutex>
#include <string>

namespace midsize::cli {

class Progress {
 public:
  /// `total` 0: unknown (no ETA). `quiet`: print nothing at all.
  Progress(std::string label, std::uint64_t total, std::string unit, bool quiet = false,
           std::FILE* out = stderr, double plain_every_s = 5.0);
  ~Progress();  ///< finishes the line if finish() was not called
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  /// `done` of `total` are done (thread-safe; may be called from any worker).
  void update(std::uint64_t done);
  /// One more is done.
  void advance(std::uint64_t by = 1);
  /// More work than first planned (work that finds its size as it goes).
  void add_to_total(std::uint64_t more);
  /// The last line, with the whole time; later updates print nothing.
  void finish();
  /// A line of its own (a finding, a warning) without breaking the progress line.
  void note(const std::string& line);

  /// "12/100 episodes, 3.4/s, 26 s left" for these figures (exposed for tests).
  static std::string format(std::uint64_t done, std::uint64_t total, const std::string& unit,
                            double elapsed_s);

 private:
  void update_locked(std::uint64_t done);
  void print_locked(bool last);

  std::string label_, unit_;
  std::uint64_t total_ = 0, done_ = 0;
  bool quiet_ = false, terminal_ = false, finished_ = false, line_open_ = false;
  std::FILE* out_ = nullptr;
  double plain_every_s_ = 5.0;
  std::chrono::steady_clock::time_point start_, last_print_;
  std::mutex mutex_;
};

}  // namespace midsize::cli
