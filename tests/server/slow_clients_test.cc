// Slow-drip clients (slowloris): hundreds of connections, more than --http-threads, that send a
// header line or a few body bytes each second. They are cut off at their deadline with a 408,
// and everyone else is answered at once all along.
#include <gtest/gtest.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <string>
#include <thread>
#include <vector>

#include "blendtile/server/request_deadlines.h"
#include "server_process.h"
#include "test_util.h"

namespace blendtile {
namespace {

using Clock = std::chrono::steady_clock;
using server::scan_request;

double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

struct Dripper {
  int fd = -1;
  Clock::time_point opened;
  double closed_after = -1;  // seconds, once the server closed it
  std::string received;
};

// Opens `count` connections that each send `opening`, then `drip` every second, until the
// server closes them or `limit` seconds pass.
std::vector<Dripper> drip(int port, int count, const std::string& opening, const std::string& drip,
                          double limit) {
  std::vector<Dripper> drippers(count);
  for (Dripper& d : drippers) {
    d.fd = test::connect_loopback(port);
    d.opened = Clock::now();
    EXPECT_GE(d.fd, 0);
    if (d.fd >= 0) ::send(d.fd, opening.data(), opening.size(), MSG_NOSIGNAL);
  }
  const Clock::time_point start = Clock::now();
  for (int tick = 1; seconds_since(start) < limit; ++tick) {
    const Clock::time_point next = start + std::chrono::seconds(tick);
    // Until the next drip, read what the server says; the end of the stream is the cut-off.
    while (Clock::now() < next) {
      std::vector<pollfd> open;
      for (const Dripper& d : drippers) {
        if (d.fd >= 0 && d.closed_after < 0) open.push_back({d.fd, POLLIN, 0});
      }
      if (open.empty()) return drippers;
      if (::poll(open.data(), open.size(), 50) <= 0) continue;
      for (const pollfd& p : open) {
        if (p.revents == 0) continue;
        Dripper& d = *std::find_if(drippers.begin(), drippers.end(),
                                   [&](const Dripper& x) { return x.fd == p.fd; });
        char buf[4096];
        const ssize_t n = ::recv(d.fd, buf, sizeof buf, MSG_DONTWAIT);
        if (n > 0) d.received.append(buf, static_cast<size_t>(n));
        if (n == 0 || (n < 0 && errno != EAGAIN)) d.closed_after = seconds_since(d.opened);
      }
    }
    for (Dripper& d : drippers) {
      if (d.fd >= 0 && d.closed_after < 0) ::send(d.fd, drip.data(), drip.size(), MSG_NOSIGNAL);
    }
  }
  return drippers;
}

// Drips from 400 connections beside a server of 32 HTTP threads, and asks for /healthz every
// 1.5 s meanwhile; returns the slowest answer's seconds.
void expect_cut_off_and_others_answered(const std::string& opening, const std::string& drip_bytes,
                                        double deadline) {
  test::TempDir data;
  test::ServerProcess server({"--data-dir", data.path(), "--http-threads", "32", "--header-timeout",
                              "3", "--min-body-rate", "1024"});
  std::atomic<bool> dripping{true};
  std::vector<double> answers;
  std::thread others([&] {
    while (dripping) {
      httplib::Client c = server.client();  // a new connection each time
      const Clock::time_point start = Clock::now();
      auto got = c.Get("/healthz");
      answers.push_back(got && got->status == 200 ? seconds_since(start) : 1e9);
      std::this_thread::sleep_for(std::chrono::milliseconds(1500));
    }
  });
  const std::vector<Dripper> drippers =
      drip(server.port(), 400, opening, drip_bytes, deadline + 4 * test::kTimeScale);
  dripping = false;
  others.join();

  int answered_408 = 0;
  double first = 1e9, last = 0;
  for (const Dripper& d : drippers) {
    ASSERT_GE(d.closed_after, 0) << "a dripper was never cut off";
    first = std::min(first, d.closed_after);
    last = std::max(last, d.closed_after);
    if (d.received.rfind("HTTP/1.1 408 ", 0) == 0 &&
        d.received.find("application/problem+json") != std::string::npos) {
      ++answered_408;
    }
    ::close(d.fd);
  }
  std::printf("  400 drippers cut off after %.2f-%.2f s, %d with a 408\n", first, last,
              answered_408);
  EXPECT_GE(first, deadline - 0.05);
  EXPECT_LE(last, deadline + 1.5 * test::kTimeScale);
  // A drip crossing the 408 on the wire can turn it into a reset; nearly all must see it.
  EXPECT_GE(answered_408, 390);
  ASSERT_GE(answers.size(), 3u);
  for (size_t i = 0; i < answers.size(); ++i) {
    EXPECT_LT(answers[i], 2.0) << "request " << i << " beside the drippers";
  }
  std::printf("  %zu other requests meanwhile, slowest %.3f s\n", answers.size(),
              *std::max_element(answers.begin(), answers.end()));
  EXPECT_EQ(server.client().Get("/healthz")->status, 200);
}

TEST(SlowClients, HeaderDrippersAreCutOffAtTheHeaderTimeout) {
  expect_cut_off_and_others_answered("GET /healthz HTTP/1.1\r\nHost: x\r\n", "X-Drip: 1\r\n", 3.0);
}

TEST(SlowClients, BodyTricklersAreCutOffAtTheMinimumRate) {
  // 200 bytes at 10 bytes/s: a grace of 3 s plus 1 s per 1024 bytes arrived.
  expect_cut_off_and_others_answered(
      "POST /v1/tiles HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n"
      "Content-Length: 200\r\n\r\n",
      "          ", 3.0);
}

// Reads from `fd` until the server closes it; what came, and after how long.
std::pair<std::string, double> read_to_end(int fd) {
  const Clock::time_point start = Clock::now();
  timeval wait{20, 0};
  setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &wait, sizeof wait);
  std::string got;
  char buf[4096];
  ssize_t n = 0;
  while ((n = ::recv(fd, buf, sizeof buf, 0)) > 0) got.append(buf, static_cast<size_t>(n));
  return {got, seconds_since(start)};
}

TEST(SlowClients, DeadlinesHoldOnAKeptAliveConnectionAndForALargeBody) {
  test::TempDir data;
  test::ServerProcess server({"--data-dir", data.path(), "--header-timeout", "2",
                              "--keep-alive-timeout", "5", "--read-timeout", "10"});
  {
    // A whole request, then the next one's headers a line a second: the header clock starts at
    // the second request's first byte, after an idle second that the keep-alive timeout allows.
    const int fd = test::connect_loopback(server.port());
    const std::string first = "GET /healthz HTTP/1.1\r\nHost: x\r\n\r\n";
    ::send(fd, first.data(), first.size(), MSG_NOSIGNAL);
    std::this_thread::sleep_for(std::chrono::milliseconds(1000));
    const Clock::time_point second = Clock::now();
    std::thread slow([fd] {
      const std::string lines[] = {"GET /healthz HTTP/1.1\r\n", "Host: x\r\n", "X-A: 1\r\n",
                                   "X-B: 1\r\n", "X-C: 1\r\n"};
      for (const std::string& line : lines) {
        if (::send(fd, line.data(), line.size(), MSG_NOSIGNAL) < 0) return;
        std::this_thread::sleep_for(std::chrono::milliseconds(900));
      }
    });
    auto [got, ignored] = read_to_end(fd);
    const double after = seconds_since(second);
    slow.join();
    ::close(fd);
    EXPECT_EQ(got.rfind("HTTP/1.1 200 OK", 0), 0u) << got;
    EXPECT_NE(got.find("HTTP/1.1 408 Request Timeout"), std::string::npos) << got;
    EXPECT_GE(after, 1.95);
    EXPECT_LT(after, 3.0 * test::kTimeScale);
    std::printf("  a kept-alive connection's second request cut off %.2f s after it began\n",
                after);
  }
  {
    // A body too large to wait for off the HTTP threads (100 kB), trickled: cut off on the
    // HTTP thread at the grace (2 s) plus 1 s per 1024 bytes.
    const int fd = test::connect_loopback(server.port());
    const std::string head =
        "POST /v1/textures HTTP/1.1\r\nHost: x\r\nContent-Type: image/png\r\n"
        "Content-Length: 100000\r\n\r\n";
    ::send(fd, head.data(), head.size(), MSG_NOSIGNAL);
    const Clock::time_point start = Clock::now();
    std::thread slow([fd] {
      const std::string bytes(500, 'x');
      for (int i = 0; i < 8; ++i) {
        if (::send(fd, bytes.data(), bytes.size(), MSG_NOSIGNAL) < 0) return;
        std::this_thread::sleep_for(std::chrono::milliseconds(1000));
      }
    });
    auto [got, ignored] = read_to_end(fd);
    const double after = seconds_since(start);
    slow.join();
    ::close(fd);
    EXPECT_EQ(got.rfind("HTTP/1.1 408 Request Timeout", 0), 0u) << got;
    // At 500 bytes/s the deadline t = 2 + 500·ceil(t)/1024 is passed at about 4 s.
    EXPECT_GE(after, 3.4);
    EXPECT_LT(after, 6.0 * test::kTimeScale);
    std::printf("  a 100 kB body at 500 bytes/s cut off after %.2f s\n", after);
  }
  // The 408s are in the access log.
  EXPECT_NE(server.output().find(" 408 "), std::string::npos);
}

TEST(SlowClients, ScanRequestFindsTheHeadersAndTheLength) {
  const std::string head = "POST /x HTTP/1.1\r\nHost: a\r\ncontent-LENGTH:  12 \r\n\r\n";
  auto arrived = scan_request(head + "0123");
  EXPECT_TRUE(arrived.headers_complete);
  EXPECT_EQ(arrived.header_bytes, head.size());
  EXPECT_EQ(arrived.whole_bytes, head.size() + 12);
  EXPECT_FALSE(scan_request(head.substr(0, head.size() - 1)).headers_complete);
  const std::string get = "GET / HTTP/1.1\r\n\r\n";
  EXPECT_EQ(scan_request(get).whole_bytes, get.size());
  // What the HTTP layer reads itself: chunked, 100-continue, a bad or repeated length.
  for (const char* header : {"Transfer-Encoding: chunked", "Expect: 100-continue",
                             "Content-Length: 1x", "Content-Length: 1\r\nContent-Length: 1"}) {
    const auto other = scan_request(std::string("POST / HTTP/1.1\r\n") + header + "\r\n\r\n");
    EXPECT_TRUE(other.headers_complete) << header;
    EXPECT_EQ(other.whole_bytes, 0u) << header;
  }
}

}  // namespace
}  // namespace blendtile
