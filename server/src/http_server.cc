#include "blendtile/server/http_server.h"

#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>

#include "blendtile/server/connection_stream.h"
#include "blendtile/server/request_waiter.h"

namespace blendtile::server {
namespace {

// The connection this thread serves: a connection is served start to end on one HTTP thread.
thread_local ConnectionStream* t_connection = nullptr;

}  // namespace

// httplib's task queue, which the accept loop gives every new socket. The job runs at once on the
// accept thread (it only hands the socket to the waiter); the pool serves what the waiter hands
// over, one request at a time. The waiter stops before the pool, so nothing is handed over to a
// stopped pool.
class HttpServer::Queue final : public httplib::TaskQueue {
 public:
  Queue(HttpServer& server, size_t threads, size_t max_body_bytes)
      : deadlines_(server.current_deadlines()),
        pool_(threads),
        // Four of the largest bodies, or 64 MiB: a few uploads at once, and hundreds of headers.
        waiter_(
            deadlines_, max_body_bytes, std::max<size_t>(64 << 20, 4 * max_body_bytes),
            [this, &server](HeldConnection connection) {
              pool_.enqueue(
                  [&server, c = std::move(connection)]() mutable { server.serve(std::move(c)); });
            },
            server.cut_off_observer_) {}

  void enqueue(std::function<void()> job) override { job(); }
  void shutdown() override {
    waiter_.stop();
    pool_.shutdown();
  }
  RequestWaiter& waiter() { return waiter_; }
  const RequestDeadlines& deadlines() const { return deadlines_; }

 private:
  const RequestDeadlines deadlines_;
  httplib::ThreadPool pool_;
  RequestWaiter waiter_;
};

HttpServer::HttpServer() {
  new_task_queue = [this] {
    // The waiter gathers bodies up to the limit the routes set; httplib's default is unbounded.
    queue_ = new Queue(*this, threads_, std::min<size_t>(payload_max_length_, size_t{1} << 30));
    return queue_;
  };
}

HttpServer::~HttpServer() = default;

void HttpServer::set_http_threads(size_t threads) { threads_ = threads; }

void HttpServer::set_request_deadlines(std::chrono::milliseconds header_timeout,
                                       int64_t min_body_rate) {
  deadlines_.header_timeout = header_timeout;
  deadlines_.min_body_rate = min_body_rate;
}

void HttpServer::set_cut_off_observer(std::function<void(double seconds)> observer) {
  cut_off_observer_ = std::move(observer);
}

RequestDeadlines HttpServer::current_deadlines() const {
  using std::chrono::milliseconds;
  using std::chrono::seconds;
  RequestDeadlines d = deadlines_;
  d.read_timeout = seconds(read_timeout_sec_) + milliseconds(read_timeout_usec_ / 1000);
  d.write_timeout = seconds(write_timeout_sec_) + milliseconds(write_timeout_usec_ / 1000);
  d.keep_alive = seconds(keep_alive_timeout_sec_);
  return d;
}

void HttpServer::headers_read() {
  if (t_connection != nullptr) t_connection->start_body();
}

bool HttpServer::request_timed_out() {
  return t_connection != nullptr && t_connection->timed_out();
}

bool HttpServer::process_and_close_socket(socket_t sock) {
  queue_->waiter().admit(sock);
  return true;
}

void HttpServer::serve(HeldConnection held) {
  for (;;) {
    ConnectionStream connection(held.sock, queue_->deadlines(), std::move(held.bytes));
    connection.start_headers(held.since);
    t_connection = &connection;
    ++held.served;
    const bool last = held.served >= keep_alive_max_count_;
    bool connection_closed = false;
    const bool ok = process_request(connection, last, connection_closed, nullptr);
    t_connection = nullptr;
    if (!ok || connection_closed || last || connection.timed_out() || svr_sock_ == INVALID_SOCKET) {
      break;
    }
    held.bytes = connection.take_unread();
    // Kept alive: the next request is awaited off this thread, unless it is here whole already
    // or within moments (a busy client's next request comes a round trip after the response,
    // and a hop through the waiter costs two thread wake-ups).
    if (!next_request_is_here(held)) {
      queue_->waiter().resume(std::move(held));
      return;
    }
    held.since = Clock::now();
  }
  ::shutdown(held.sock, SHUT_RDWR);
  ::close(held.sock);
}

bool HttpServer::next_request_is_here(HeldConnection& held) const {
  constexpr auto kWait = std::chrono::milliseconds(2);
  constexpr size_t kMostBytes = 16 << 10;
  const Clock::time_point until = Clock::now() + kWait;
  for (;;) {
    const ArrivedRequest arrived = scan_request(held.bytes);
    if (arrived.headers_complete) {
      // Only what needs no more reading; the rest (a body still coming, chunked, an Expect) the
      // waiter gathers.
      return arrived.expect_bytes == 0 &&
             ((arrived.body == ArrivedRequest::Body::kNone && !arrived.expects_body) ||
              (arrived.body == ArrivedRequest::Body::kLength &&
               held.bytes.size() - arrived.header_bytes >= arrived.content_length));
    }
    if (held.bytes.size() >= kMostBytes) return false;
    char chunk[4096];
    const ssize_t n = ::recv(held.sock, chunk, sizeof chunk, MSG_DONTWAIT);
    if (n > 0) {
      held.bytes.append(chunk, static_cast<size_t>(n));
      continue;
    }
    if (n == 0 || (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR)) return false;
    const auto left = std::chrono::ceil<std::chrono::microseconds>(until - Clock::now());
    if (left.count() <= 0) return false;
    pollfd p{held.sock, POLLIN, 0};
    const timespec timeout{0, static_cast<long>(left.count() * 1000)};
    if (::ppoll(&p, 1, &timeout, nullptr) <= 0) return false;
  }
}

bool HttpServer::raise_listen_backlog(int backlog) {
  const socket_t fd = svr_sock_;
  if (fd == INVALID_SOCKET) return false;
  return ::listen(fd, backlog) == 0;
}

size_t unsent_bytes_on_port(int port) {
  size_t unsent = 0;
  for (const char* table : {"/proc/net/tcp", "/proc/net/tcp6"}) {
    std::FILE* f = std::fopen(table, "r");
    if (f == nullptr) continue;
    char line[512];
    // Rows: "sl local_address rem_address st tx_queue:rx_queue …", addresses as HEXIP:HEXPORT.
    if (std::fgets(line, sizeof line, f) != nullptr) {  // the header
      while (std::fgets(line, sizeof line, f) != nullptr) {
        unsigned local_port = 0;
        unsigned long tx_queue = 0;
        if (std::sscanf(line, " %*d: %*[0-9A-Fa-f]:%x %*s %*x %lx", &local_port, &tx_queue) == 2 &&
            static_cast<int>(local_port) == port) {
          unsent += tx_queue;
        }
      }
    }
    std::fclose(f);
  }
  return unsent;
}

}  // namespace blendtile::server
