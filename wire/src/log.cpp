#include "midsize/wire/log.hpp"

#include <algorithm>
#include <boost/crc.hpp>
#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <unistd.h>

#include <fstream>
#include <sstream>

#include "midsize/proto/encode.hpp"

namespace midsize::wire {
namespace {

constexpr unsigned char kSync[4] = {0xA5, 0x5A, 0xC3, 0x3C};

std::uint32_t crc32(const char* data, std::size_t n) {
  boost::crc_32_type crc;
  crc.process_bytes(data, n);
  return crc.checksum();
}

void put_u32(std::string& out, std::uint32_t v) {
  for (int k = 0; k < 4; ++k) out.push_back(static_cast<char>((v >> (8 * k)) & 0xffu));
}

std::uint32_t get_u32(const char* p) {
  std::uint32_t v = 0;
  for (int k = 0; k < 4; ++k)
    v |= static_cast<std::uint32_t>(static_cast<unsigned char>(p[k])) << (8 * k);
  return v;
}

}  // namespace

// --- writer ---------------------------------------------------------------------

Result<std::unique_ptr<LogWriter>> LogWriter::create(const std::string& path,
                                                     const v1::LogHeader& header) {
  std::unique_ptr<LogWriter> w(new LogWriter());
  w->path_ = path;
  w->fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (w->fd_ < 0) return Error{"cannot create " + path + ": " + std::strerror(errno)};
  w->buffer_.reserve(kFlushBytes + 64 * 1024);
  w->buffer_.append(kLogMagic);
  put_u32(w->buffer_, kLogFormatVersion);
  const std::string body = header.SerializeAsString();
  proto::append_varint(body.size(), w->buffer_);
  w->buffer_ += body;
  w->offset_ = w->buffer_.size();
  if (!w->flush()) return Error{*w->error_};
  return w;
}

LogWriter::~LogWriter() { close(); }

bool LogWriter::write(const v1::LogRecord& record) {
  if (failed() || fd_ < 0) return false;
  scratch_.clear();
  scratch_.append(reinterpret_cast<const char*>(kSync), 4);
  const std::size_t size = record.ByteSizeLong();
  proto::append_varint(size, scratch_);
  const std::size_t body_at = scratch_.size();
  scratch_.resize(body_at + size);
  record.SerializeWithCachedSizesToArray(
      reinterpret_cast<std::uint8_t*>(scratch_.data() + body_at));
  return finish_record(body_at, size);
}

bool LogWriter::write_serialized(std::string_view record_bytes) {
  if (failed() || fd_ < 0) return false;
  scratch_.clear();
  scratch_.append(reinterpret_cast<const char*>(kSync), 4);
  proto::append_varint(record_bytes.size(), scratch_);
  const std::size_t body_at = scratch_.size();
  scratch_.append(record_bytes);
  return finish_record(body_at, record_bytes.size());
}

bool LogWriter::finish_record(std::size_t body_at, std::size_t size) {
  put_u32(scratch_, crc32(scratch_.data() + body_at, size));
  buffer_ += scratch_;
  offset_ += scratch_.size();
  return buffer_.size() < kFlushBytes || flush();
}

bool LogWriter::flush() {
  if (failed() || fd_ < 0) return false;
  std::size_t done = 0;
  while (done < buffer_.size()) {
    const ssize_t n = ::write(fd_, buffer_.data() + done, buffer_.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int code = n < 0 ? errno : ENOSPC;
      // a part of a record must not stay behind: the log ends where the
      // last whole record the kernel took ends
      if (::ftruncate(fd_, static_cast<off_t>(written_offset_)) != 0) { /* best effort */
      }
      error_ = "cannot write " + path_ + ": " + std::strerror(code) + " (the log ends after " +
               std::to_string(written_offset_) + " bytes, on a record boundary)";
      buffer_.clear();
      return false;
    }
    done += static_cast<std::size_t>(n);
  }
  written_offset_ += buffer_.size();
  buffer_.clear();
  return true;
}

void LogWriter::close() {
  if (fd_ < 0) return;
  flush();
  ::close(fd_);
  fd_ = -1;
}

// --- reader ---------------------------------------------------------------------

std::string ReadReport::summary() const {
  std::ostringstream os;
  os << records << " records";
  if (damaged_stretches == 0 && !truncated) {
    os << ", all whole";
    return os.str();
  }
  if (damaged_stretches > 0) {
    os << "; " << skipped_bytes << " damaged bytes skipped in " << damaged_stretches
       << (damaged_stretches == 1 ? " stretch" : " stretches");
  }
  if (truncated) {
    os << "; the last record is cut short (the file is truncated: it stops at byte " << end_offset
       << ", where the last whole record ends; a write stopped by a kill leaves this)";
  }
  return os.str();
}

Result<LogReader> LogReader::open(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{"cannot open " + path + ": " + std::strerror(errno)};
  std::ostringstream s;
  s << in.rdbuf();
  Result<LogReader> r = from_bytes(s.str());
  if (!r) return Error{r.error().reason, path};
  return r;
}

Result<LogReader> LogReader::from_bytes(std::string bytes) {
  auto fail = [](std::string why) { return Result<LogReader>::failure(std::move(why)); };
  if (bytes.empty()) return fail("empty file, not a midsize match log");
  if (bytes.size() < kLogMagic.size() + 4 ||
      std::string_view(bytes).substr(0, kLogMagic.size()) != kLogMagic) {
    return fail("not a midsize match log (no MSZLOG magic)");
  }
  const std::uint32_t version = get_u32(bytes.data() + kLogMagic.size());
  if (version != kLogFormatVersion) {
    return fail("log format version " + std::to_string(version) + " is not supported (this is " +
                std::to_string(kLogFormatVersion) + ")");
  }
  const char* p = bytes.data() + kLogMagic.size() + 4;
  const char* end = bytes.data() + bytes.size();
  std::uint64_t len = 0;
  std::size_t used = 0;
  if (proto::read_length_prefix(std::string_view(p, static_cast<std::size_t>(end - p)), len,
                                used) != proto::Prefix::kOk ||
      len > static_cast<std::uint64_t>(end - p) - used) {
    return fail("the log header is truncated or damaged");
  }
  LogReader r;
  if (!r.header_.ParseFromArray(p + used, static_cast<int>(len))) {
    return fail("the log header is damaged");
  }
  r.first_record_ = static_cast<std::size_t>((p + used + len) - bytes.data());
  r.at_ = r.first_record_;
  r.report_.end_offset = r.first_record_;
  r.bytes_ = std::move(bytes);
  return r;
}

void LogReader::rewind() { at_ = first_record_; }

bool LogReader::next(v1::LogRecord& out) {
  const char* base = bytes_.data();
  const char* end = base + bytes_.size();
  bool in_damage = false;
  auto damage = [&](std::size_t n) {
    if (at_ >= counted_to_) {
      if (!in_damage) ++report_.damaged_stretches;
      report_.skipped_bytes += n;
    }
    in_damage = true;
    at_ += n;
  };
  while (at_ < bytes_.size()) {
    const char* p = base + at_;
    const std::size_t left = bytes_.size() - at_;
    if (left < 4 || std::memcmp(p, kSync, 4) != 0) {
      if (left < 4 && std::memcmp(p, kSync, left) == 0) break;  // a record's first bytes only
      // find the next sync bytes
      const void* found = nullptr;
      for (const char* q = p + 1; q + 4 <= end; ++q) {
        if (std::memcmp(q, kSync, 4) == 0) {
          found = q;
          break;
        }
      }
      if (found == nullptr) {
        damage(left);
        break;
      }
      damage(static_cast<const char*>(found) - p);
      continue;
    }
    std::uint64_t len = 0;
    std::size_t used = 0;
    const proto::Prefix v = proto::read_length_prefix(
        std::string_view(p + 4, static_cast<std::size_t>(end - p - 4)), len, used);
    if (v == proto::Prefix::kNeedMore) break;  // truncated inside the length
    if (v == proto::Prefix::kBad || len > kMaxRecordBytes) {
      damage(1);
      continue;
    }
    const std::size_t whole = 4 + used + static_cast<std::size_t>(len) + 4;
    if (whole > left) {
      // a record cut off by the end of the file, unless a later one follows (damage)
      bool later = false;
      for (const char* q = p + 4; q + 4 <= end; ++q) {
        if (std::memcmp(q, kSync, 4) == 0) {
          later = true;
          break;
        }
      }
      if (!later) break;
      damage(1);
      continue;
    }
    const char* body = p + 4 + used;
    if (crc32(body, static_cast<std::size_t>(len)) != get_u32(body + len) ||
        !out.ParseFromArray(body, static_cast<int>(len))) {
      damage(1);
      continue;
    }
    if (at_ >= counted_to_) {
      ++report_.records;
      report_.end_offset = at_ + whole;
    }
    at_ += whole;
    counted_to_ = std::max(counted_to_, at_);
    return true;
  }
  if (at_ >= counted_to_) {
    report_.truncated = at_ < bytes_.size() && !in_damage;
    if (report_.truncated) report_.end_offset = at_;
  }
  counted_to_ = std::max(counted_to_, bytes_.size());
  return false;
}

}  // namespace midsize::wire
