#pragma once
/// One TCP connection of a server: bytes in as they arrive, messages out
/// through one bounded queue. The match server's sessions, the RefBox ports
/// and the replay player all use it, each with its own decoder (varint
/// frames of midsize.v1, NUL-delimited RefBox JSON).
///
/// Concurrency: everything runs on the thread that runs the io_context.
/// Lifetime: the session keeps itself alive while a read or a write is in
/// flight (handlers hold a shared_ptr), as Asio's chat server does; the
/// owner keeps it in its set and drops it when told it closed.

// Asio 1.74's headers use std::exchange without including <utility>.
#include <utility>

#include <array>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/steady_timer.hpp>
#include <chrono>
#include <cstddef>
#include <deque>
#include <functional>
#include <memory>
#include <string>
#include <string_view>

namespace midsize::net {

struct SessionLimits {
  std::size_t max_queue_bytes = 4u << 20;  // outgoing bytes that may wait; more closes the session
  int socket_send_buffer_bytes = 0;        // > 0: a bounded kernel buffer too (a stalled
                                           // reader is noticed sooner)
};

class Session : public std::enable_shared_from_this<Session> {
 public:
  /// Handed what arrived; returns false to stop reading (the session is closing).
  using OnBytes = std::function<bool(std::string_view bytes)>;
  /// Called once, posted, after the session closed for whatever reason.
  using OnClosed = std::function<void()>;

  static std::shared_ptr<Session> create(boost::asio::ip::tcp::socket socket,
                                         const SessionLimits& limits);
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  /// Starts reading; `on_bytes` sees every chunk, `on_closed` the end.
  void start(OnBytes on_bytes, OnClosed on_closed);
  /// Queues bytes to send (a whole message); false when the queue would pass
  /// its limit: a reader that slow is dropped. What waits unsent is discarded
  /// (a message half on its way is finished), the last words go after it, and
  /// the session closes once they are written, or after kLastWordsTimeout.
  bool send(std::string_view bytes);
  /// The message a dropped slow reader gets last (e.g. an Error naming the reason).
  void set_last_words(std::string message) { last_words_ = std::move(message); }
  static constexpr std::chrono::seconds kLastWordsTimeout{2};
  /// Closes once everything queued is written.
  void close_after_flush();
  void close_now();

  /// "address:port" of the peer, for logs and errors.
  const std::string& peer() const { return peer_; }
  bool closed() const { return closed_; }
  /// Closing or closed: nothing more is read, nothing new is worth sending.
  bool closing() const { return closing_ || closed_; }

 private:
  Session(boost::asio::ip::tcp::socket socket, const SessionLimits& limits);
  void wait_readable();
  void read_available();
  void do_write();

  boost::asio::ip::tcp::socket socket_;
  SessionLimits limits_;
  std::string peer_;
  OnBytes on_bytes_;
  OnClosed on_closed_;
  std::array<char, 16 * 1024> read_buf_{};
  void drop_slow_reader();
  std::deque<std::string> queue_;
  std::string last_words_;
  boost::asio::steady_timer last_words_timer_;
  std::size_t queued_bytes_ = 0;
  bool writing_ = false;
  bool closing_ = false;
  bool closed_ = false;
};

}  // namespace midsize::net
