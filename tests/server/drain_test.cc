// Drain: SIGTERM while responses are being generated and sent. Every response that started
// completes whole, requests in flight are answered, and the server exits 0.
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <thread>
#include <vector>

#include "server_process.h"
#include "test_util.h"

namespace blendtile {
namespace {

using Clock = std::chrono::steady_clock;

struct RawResponse {
  bool sent = false;      // the whole request went out
  bool started = false;   // a status line came back
  bool complete = false;  // and then exactly Content-Length bytes of body
  int status = 0;
  Clock::time_point done;
};

// One request on its own connection, read to the end: a truncated body is visible as such.
RawResponse fetch_raw(int port, const std::string& target) {
  RawResponse r;
  const int fd = test::connect_loopback(port);
  if (fd < 0) return r;
  const std::string request =
      "GET " + target + " HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n";
  r.sent = ::send(fd, request.data(), request.size(), MSG_NOSIGNAL) ==
           static_cast<ssize_t>(request.size());
  std::string reply;
  char buf[65536];
  for (ssize_t n; (n = recv(fd, buf, sizeof buf, 0)) > 0;)
    reply.append(buf, static_cast<size_t>(n));
  close(fd);
  r.done = Clock::now();
  if (reply.rfind("HTTP/1.1 ", 0) != 0) return r;
  r.started = true;
  r.status = std::stoi(reply.substr(9, 3));
  const size_t body_at = reply.find("\r\n\r\n");
  const size_t length_at = reply.find("Content-Length: ");
  if (body_at == std::string::npos || length_at == std::string::npos || length_at > body_at) {
    return r;
  }
  const size_t length = std::stoul(reply.substr(length_at + 16));
  r.complete = reply.size() - body_at - 4 == length;
  return r;
}

TEST(Drain, SigtermCompletesEveryResponseInFlight) {
  test::TempDir data;
  test::ServerProcess server({"--data-dir", data.path()});
  httplib::Client c = server.client();
  const std::string tile =
      test::post_tile(c, R"({"source":"perlin","width":128,"height":128,"variants":3})");
  ASSERT_FALSE(tile.empty());
  const int port = server.port();

  std::mutex mutex;
  std::vector<RawResponse> responses;
  std::atomic<bool> stopping{false};
  std::atomic<int> seed{0};
  auto client = [&] {
    for (int failures = 0; failures < 3;) {
      // New 1536x1536 maps take tens of ms to make and send: some are in flight at SIGTERM.
      RawResponse r = fetch_raw(
          port, tile + "/map?width=1536&height=1536&compression=1&seed=" + std::to_string(seed++));
      if (!r.started) ++failures;  // refused: the server has stopped listening
      std::lock_guard lock(mutex);
      responses.push_back(r);
      if (stopping && (!r.started || r.status == 503)) return;
    }
  };
  std::vector<std::thread> clients;
  for (int i = 0; i < 6; ++i) clients.emplace_back(client);
  std::this_thread::sleep_for(std::chrono::milliseconds(600));
  const auto term = Clock::now();
  stopping = true;
  const int exit_status = server.stop(SIGTERM);
  for (std::thread& t : clients) t.join();

  // Answers that start after SIGTERM are 503s (shutting down: a proxy retries them elsewhere).
  int before = 0, after = 0, shed = 0, truncated = 0;
  for (const RawResponse& r : responses) {
    if (!r.started) continue;
    if (!r.complete) ++truncated;
    EXPECT_TRUE(r.status == 200 || (r.status == 503 && r.done >= term)) << r.status;
    if (r.status == 503) {
      ++shed;
    } else {
      (r.done < term ? before : after) += 1;
    }
  }
  std::printf(
      "  SIGTERM under load: %d maps before, %d in flight completed after it, %d new"
      " requests shed with 503, %d truncated; exit %d\n",
      before, after, shed, truncated, exit_status);
  EXPECT_EQ(exit_status, 0) << server.output();
  EXPECT_EQ(truncated, 0);
  EXPECT_GT(before, 0);
  EXPECT_GT(after, 0) << "no response was in flight at SIGTERM";
}

}  // namespace
}  // namespace blendtile
