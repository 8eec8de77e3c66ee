#include "blendtile/server/request_waiter.h"

#include <sys/epoll.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <string_view>
#include <vector>

namespace blendtile::server {
namespace {

// Requests larger than this (headers and body) are handed over once their headers are in; the
// HTTP thread reads the rest under the body deadline.
constexpr size_t kPeekBytes = 64 << 10;
constexpr auto kTick = std::chrono::milliseconds(100);

}  // namespace

RequestWaiter::RequestWaiter(const RequestDeadlines& deadlines, Ready ready, CutOff cut_off)
    : deadlines_(deadlines), ready_(std::move(ready)), cut_off_(std::move(cut_off)) {
  epoll_ = ::epoll_create1(EPOLL_CLOEXEC);
  wake_ = ::eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
  epoll_event event{};
  event.events = EPOLLIN;
  event.data.fd = wake_;
  ::epoll_ctl(epoll_, EPOLL_CTL_ADD, wake_, &event);
  thread_ = std::thread([this] { run(); });
}

RequestWaiter::~RequestWaiter() {
  stop();
  ::close(epoll_);
  ::close(wake_);
}

void RequestWaiter::stop() {
  if (!thread_.joinable()) return;
  const uint64_t one = 1;
  [[maybe_unused]] ssize_t n = ::write(wake_, &one, sizeof one);
  thread_.join();
  std::lock_guard lock(mutex_);
  for (const auto& [sock, watched] : watched_) {
    ::shutdown(sock, SHUT_RDWR);
    ::close(sock);
  }
  watched_.clear();
}

void RequestWaiter::admit(int sock) {
  const Clock::time_point now = Clock::now();
  Watched watched{now, now, {}, 0, 0};
  switch (examine(sock, watched, now)) {
    case Verdict::kReady:
      ready_(sock, now);
      return;
    case Verdict::kClose:
      ::close(sock);
      return;
    case Verdict::kWait:
      break;
  }
  std::lock_guard lock(mutex_);
  watched_.emplace(sock, watched);
  // Edge-triggered: each arrival wakes the thread once, though the bytes stay unread. Bytes that
  // came before this call are reported at once.
  epoll_event event{};
  event.events = EPOLLIN | EPOLLRDHUP | EPOLLET;
  event.data.fd = sock;
  ::epoll_ctl(epoll_, EPOLL_CTL_ADD, sock, &event);
}

RequestWaiter::Verdict RequestWaiter::examine(int sock, Watched& watched, Clock::time_point now) {
  static thread_local std::vector<char> peeked(kPeekBytes);
  const ssize_t n = ::recv(sock, peeked.data(), peeked.size(), MSG_PEEK | MSG_DONTWAIT);
  if (n < 0)
    return errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR ? Verdict::kWait
                                                                     : Verdict::kClose;
  // The end of the stream: nothing sent is closed here; a partial request is the HTTP layer's
  // to answer, as before.
  if (n == 0) return watched.received == 0 ? Verdict::kClose : Verdict::kReady;
  if (static_cast<size_t>(n) > watched.received) {
    watched.received = static_cast<size_t>(n);
    watched.last_byte = now;
  }
  if (watched.received >= kPeekBytes) return Verdict::kReady;
  const ArrivedRequest arrived = scan_request(std::string_view(peeked.data(), watched.received));
  if (!arrived.headers_complete) return Verdict::kWait;
  if (arrived.whole_bytes == 0 || arrived.whole_bytes > kPeekBytes ||
      watched.received >= arrived.whole_bytes) {
    return Verdict::kReady;
  }
  if (watched.header_bytes == 0) {
    watched.header_bytes = arrived.header_bytes;
    watched.headers_done = now;
  }
  return Verdict::kWait;
}

RequestWaiter::Verdict RequestWaiter::check_deadline(int sock, const Watched& watched,
                                                     Clock::time_point now) {
  if (watched.received == 0) {
    if (now < watched.accepted + deadlines_.keep_alive) return Verdict::kWait;
    ::shutdown(sock, SHUT_RDWR);
    return Verdict::kClose;
  }
  Clock::time_point deadline = watched.last_byte + deadlines_.read_timeout;
  if (watched.header_bytes == 0) {
    deadline = std::min(deadline, watched.accepted + deadlines_.header_timeout);
  } else {
    const auto body_bytes = static_cast<int64_t>(watched.received - watched.header_bytes);
    deadline = std::min(deadline, deadlines_.body_deadline(watched.headers_done, body_bytes));
  }
  if (now < deadline) return Verdict::kWait;
  // The unread bytes go first: closing with them would reset the connection, and the 408 too.
  char sink[4096];
  for (int i = 0; i < 32 && ::recv(sock, sink, sizeof sink, MSG_DONTWAIT) > 0; ++i) {
  }
  const std::string_view response = request_timeout_response();
  [[maybe_unused]] ssize_t n =
      ::send(sock, response.data(), response.size(), MSG_DONTWAIT | MSG_NOSIGNAL);
  ::shutdown(sock, SHUT_WR);
  if (cut_off_) cut_off_(std::chrono::duration<double>(now - watched.accepted).count());
  return Verdict::kClose;
}

void RequestWaiter::forget(int sock) {
  ::epoll_ctl(epoll_, EPOLL_CTL_DEL, sock, nullptr);
  watched_.erase(sock);
}

void RequestWaiter::run() {
  std::vector<epoll_event> events(256);
  Clock::time_point next_check = Clock::now() + kTick;
  for (;;) {
    const int n = ::epoll_wait(epoll_, events.data(), static_cast<int>(events.size()),
                               static_cast<int>(kTick.count()));
    const Clock::time_point now = Clock::now();
    std::vector<std::pair<int, Clock::time_point>> ready;
    bool stopping = false;
    {
      std::lock_guard lock(mutex_);
      for (int i = 0; i < n; ++i) {
        const int sock = events[i].data.fd;
        if (sock == wake_) {
          stopping = true;
          continue;
        }
        auto it = watched_.find(sock);
        if (it == watched_.end()) continue;
        const Verdict verdict = examine(sock, it->second, now);
        if (verdict == Verdict::kWait) continue;
        if (verdict == Verdict::kReady) ready.emplace_back(sock, it->second.accepted);
        forget(sock);
        if (verdict == Verdict::kClose) ::close(sock);
      }
      if (now >= next_check) {
        next_check = now + kTick;
        for (auto it = watched_.begin(); it != watched_.end();) {
          const int sock = it->first;
          if (check_deadline(sock, it->second, now) == Verdict::kWait) {
            ++it;
            continue;
          }
          ::epoll_ctl(epoll_, EPOLL_CTL_DEL, sock, nullptr);
          ::close(sock);
          it = watched_.erase(it);
        }
      }
    }
    for (const auto& [sock, accepted] : ready) ready_(sock, accepted);
    if (stopping) return;
  }
}

}  // namespace blendtile::server
