#include "blendtile/server/connection_stream.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

namespace blendtile::server {
namespace {

bool ip_and_port(const sockaddr_storage& addr, std::string& ip, int& port) {
  char text[INET6_ADDRSTRLEN] = {};
  if (addr.ss_family == AF_INET) {
    const auto& a = reinterpret_cast<const sockaddr_in&>(addr);
    inet_ntop(AF_INET, &a.sin_addr, text, sizeof text);
    port = ntohs(a.sin_port);
  } else if (addr.ss_family == AF_INET6) {
    const auto& a = reinterpret_cast<const sockaddr_in6&>(addr);
    inet_ntop(AF_INET6, &a.sin6_addr, text, sizeof text);
    port = ntohs(a.sin6_port);
  } else {
    return false;
  }
  ip = text;
  return true;
}

}  // namespace

ConnectionStream::ConnectionStream(socket_t sock, const RequestDeadlines& deadlines,
                                   std::string held)
    : sock_(sock), deadlines_(deadlines), held_(std::move(held)) {}

void ConnectionStream::start_headers(Clock::time_point since) {
  phase_ = Phase::kHeaders;
  phase_start_ = since;
}

void ConnectionStream::start_body() {
  phase_ = Phase::kBody;
  phase_start_ = Clock::now();
  // What came with the headers counts.
  body_bytes_ = static_cast<int64_t>(held_.size() - held_at_ + buffer_end_ - buffer_at_);
}

std::string ConnectionStream::take_unread() {
  phase_ = Phase::kIdle;
  // A new string of what is left: the held one may have had a whole upload's capacity, which
  // would stay with the connection while it is kept alive, uncounted.
  std::string unread(held_, held_at_);
  unread.append(buffer_.data() + buffer_at_, buffer_end_ - buffer_at_);
  held_ = std::string();
  held_at_ = 0;
  buffer_at_ = buffer_end_ = 0;
  return unread;
}

Clock::time_point ConnectionStream::phase_deadline() const {
  switch (phase_) {
    case Phase::kHeaders:
      return phase_start_ + deadlines_.header_timeout;
    case Phase::kBody:
      return deadlines_.body_deadline(phase_start_, body_bytes_);
    case Phase::kIdle:
      break;
  }
  return Clock::time_point::max();
}

int ConnectionStream::wait(short events, std::chrono::milliseconds timeout,
                           Clock::time_point deadline) const {
  const Clock::time_point now = Clock::now();
  if (deadline <= now) return 0;
  const auto left = std::chrono::ceil<std::chrono::milliseconds>(deadline - now);
  pollfd p{sock_, events, 0};
  for (;;) {
    const int r = ::poll(&p, 1, static_cast<int>(std::min(timeout, left).count()));
    if (r >= 0 || errno != EINTR) return r;
  }
}

void ConnectionStream::time_out() {
  timed_out_ = true;
  // What the client sent is dropped first: closing with unread bytes would reset the
  // connection, and the 408 with it.
  char sink[4096];
  for (int i = 0; i < 16 && ::recv(sock_, sink, sizeof sink, MSG_DONTWAIT) > 0; ++i) {
  }
  const std::string_view response = request_timeout_response();
  [[maybe_unused]] ssize_t n =
      ::send(sock_, response.data(), response.size(), MSG_DONTWAIT | MSG_NOSIGNAL);
  ::shutdown(sock_, SHUT_WR);
}

bool ConnectionStream::is_readable() const {
  if (held_at_ < held_.size() || buffer_at_ < buffer_end_) return true;
  if (timed_out_) return false;
  return wait(POLLIN, deadlines_.read_timeout, phase_deadline()) > 0;
}

// httplib asks before every write; a write waits itself when the socket is full, so asking needs
// no poll (a syscall per response).
bool ConnectionStream::is_writable() const { return !timed_out_; }

ssize_t ConnectionStream::read(char* ptr, size_t size) {
  if (held_at_ < held_.size()) {
    const size_t n = std::min(size, held_.size() - held_at_);
    std::memcpy(ptr, held_.data() + held_at_, n);
    held_at_ += n;
    if (held_at_ == held_.size()) {  // all read: a gathered body is not kept twice meanwhile
      held_ = std::string();
      held_at_ = 0;
    }
    return static_cast<ssize_t>(n);
  }
  if (buffer_at_ < buffer_end_) {
    const size_t n = std::min(size, buffer_end_ - buffer_at_);
    std::memcpy(ptr, buffer_.data() + buffer_at_, n);
    buffer_at_ += n;
    return static_cast<ssize_t>(n);
  }
  if (timed_out_) return -1;
  // Small reads go through the buffer, one recv for many header lines; a read is tried before
  // any poll, which a busy keep-alive connection seldom needs.
  const bool buffered = size < buffer_.size();
  for (;;) {
    const ssize_t n = buffered ? ::recv(sock_, buffer_.data(), buffer_.size(), MSG_DONTWAIT)
                               : ::recv(sock_, ptr, size, MSG_DONTWAIT);
    if (n >= 0) {
      if (phase_ == Phase::kBody) body_bytes_ += n;
      if (!buffered || n == 0) return n;
      const size_t given = std::min(size, static_cast<size_t>(n));
      std::memcpy(ptr, buffer_.data(), given);
      buffer_at_ = given;
      buffer_end_ = static_cast<size_t>(n);
      return static_cast<ssize_t>(given);
    }
    if (errno == EINTR) continue;
    if (errno != EAGAIN && errno != EWOULDBLOCK) return -1;
    const Clock::time_point deadline = phase_deadline();
    if (wait(POLLIN, deadlines_.read_timeout, deadline) > 0) continue;
    if (Clock::now() >= deadline) time_out();
    return -1;
  }
}

ssize_t ConnectionStream::write(const char* ptr, size_t size) {
  if (timed_out_) return -1;
  for (;;) {
    const ssize_t n = ::send(sock_, ptr, size, MSG_NOSIGNAL);
    if (n >= 0 || errno != EINTR) return n;  // EAGAIN: the write timeout passed
  }
}

void ConnectionStream::get_remote_ip_and_port(std::string& ip, int& port) const {
  if (remote_port_ < 0) {
    sockaddr_storage addr{};
    socklen_t len = sizeof addr;
    if (::getpeername(sock_, reinterpret_cast<sockaddr*>(&addr), &len) != 0 ||
        !ip_and_port(addr, remote_ip_, remote_port_)) {
      return;
    }
  }
  ip = remote_ip_;
  port = remote_port_;
}

void ConnectionStream::get_local_ip_and_port(std::string& ip, int& port) const {
  if (local_port_ < 0) {
    sockaddr_storage addr{};
    socklen_t len = sizeof addr;
    if (::getsockname(sock_, reinterpret_cast<sockaddr*>(&addr), &len) != 0 ||
        !ip_and_port(addr, local_ip_, local_port_)) {
      return;
    }
  }
  ip = local_ip_;
  port = local_port_;
}

}  // namespace blendtile::server
