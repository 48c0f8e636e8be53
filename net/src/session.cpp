#include "midsize/net/session.hpp"

#include <boost/asio.hpp>

namespace midsize::net {

namespace asio = boost::asio;
using tcp = asio::ip::tcp;

std::shared_ptr<Session> Session::create(tcp::socket socket, const SessionLimits& limits) {
  return std::shared_ptr<Session>(new Session(std::move(socket), limits));
}

Session::Session(tcp::socket socket, const SessionLimits& limits)
    : socket_(std::move(socket)), limits_(limits), last_words_timer_(socket_.get_executor()) {
  boost::system::error_code ec;
  const auto ep = socket_.remote_endpoint(ec);
  peer_ = ec ? std::string("?") : ep.address().to_string() + ":" + std::to_string(ep.port());
  socket_.set_option(tcp::no_delay(true), ec);
  if (limits_.socket_send_buffer_bytes > 0) {
    socket_.set_option(asio::socket_base::send_buffer_size(limits_.socket_send_buffer_bytes), ec);
  }
}

void Session::start(OnBytes on_bytes, OnClosed on_closed) {
  on_bytes_ = std::move(on_bytes);
  on_closed_ = std::move(on_closed);
  boost::system::error_code ec;
  socket_.non_blocking(true, ec);  // reads and writes below never block the io thread
  wait_readable();
}

// Readiness first, then non-blocking reads until the socket is drained: an
// Asio read would try the socket once more after every message and nearly
// always find it empty, one wasted system call per message.
void Session::wait_readable() {
  socket_.async_wait(tcp::socket::wait_read,
                     [self = shared_from_this()](boost::system::error_code ec) {
                       if (self->closing()) return;
                       if (ec) {
                         self->close_now();
                         return;
                       }
                       self->read_available();
                     });
}

void Session::read_available() {
  for (;;) {
    boost::system::error_code ec;
    const std::size_t n = socket_.read_some(asio::buffer(read_buf_), ec);
    if (ec == asio::error::would_block) break;
    if (ec) {  // end of stream or a reset
      close_now();
      return;
    }
    if (!on_bytes_(std::string_view(read_buf_.data(), n)) || closing()) return;
    // less than a full buffer: the socket was drained, and new bytes raise a new edge
    if (n < read_buf_.size()) break;
  }
  wait_readable();
}

bool Session::send(std::string_view bytes) {
  if (closing()) return true;
  if (queued_bytes_ + bytes.size() > limits_.max_queue_bytes) {
    drop_slow_reader();
    return false;
  }
  if (!writing_ && queue_.empty()) {
    // the usual case: the kernel takes the whole message at once, no handler needed
    boost::system::error_code ec;
    const std::size_t n = socket_.write_some(asio::buffer(bytes), ec);
    if (ec == asio::error::would_block) {
      ec = {};
    } else if (ec) {
      close_now();
      return true;
    }
    if (n == bytes.size()) return true;
    bytes.remove_prefix(n);
  }
  queued_bytes_ += bytes.size();
  queue_.emplace_back(bytes);
  if (!writing_) do_write();
  return true;
}

void Session::do_write() {
  writing_ = true;
  asio::async_write(socket_, asio::buffer(queue_.front()),
                    [self = shared_from_this()](boost::system::error_code ec, std::size_t) {
                      self->writing_ = false;
                      if (self->closed_) return;
                      if (ec) {
                        self->close_now();
                        return;
                      }
                      self->queued_bytes_ -= self->queue_.front().size();
                      self->queue_.pop_front();
                      if (!self->queue_.empty()) {
                        self->do_write();
                      } else if (self->closing_) {
                        self->close_now();
                      }
                    });
}

void Session::drop_slow_reader() {
  if (last_words_.empty()) {
    close_now();
    return;
  }
  // keep the message being written (the stream stays whole), discard the rest
  while (queue_.size() > (writing_ ? 1u : 0u)) {
    queued_bytes_ -= queue_.back().size();
    queue_.pop_back();
  }
  queued_bytes_ += last_words_.size();
  queue_.push_back(std::move(last_words_));
  last_words_.clear();
  closing_ = true;
  if (!writing_) do_write();
  // a reader that never reads again does not hold the session open
  last_words_timer_.expires_after(kLastWordsTimeout);
  last_words_timer_.async_wait([self = shared_from_this()](boost::system::error_code ec) {
    if (!ec) self->close_now();
  });
}

void Session::close_after_flush() {
  if (closed_) return;
  closing_ = true;
  if (!writing_ && queue_.empty()) close_now();
}

void Session::close_now() {
  if (closed_) return;
  closed_ = true;
  last_words_timer_.cancel();
  boost::system::error_code ec;
  socket_.shutdown(tcp::socket::shutdown_both, ec);
  socket_.close(ec);
  // posted: a session can close while its owner iterates over its sessions
  if (on_closed_) asio::post(socket_.get_executor(), [self = shared_from_this()] {
    if (self->on_closed_) self->on_closed_();
    self->on_closed_ = nullptr;  // the owner's captures go with it
  });
}

}  // namespace midsize::net
