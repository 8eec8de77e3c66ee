#include "blendtile/server/request_waiter.h"

#include <sys/epoll.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <cerrno>
#include <string_view>
#include <vector>

namespace blendtile::server {
namespace {

// Headers not complete within this many bytes are handed over for the HTTP layer to refuse.
constexpr size_t kHeaderBytes = 64 << 10;
constexpr size_t kReadBytes = 64 << 10;
constexpr auto kTick = std::chrono::milliseconds(100);
constexpr std::string_view kContinue = "HTTP/1.1 100 Continue\r\n\r\n";
// How long a refused connection is read and dropped after its answer: the whole time, and
// without a byte (as nginx's lingering_time and lingering_timeout, shorter).
constexpr auto kLingerTime = std::chrono::seconds(5);
constexpr auto kLingerQuiet = std::chrono::seconds(1);

// Writes `response` and ends the stream. What the client sent is dropped first: closing with
// unread bytes would reset the connection, and the response with it.
void answer_and_end(int sock, std::string_view response) {
  char sink[4096];
  for (int i = 0; i < 32 && ::recv(sock, sink, sizeof sink, MSG_DONTWAIT) > 0; ++i) {
  }
  [[maybe_unused]] ssize_t n =
      ::send(sock, response.data(), response.size(), MSG_DONTWAIT | MSG_NOSIGNAL);
  ::shutdown(sock, SHUT_WR);
}

}  // namespace

RequestWaiter::RequestWaiter(const RequestDeadlines& deadlines, size_t max_body_bytes,
                             size_t held_bytes_limit, Ready ready, CutOff cut_off)
    : deadlines_(deadlines),
      max_body_bytes_(max_body_bytes),
      held_bytes_limit_(held_bytes_limit),
      ready_(std::move(ready)),
      cut_off_(std::move(cut_off)) {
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
  stopped_ = true;
  for (auto& [sock, watched] : watched_) {
    release(watched);
    ::shutdown(sock, SHUT_RDWR);
    ::close(sock);
  }
  watched_.clear();
}

void RequestWaiter::admit(int sock) {
  // Writes block in the kernel, bounded by the write timeout: a large body goes out in one call
  // however small the send buffer, rather than a send, a poll and a wake-up per buffer's worth.
  const auto ms = deadlines_.write_timeout.count();
  const timeval timeout{static_cast<time_t>(ms / 1000), static_cast<suseconds_t>(ms % 1000 * 1000)};
  ::setsockopt(sock, SOL_SOCKET, SO_SNDTIMEO, &timeout, sizeof timeout);
  const Clock::time_point now = Clock::now();
  Watched watched;
  watched.connection.sock = sock;
  watched.connection.since = now;
  watched.header_clock = true;
  watched.idle_since = now;
  watched.last_byte = now;
  watch(std::move(watched), now);
}

void RequestWaiter::resume(HeldConnection connection) {
  const Clock::time_point now = Clock::now();
  Watched watched;
  held_bytes_ += connection.bytes.size();
  watched.connection = std::move(connection);
  watched.idle_since = now;
  watched.last_byte = now;
  if (!watched.connection.bytes.empty()) {  // the next request came with the last (pipelined)
    watched.connection.since = now;
    watched.header_clock = true;
  }
  watch(std::move(watched), now);
}

void RequestWaiter::watch(Watched watched, Clock::time_point now) {
  const int sock = watched.connection.sock;
  switch (examine(watched, now)) {
    case Verdict::kReady:
      release(watched);
      ready_(std::move(watched.connection));
      return;
    case Verdict::kClose:
      release(watched);
      ::close(sock);
      return;
    case Verdict::kWait:
      break;
  }
  std::lock_guard lock(mutex_);
  if (stopped_) {
    release(watched);
    ::shutdown(sock, SHUT_RDWR);
    ::close(sock);
    return;
  }
  watched_.emplace(sock, std::move(watched));
  // Edge-triggered: each arrival wakes the thread once; examine() reads until the socket is
  // empty. Bytes that came before this call are reported at once.
  epoll_event event{};
  event.events = EPOLLIN | EPOLLRDHUP | EPOLLET;
  event.data.fd = sock;
  ::epoll_ctl(epoll_, EPOLL_CTL_ADD, sock, &event);
}

RequestWaiter::Verdict RequestWaiter::examine(Watched& watched, Clock::time_point now) {
  static thread_local std::vector<char> chunk(kReadBytes);
  HeldConnection& connection = watched.connection;
  for (;;) {
    if (watched.lingering) return drop_input(watched, now);
    const Verdict verdict = judge(watched, now);
    if (verdict != Verdict::kWait) return verdict;
    if (watched.lingering) return drop_input(watched, now);
    const ssize_t n = ::recv(connection.sock, chunk.data(), chunk.size(), MSG_DONTWAIT);
    if (n < 0) {
      if (errno == EINTR) continue;
      return errno == EAGAIN || errno == EWOULDBLOCK ? Verdict::kWait : Verdict::kClose;
    }
    // The end of the stream: nothing sent is closed here; a partial request is the HTTP layer's
    // to answer, as before.
    if (n == 0) return connection.bytes.empty() ? Verdict::kClose : Verdict::kReady;
    if (held_bytes_.fetch_add(static_cast<size_t>(n)) + static_cast<size_t>(n) >
        held_bytes_limit_) {
      held_bytes_ -= static_cast<size_t>(n);
      answer_and_end(connection.sock, too_busy_response());
      return Verdict::kClose;
    }
    connection.bytes.append(chunk.data(), static_cast<size_t>(n));
    watched.last_byte = now;
    if (!watched.header_clock) {
      connection.since = now;
      watched.header_clock = true;
    }
  }
}

RequestWaiter::Verdict RequestWaiter::judge(Watched& watched, Clock::time_point now) {
  using Body = ArrivedRequest::Body;
  std::string& bytes = watched.connection.bytes;
  ArrivedRequest& arrived = watched.arrived;
  if (!arrived.headers_complete) {
    if (bytes.empty()) return Verdict::kWait;
    arrived = scan_request(bytes);
    if (!arrived.headers_complete) {
      return bytes.size() >= kHeaderBytes ? Verdict::kReady : Verdict::kWait;
    }
    watched.headers_done = now;
    const bool gathered =
        (arrived.body == Body::kLength && arrived.content_length <= max_body_bytes_) ||
        arrived.body == Body::kChunked;
    if (arrived.expect_bytes > 0 && gathered) {
      // The body is gathered here: the client is told to send it now, and the HTTP layer, seeing
      // no Expect, does not tell it again.
      bytes.erase(arrived.expect_at, arrived.expect_bytes);
      held_bytes_ -= arrived.expect_bytes;
      arrived.header_bytes -= arrived.expect_bytes;
      arrived.expect_bytes = 0;
      [[maybe_unused]] ssize_t n = ::send(watched.connection.sock, kContinue.data(),
                                          kContinue.size(), MSG_DONTWAIT | MSG_NOSIGNAL);
    }
  }
  Verdict verdict = Verdict::kReady;
  switch (arrived.body) {
    case Body::kNone:
    case Body::kOther:
      break;
    case Body::kLength:
      if (arrived.content_length <= max_body_bytes_ &&
          bytes.size() - arrived.header_bytes < arrived.content_length) {
        verdict = Verdict::kWait;
      }
      break;
    case Body::kChunked:
      scan_chunks(std::string_view(bytes).substr(arrived.header_bytes), max_body_bytes_,
                  watched.chunks);
      if (watched.chunks.state == ChunkScan::State::kMore) verdict = Verdict::kWait;
      break;
  }
  if (verdict == Verdict::kReady) {
    // Answered here, not by the HTTP layer, which would read such a body to its declared end or
    // to the end of the stream on one of its threads, however slowly it came.
    if (std::optional<std::string> refusal = refusal_of(arrived, watched.chunks, max_body_bytes_)) {
      answer_and_end(watched.connection.sock, *refusal);
      release(watched);
      watched.connection.bytes = std::string();
      watched.lingering = true;
      watched.answered = now;
      watched.last_byte = now;
      return Verdict::kWait;
    }
  }
  return verdict;
}

RequestWaiter::Verdict RequestWaiter::drop_input(Watched& watched, Clock::time_point now) {
  static thread_local std::vector<char> sink(kReadBytes);
  // At most this much a wake-up, so that a fast sender cannot keep this thread from the others;
  // what it sends next wakes it again, and a stop closes it at the quiet bound.
  constexpr int kReadsAWakeUp = 16;
  for (int reads = 0;;) {
    const ssize_t n = ::recv(watched.connection.sock, sink.data(), sink.size(), MSG_DONTWAIT);
    if (n > 0) {
      watched.last_byte = now;
      if (++reads == kReadsAWakeUp) return Verdict::kWait;
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    return n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK) ? Verdict::kWait : Verdict::kClose;
  }
}

RequestWaiter::Verdict RequestWaiter::check_deadline(const Watched& watched,
                                                     Clock::time_point now) {
  const HeldConnection& connection = watched.connection;
  if (watched.lingering) {
    const bool done =
        now >= watched.answered + kLingerTime || now >= watched.last_byte + kLingerQuiet;
    return done ? Verdict::kClose : Verdict::kWait;
  }
  if (connection.bytes.empty()) {  // between requests, or none yet
    if (now < watched.idle_since + deadlines_.keep_alive) return Verdict::kWait;
    ::shutdown(connection.sock, SHUT_RDWR);
    return Verdict::kClose;
  }
  Clock::time_point deadline = watched.last_byte + deadlines_.read_timeout;
  if (!watched.arrived.headers_complete) {
    deadline = std::min(deadline, connection.since + deadlines_.header_timeout);
  } else {
    const auto body_bytes =
        static_cast<int64_t>(connection.bytes.size() - watched.arrived.header_bytes);
    deadline = std::min(deadline, deadlines_.body_deadline(watched.headers_done, body_bytes));
  }
  if (now < deadline) return Verdict::kWait;
  answer_and_end(connection.sock, request_timeout_response());
  if (cut_off_) cut_off_(std::chrono::duration<double>(now - connection.since).count());
  return Verdict::kClose;
}

void RequestWaiter::release(Watched& watched) { held_bytes_ -= watched.connection.bytes.size(); }

void RequestWaiter::run() {
  std::vector<epoll_event> events(256);
  Clock::time_point next_check = Clock::now() + kTick;
  for (;;) {
    const int n = ::epoll_wait(epoll_, events.data(), static_cast<int>(events.size()),
                               static_cast<int>(kTick.count()));
    const Clock::time_point now = Clock::now();
    std::vector<HeldConnection> ready;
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
        const Verdict verdict = examine(it->second, now);
        if (verdict == Verdict::kWait) continue;
        ::epoll_ctl(epoll_, EPOLL_CTL_DEL, sock, nullptr);
        release(it->second);
        if (verdict == Verdict::kReady) {
          ready.push_back(std::move(it->second.connection));
        } else {
          ::close(sock);
        }
        watched_.erase(it);
      }
      if (now >= next_check) {
        next_check = now + kTick;
        for (auto it = watched_.begin(); it != watched_.end();) {
          if (check_deadline(it->second, now) == Verdict::kWait) {
            ++it;
            continue;
          }
          ::epoll_ctl(epoll_, EPOLL_CTL_DEL, it->first, nullptr);
          release(it->second);
          ::close(it->first);
          it = watched_.erase(it);
        }
      }
    }
    for (HeldConnection& connection : ready) ready_(std::move(connection));
    if (stopping) return;
  }
}

}  // namespace blendtile::server
