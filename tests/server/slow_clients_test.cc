// Slow-drip clients (slowloris): hundreds of connections, more than --http-threads, that send a
// header line or a few body bytes each second, on a new connection or after a first response on
// a kept-alive one, with a small or large length or chunked. They are cut off at their deadline
// with a 408, and everyone else is answered at once all along.
#include <gtest/gtest.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <optional>
#include <random>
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
// 1.5 s meanwhile: each must be answered within 2 s, and each dripper cut off with a 408 at the
// deadline. `answered_first`: the opening holds a whole request before the dripped one, whose
// 200 comes before the 408.
void expect_cut_off_and_others_answered(const std::string& opening, const std::string& drip_bytes,
                                        double deadline, bool answered_first = false) {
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
    // Where the 408 must start: at once, or after the first request's 200.
    size_t at = 0;
    if (answered_first) {
      at = d.received.rfind("HTTP/1.1 200 OK", 0) == 0 ? d.received.find("HTTP/1.1 408 ")
                                                       : std::string::npos;
    }
    if (at != std::string::npos && d.received.compare(at, 13, "HTTP/1.1 408 ") == 0 &&
        d.received.find("application/problem+json", at) != std::string::npos) {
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

const char kFirstRequest[] = "GET /healthz HTTP/1.1\r\nHost: x\r\n\r\n";
const char kPostHead[] = "POST /v1/tiles HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n";

TEST(SlowClients, HeaderDrippersAreCutOffAtTheHeaderTimeout) {
  expect_cut_off_and_others_answered("GET /healthz HTTP/1.1\r\nHost: x\r\n", "X-Drip: 1\r\n", 3.0);
}

TEST(SlowClients, BodyTricklersAreCutOffAtTheMinimumRate) {
  // 200 bytes at 10 bytes/s: a grace of 3 s plus 1 s per 1024 bytes arrived.
  expect_cut_off_and_others_answered(std::string(kPostHead) + "Content-Length: 200\r\n\r\n",
                                     "          ", 3.0);
}

// The same on a kept-alive connection: its second request, sent right after the first (the
// header clock starts as the first response is written), drips its headers.
TEST(SlowClients, SecondRequestHeaderDrippersAreCutOffAtTheHeaderTimeout) {
  expect_cut_off_and_others_answered(std::string(kFirstRequest) + "GET /healthz HTTP/1.1\r\n",
                                     "X-Drip: 1\r\n", 3.0, true);
}

TEST(SlowClients, SecondRequestBodyTricklersAreCutOffAtTheMinimumRate) {
  expect_cut_off_and_others_answered(
      std::string(kFirstRequest) + kPostHead + "Content-Length: 200\r\n\r\n", "          ", 3.0,
      true);
}

// A body larger than one read (1 MB, under --max-body-mb) and a chunked one, at 10 bytes/s.
TEST(SlowClients, LargeBodyTricklersAreCutOffAtTheMinimumRate) {
  expect_cut_off_and_others_answered(std::string(kPostHead) + "Content-Length: 1000000\r\n\r\n",
                                     "          ", 3.0);
}

TEST(SlowClients, ChunkedBodyTricklersAreCutOffAtTheMinimumRate) {
  expect_cut_off_and_others_answered(std::string(kPostHead) + "Transfer-Encoding: chunked\r\n\r\n",
                                     "3\r\n   \r\n", 3.0);
}

// Reads from `fd` until the server closes it; what came, and after how long.
// Bodies the HTTP layer would read on one of its threads to their declared end or to the end of
// the stream, however slowly they come: no length on a POST, a length over --max-body-mb, a
// coding other than chunked. More of them than HTTP threads, each trickling a byte a second, are
// answered with their 4xx at their headers, and everyone else all along.
TEST(SlowClients, UnframedAndOverLongBodiesAreRefusedAtTheirHeaders) {
  test::TempDir data;
  test::ServerProcess server({"--data-dir", data.path(), "--http-threads", "4", "--header-timeout",
                              "10", "--max-body-mb", "1"});
  const std::pair<std::string, std::string> cases[] = {
      {std::string(kPostHead) + "\r\n", "HTTP/1.1 411 "},
      {std::string(kPostHead) + "Content-Length: 100000000\r\n\r\n", "HTTP/1.1 413 "},
      {std::string(kPostHead) + "Expect: 100-continue\r\nContent-Length: 100000000\r\n\r\n",
       "HTTP/1.1 413 "},
      {std::string(kPostHead) + "Transfer-Encoding: gzip, chunked\r\n\r\n", "HTTP/1.1 400 "},
  };
  for (const auto& [opening, status] : cases) {
    std::atomic<bool> dripping{true};
    std::vector<double> answers;
    std::thread others([&] {
      do {  // at least once, however soon the drippers are answered
        httplib::Client c = server.client();
        const Clock::time_point start = Clock::now();
        auto got = c.Get("/healthz");
        answers.push_back(got && got->status == 200 ? seconds_since(start) : 1e9);
        std::this_thread::sleep_for(std::chrono::milliseconds(500));
      } while (dripping);
    });
    const std::vector<Dripper> drippers = drip(server.port(), 16, opening, "x", 6);
    dripping = false;
    others.join();
    for (const Dripper& d : drippers) {
      EXPECT_GE(d.closed_after, 0) << status << "a dripper was never answered";
      EXPECT_LT(d.closed_after, 1.5 * test::kTimeScale) << status;
      EXPECT_EQ(d.received.rfind(status, 0), 0u) << d.received;
      EXPECT_NE(d.received.find("application/problem+json"), std::string::npos) << d.received;
      ::close(d.fd);
    }
    ASSERT_FALSE(answers.empty());
    for (double a : answers) EXPECT_LT(a, 2.0) << status << "a request beside the drippers";
  }
  // A POST of an empty body says so, and goes through.
  auto empty = server.client().Post("/v1/tiles", "", "application/json");
  ASSERT_TRUE(empty);
  EXPECT_EQ(empty->status / 100, 4) << empty->body;
  EXPECT_NE(empty->status, 411);
}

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
    // A body of 100 kB, more than one read, trickled: cut off at the grace (2 s) plus 1 s per
    // 1024 bytes.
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

// Sends `request` whole on a new connection and reads until the server closes it.
std::string exchange(int port, const std::string& request) {
  const int fd = test::connect_loopback(port);
  ::send(fd, request.data(), request.size(), MSG_NOSIGNAL);
  std::string got = read_to_end(fd).first;
  ::close(fd);
  return got;
}

// What follows the status line of each response in `got`: the responses, without their Date.
std::vector<std::string> responses_of(const std::string& got) {
  std::vector<std::string> responses;
  for (size_t at = got.find("HTTP/1.1 "); at != std::string::npos;) {
    const size_t next = got.find("HTTP/1.1 ", at + 1);
    std::string response = got.substr(at, next - at);
    const size_t date = response.find("\r\nDate: ");
    if (date != std::string::npos) response.erase(date, response.find("\r\n", date + 2) - date);
    const size_t id = response.find("\r\nX-Request-Id: ");
    if (id != std::string::npos) response.erase(id, response.find("\r\n", id + 2) - id);
    responses.push_back(response);
    at = next;
  }
  return responses;
}

TEST(SlowClients, PipelinedChunkedAndContinuedRequestsAreAnsweredAsPlainOnes) {
  test::TempDir data;
  test::ServerProcess server({"--data-dir", data.path(), "--header-timeout", "2"});
  const std::string json = "{\"source\": {\"kind\": \"noise\"}, \"side\": 0}";
  const std::string plain = std::string(kPostHead) +
                            "Content-Length: " + std::to_string(json.size()) +
                            "\r\nConnection: close\r\n\r\n" + json;
  const std::vector<std::string> expected = responses_of(exchange(server.port(), plain));
  ASSERT_EQ(expected.size(), 1u);
  EXPECT_EQ(expected[0].rfind("HTTP/1.1 4", 0), 0u) << expected[0];

  // Chunked, in chunks of 5 bytes, with an extension (cpp-httplib 0.11 refuses trailers).
  std::string chunked =
      std::string(kPostHead) + "Transfer-Encoding: chunked\r\nConnection: close\r\n\r\n";
  for (size_t at = 0; at < json.size(); at += 5) {
    const std::string part = json.substr(at, 5);
    chunked += std::to_string(part.size()) + ";x=y\r\n" + part + "\r\n";
  }
  chunked += "0\r\n\r\n";
  EXPECT_EQ(responses_of(exchange(server.port(), chunked)), expected);

  // Expect: 100-continue: one 100 Continue, whose body may come before it or after.
  const std::string continued =
      std::string(kPostHead) +
      "Expect: 100-continue\r\nContent-Length: " + std::to_string(json.size()) +
      "\r\nConnection: close\r\n\r\n";
  {
    const int fd = test::connect_loopback(server.port());
    ::send(fd, continued.data(), continued.size(), MSG_NOSIGNAL);
    char buf[64] = {};
    const ssize_t n = ::recv(fd, buf, sizeof buf - 1, 0);
    EXPECT_EQ(std::string(buf, n > 0 ? n : 0), "HTTP/1.1 100 Continue\r\n\r\n");
    ::send(fd, json.data(), json.size(), MSG_NOSIGNAL);
    EXPECT_EQ(responses_of(read_to_end(fd).first), expected);
    ::close(fd);
  }

  // Three requests in one write on a kept-alive connection: three answers, in order.
  const std::string keep =
      std::string(kPostHead) + "Content-Length: " + std::to_string(json.size()) + "\r\n\r\n" + json;
  const std::vector<std::string> got = responses_of(
      exchange(server.port(), keep + "GET /healthz HTTP/1.1\r\nHost: x\r\n\r\n" + chunked));
  ASSERT_EQ(got.size(), 3u);
  EXPECT_EQ(got[0].substr(0, got[0].find("\r\n")), expected[0].substr(0, expected[0].find("\r\n")));
  EXPECT_EQ(got[1].rfind("HTTP/1.1 200 OK", 0), 0u) << got[1];
  EXPECT_EQ(got[2], expected[0]);
}

// Bodies held before their request is served are bounded as a whole (64 MiB here, at least): a
// client past the bound is refused with a 503, and the server answers everyone else as before.
TEST(SlowClients, HeldBodiesAreBoundedAsAWhole) {
  test::TempDir data;
  test::ServerProcess server({"--data-dir", data.path(), "--max-body-mb", "1"});
  const std::string head =
      "POST /v1/textures HTTP/1.1\r\nHost: x\r\nContent-Type: image/png\r\n"
      "Content-Length: 1000000\r\n\r\n";
  const std::string most(1000000 - 100, ' ');
  std::vector<int> fds;
  int refused = 0;
  for (int i = 0; i < 75; ++i) {
    const int fd = test::connect_loopback(server.port());
    ::send(fd, head.data(), head.size(), MSG_NOSIGNAL);
    ::send(fd, most.data(), most.size(), MSG_NOSIGNAL);
    fds.push_back(fd);
  }
  // The answers: a refusal, or nothing while the last 100 bytes are awaited. Until every upload
  // is in: at least 8 refusals (64 MiB holds at most 67 of them), then a second without another.
  std::vector<std::string> got(fds.size());
  std::vector<bool> ended(fds.size(), false);
  const Clock::time_point start = Clock::now();
  Clock::time_point last_refusal = start;
  while (seconds_since(start) < 10.0 && (refused < 8 || seconds_since(last_refusal) < 1.0)) {
    std::vector<pollfd> open;
    for (size_t i = 0; i < fds.size(); ++i) {
      if (!ended[i]) open.push_back({fds[i], POLLIN, 0});
    }
    if (::poll(open.data(), open.size(), 100) <= 0) continue;
    for (const pollfd& p : open) {
      if (p.revents == 0) continue;
      const size_t i = std::find(fds.begin(), fds.end(), p.fd) - fds.begin();
      char buf[4096];
      const ssize_t n = ::recv(p.fd, buf, sizeof buf, MSG_DONTWAIT);
      if (n > 0) got[i].append(buf, static_cast<size_t>(n));
      if (n == 0 || (n < 0 && errno != EAGAIN)) {
        ended[i] = true;
        refused += got[i].rfind("HTTP/1.1 503 ", 0) == 0;
        last_refusal = Clock::now();
      }
    }
  }
  for (size_t i = 0; i < fds.size(); ++i) {
    if (got[i].empty()) {
      // Held whole but for its last bytes: answered once they come (spaces are no image).
      const std::string rest(100, ' ');
      ::send(fds[i], rest.data(), rest.size(), MSG_NOSIGNAL);
      timeval wait{10, 0};
      setsockopt(fds[i], SOL_SOCKET, SO_RCVTIMEO, &wait, sizeof wait);
      char buf[64] = {};
      const ssize_t n = ::recv(fds[i], buf, sizeof buf - 1, 0);
      const std::string answer(buf, n > 0 ? n : 0);
      EXPECT_TRUE(answer.rfind("HTTP/1.1 4", 0) == 0 && answer.rfind("HTTP/1.1 408", 0) != 0 &&
                  answer.rfind("HTTP/1.1 413", 0) != 0)
          << answer;
      continue;
    }
    EXPECT_EQ(got[i].rfind("HTTP/1.1 503 ", 0), 0u) << got[i];
    EXPECT_NE(got[i].find("application/problem+json"), std::string::npos) << got[i];
    EXPECT_NE(got[i].find("Retry-After: 1"), std::string::npos) << got[i];
  }
  std::printf("  %d of 75 uploads of 1 MB at once refused\n", refused);
  EXPECT_GE(refused, 8);
  EXPECT_LE(refused, 10);  // and not many more
  EXPECT_EQ(server.client().Get("/healthz")->status, 200);
  for (int fd : fds) ::close(fd);
}

TEST(SlowClients, ScanRequestFindsTheHeadersAndTheLength) {
  using Body = server::ArrivedRequest::Body;
  const std::string head = "POST /x HTTP/1.1\r\nHost: a\r\ncontent-LENGTH:  12 \r\n\r\n";
  auto arrived = scan_request(head + "0123");
  EXPECT_TRUE(arrived.headers_complete);
  EXPECT_EQ(arrived.header_bytes, head.size());
  EXPECT_EQ(arrived.body, Body::kLength);
  EXPECT_EQ(arrived.content_length, 12u);
  EXPECT_FALSE(scan_request(head.substr(0, head.size() - 1)).headers_complete);
  EXPECT_EQ(scan_request("GET / HTTP/1.1\r\n\r\n").body, Body::kNone);
  EXPECT_EQ(scan_request("POST / HTTP/1.1\r\nTransfer-Encoding: Chunked\r\n\r\n").body,
            Body::kChunked);
  // What the HTTP layer judges itself: another coding, a bad, repeated or ambiguous length.
  for (const char* header : {"Transfer-Encoding: gzip, chunked", "Content-Length: 1x",
                             "Content-Length: 1\r\nContent-Length: 1",
                             "Content-Length: 1\r\nTransfer-Encoding: chunked"}) {
    const auto other = scan_request(std::string("POST / HTTP/1.1\r\n") + header + "\r\n\r\n");
    EXPECT_TRUE(other.headers_complete) << header;
    EXPECT_EQ(other.body, Body::kOther) << header;
  }
  const std::string expect = "Expect: 100-Continue\r\n";
  const std::string continued = "POST / HTTP/1.1\r\nHost: a\r\n" + expect + "\r\n";
  const auto with_expect = scan_request(continued);
  EXPECT_EQ(continued.substr(with_expect.expect_at, with_expect.expect_bytes), expect);
}

// A plain reading of a chunked body, to check the incremental scan against: the data, or
// nothing when the body is incomplete or malformed.
std::optional<std::string> dechunk(const std::string& body, size_t& end) {
  std::string data;
  size_t at = 0;
  for (;;) {
    const size_t eol = body.find("\r\n", at);
    if (eol == std::string::npos) return std::nullopt;
    const size_t size = std::stoul(body.substr(at, eol - at), nullptr, 16);
    at = eol + 2;
    if (size == 0) break;
    if (body.size() < at + size + 2) return std::nullopt;
    data += body.substr(at, size);
    at += size + 2;
  }
  const size_t blank = body.find("\r\n\r\n", at - 2);
  if (blank == std::string::npos) return std::nullopt;
  end = blank + 4;
  return data;
}

TEST(SlowClients, ScanChunksFollowsABodyArrivingAByteAtATime) {
  using State = server::ChunkScan::State;
  std::mt19937 random(7);
  for (int round = 0; round < 20; ++round) {
    std::string body, data;
    for (int chunk = 0; chunk < 6; ++chunk) {
      const std::string part(random() % 40 + 1, static_cast<char>('a' + chunk));
      char size[16];
      std::snprintf(size, sizeof size, "%zx", part.size());
      body += std::string(size) + "\r\n" + part + "\r\n";
      data += part;
    }
    body += round % 2 == 0 ? "0\r\n\r\n" : "0\r\nX-T: 1\r\n\r\n";
    size_t end = 0;
    ASSERT_EQ(dechunk(body, end), data);
    ASSERT_EQ(end, body.size());
    server::ChunkScan scan;
    for (size_t arrived = 1; arrived <= body.size(); ++arrived) {
      server::scan_chunks(std::string_view(body).substr(0, arrived), 1 << 20, scan);
      size_t ignored = 0;
      const bool whole = dechunk(body.substr(0, arrived), ignored).has_value();
      ASSERT_EQ(scan.state, whole ? State::kDone : State::kMore) << arrived;
    }
    EXPECT_EQ(scan.at, body.size());
    EXPECT_EQ(scan.data_bytes, data.size());
  }
  server::ChunkScan bad;
  server::scan_chunks("zz\r\n", 100, bad);
  EXPECT_EQ(bad.state, State::kBad);
  server::ChunkScan large;
  server::scan_chunks("65\r\n", 100, large);
  EXPECT_EQ(large.state, State::kTooLarge);
  server::ChunkScan unframed;
  server::scan_chunks("3\r\nabcd\r\n", 100, unframed);
  EXPECT_EQ(unframed.state, State::kBad);
}

}  // namespace
}  // namespace blendtile
