#include "midsize/cli/progress.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>

namespace midsize::cli {

namespace {

std::string duration_text(double s) {
  char buf[32];
  if (s < 60) std::snprintf(buf, sizeof buf, "%.0f s", s);
  else if (s < 3600) std::snprintf(buf, sizeof buf, "%d min %02d s", static_cast<int>(s) / 60, static_cast<int>(s) % 60);
  else std::snprintf(buf, sizeof buf, "%d h %02d min", static_cast<int>(s) / 3600, (static_cast<int>(s) / 60) % 60);
  return buf;
}

std::string rate_text(double per_s) {
  char buf[32];
  if (per_s >= 100) std::snprintf(buf, sizeof buf, "%.0f/s", per_s);
  else if (per_s >= 1) std::snprintf(buf, sizeof buf, "%.1f/s", per_s);
  else if (per_s > 0) std::snprintf(buf, sizeof buf, "%.1f/min", per_s * 60);
  else std::snprintf(buf, sizeof buf, "-/s");
  return buf;
}

}  // namespace

Progress::Progress(std::string label, std::uint64_t total, std::string unit, bool quiet,
                   std::FILE* out, double plain_every_s)
    : label_(std::move(label)),
      unit_(std::move(unit)),
      total_(total),
      quiet_(quiet),
      terminal_(out != nullptr && isatty(fileno(out)) != 0),
      out_(out),
      plain_every_s_(plain_every_s),
      start_(std::chrono::steady_clock::now()),
      last_print_(start_) {}

Progress::~Progress() { finish(); }

std::string Progress::format(std::uint64_t done, std::uint64_t total, const std::string& unit,
                             double elapsed_s) {
  const bool percent = unit == "%";  // a share of the work (a file's bytes): no rate of its own
  std::string line = std::to_string(done);
  if (total > 0 && !percent) line += "/" + std::to_string(total);
  if (!unit.empty()) line += " " + unit;
  const double rate = elapsed_s > 0 ? static_cast<double>(done) / elapsed_s : 0.0;
  if (!percent) line += ", " + rate_text(rate);
  if (total > 0 && done >= total) {
    line += ", took " + duration_text(elapsed_s);
  } else if (total > 0 && rate > 0) {
    line += ", " + duration_text(static_cast<double>(total - done) / rate) + " left";
  }
  return line;
}

void Progress::update(std::uint64_t done) {
  if (quiet_) return;
  std::lock_guard lock(mutex_);
  update_locked(done);
}

void Progress::update_locked(std::uint64_t done) {
  if (finished_) return;
  done_ = std::max(done_, done);  // workers may report out of order
  const auto now = std::chrono::steady_clock::now();
  const double since = std::chrono::duration<double>(now - last_print_).count();
  if (since < (terminal_ ? 0.1 : plain_every_s_)) return;
  last_print_ = now;
  print_locked(false);
}

void Progress::advance(std::uint64_t by) {
  if (quiet_) return;
  std::lock_guard lock(mutex_);
  update_locked(done_ + by);
}

void Progress::add_to_total(std::uint64_t more) {
  std::lock_guard lock(mutex_);
  total_ += more;
}

void Progress::finish() {
  if (quiet_) return;
  std::lock_guard lock(mutex_);
  if (finished_) return;
  finished_ = true;
  print_locked(true);
}

void Progress::note(const std::string& line) {
  if (quiet_) return;
  std::lock_guard lock(mutex_);
  if (terminal_ && line_open_) std::fputs("\r\033[K", out_);
  std::fprintf(out_, "%s: %s\n", label_.c_str(), line.c_str());
  line_open_ = false;
  std::fflush(out_);
}

void Progress::print_locked(bool last) {
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const std::string text = label_ + ": " + format(done_, total_, unit_, elapsed);
  if (terminal_) {
    std::fprintf(out_, "\r\033[K%s", text.c_str());
    line_open_ = !last;
    if (last) std::fputc('\n', out_);
  } else {
    std::fprintf(out_, "%s\n", text.c_str());
  }
  std::fflush(out_);
}

}  // namespace midsize::cli
