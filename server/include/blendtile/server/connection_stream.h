// One request's bytes for cpp-httplib, as its SocketStream does: first those the waiter gathered
// (request_waiter.h), then the socket's. Reads that must wait keep the request deadlines
// (request_deadlines.h): one that would wait past the current phase's deadline writes the 408
// instead and fails. A deadline is only ever checked in a read, so a request whose body has all
// arrived is never cut, however long its handler takes. Used by one thread at a time.
#pragma once

#include <httplib.h>

#include <array>
#include <string>

#include "blendtile/server/request_deadlines.h"

namespace blendtile::server {

class ConnectionStream final : public httplib::Stream {
 public:
  // `held`: bytes already received, read before the socket's.
  ConnectionStream(socket_t sock, const RequestDeadlines& deadlines, std::string held);

  bool is_readable() const override;
  bool is_writable() const override;
  ssize_t read(char* ptr, size_t size) override;
  ssize_t write(const char* ptr, size_t size) override;
  void get_remote_ip_and_port(std::string& ip, int& port) const override;
  void get_local_ip_and_port(std::string& ip, int& port) const override;
  socket_t socket() const override { return sock_; }

  // The phases of a request. Headers: from `since` (its first byte, or the accept).
  void start_headers(Clock::time_point since);
  // The headers are parsed; what is read from now on is the body.
  void start_body();
  // The bytes received and not read: the start of the next request (pipelined), if any.
  std::string take_unread();
  // True once the connection was cut off at a deadline.
  bool timed_out() const { return timed_out_; }

 private:
  enum class Phase { kIdle, kHeaders, kBody };
  Clock::time_point phase_deadline() const;
  // Waits for `events` until the read or write timeout, or the deadline; >0 ready, 0 not.
  int wait(short events, std::chrono::milliseconds timeout, Clock::time_point deadline) const;
  void time_out();

  socket_t sock_;
  const RequestDeadlines& deadlines_;
  Phase phase_ = Phase::kIdle;
  Clock::time_point phase_start_{};
  int64_t body_bytes_ = 0;
  bool timed_out_ = false;
  // The addresses, asked of the kernel once per connection rather than for every request.
  mutable std::string remote_ip_, local_ip_;
  mutable int remote_port_ = -1, local_port_ = -1;
  std::string held_;
  size_t held_at_ = 0;
  std::array<char, 4096> buffer_;
  size_t buffer_at_ = 0;
  size_t buffer_end_ = 0;
};

}  // namespace blendtile::server
