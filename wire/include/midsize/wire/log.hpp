#pragma once
/// The match log: a header and checksummed, length-delimited records
/// (proto/midsize/v1/log.proto, docs/recording.md). The writer is what the
/// server records with; the reader takes whole, truncated and damaged
/// files, keeps every whole record and says what it skipped and where it
/// stopped.

#include <cstdint>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "midsize/sim/result.hpp"
#include "midsize/v1/log.pb.h"

namespace midsize::wire {

constexpr std::uint32_t kLogFormatVersion = 1;
constexpr std::string_view kLogMagic{"MSZLOG\r\n", 8};
constexpr std::size_t kMaxRecordBytes = 1u << 20;  // a longer length marks damage

class LogWriter {
 public:
  /// Creates the file and writes the header; or why it cannot.
  static Result<std::unique_ptr<LogWriter>> create(const std::string& path,
                                                   const v1::LogHeader& header);
  ~LogWriter();
  LogWriter(const LogWriter&) = delete;
  LogWriter& operator=(const LogWriter&) = delete;

  /// Appends one record to the buffer (whole records only: a buffer of
  /// kFlushBytes goes to the kernel at once). False once writing failed.
  bool write(const v1::LogRecord& record);
  /// The same for a LogRecord already serialized (hot paths build their bytes directly).
  bool write_serialized(std::string_view record_bytes);
  /// Hands what is buffered to the kernel: it survives the process being
  /// killed, and the file ends on a record boundary. When the kernel refuses
  /// (disk full, I/O error, file size limit), the file is cut back to the
  /// last whole record, the writer fails for good and error() says why.
  bool flush();
  /// Flushes and closes; the file stays where it is.
  void close();
  /// Byte offset the next record will start at.
  std::uint64_t offset() const { return offset_; }
  const std::string& path() const { return path_; }
  bool failed() const { return error_.has_value(); }
  /// Why writing failed (with the bytes that reached the file), once it did.
  const std::optional<std::string>& error() const { return error_; }

  static constexpr std::size_t kFlushBytes = 1u << 20;

 private:
  LogWriter() = default;
  bool finish_record(std::size_t body_at, std::size_t size);
  int fd_ = -1;
  std::string path_;
  std::string scratch_;     // the record being built
  std::string buffer_;      // whole records not yet handed to the kernel
  std::uint64_t offset_ = 0;          // where the next record starts (buffered ones counted)
  std::uint64_t written_offset_ = 0;  // bytes the kernel has
  std::optional<std::string> error_;
};

/// What reading a log found, besides the records.
struct ReadReport {
  std::uint64_t records = 0;
  std::uint64_t skipped_bytes = 0;  // damaged bytes passed over
  std::uint64_t damaged_stretches = 0;
  bool truncated = false;        // the file ends inside a record
  std::uint64_t end_offset = 0;  // where the last whole record ends
  /// One line for people: all whole, or what was skipped and where it stops.
  std::string summary() const;
};

class LogReader {
 public:
  /// Reads a whole file; or why it is not a readable log (missing, empty,
  /// not a log, unknown format version, header damaged).
  static Result<LogReader> open(const std::string& path);
  /// The same from bytes in memory.
  static Result<LogReader> from_bytes(std::string bytes);

  const v1::LogHeader& header() const { return header_; }
  /// The next whole record in file order; false at the end (see report()).
  bool next(v1::LogRecord& out);
  /// Goes back to the first record.
  void rewind();
  const ReadReport& report() const { return report_; }
  /// How far reading has come, in bytes of the file, and the file's size: for progress.
  std::uint64_t position() const { return at_; }
  std::uint64_t size() const { return bytes_.size(); }

 private:
  LogReader() = default;
  std::string bytes_;
  std::size_t first_record_ = 0;
  std::size_t at_ = 0;
  v1::LogHeader header_;
  ReadReport report_;
  std::size_t counted_to_ = 0;  // the report covers the bytes before this offset
};

}  // namespace midsize::wire
