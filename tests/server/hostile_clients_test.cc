// Clients that mean harm or are broken: decompression bombs, connections that stall half-way
// through a request. The server must refuse or outlast them and keep answering everyone else.
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <string>
#include <vector>

#include "server_process.h"
#include "test_util.h"

namespace blendtile {
namespace {

TEST(HostileClients, BombsOfEveryFormatAreRefusedBeforeAnyPixelBuffer) {
  test::TempDir data;
  test::ServerProcess server({"--data-dir", data.path()});
  httplib::Client c = server.client();
  ASSERT_EQ(c.Get("/healthz")->status, 200);
  // A real JPEG first: it loads the OpenImageIO module, whose libraries are not what is measured.
  const Result<Bytes> jpeg = read_file(test::testdata_dir() + "/rocket.jpg");
  ASSERT_TRUE(jpeg.ok());
  ASSERT_EQ(c.Post("/v1/textures", std::string(jpeg->begin(), jpeg->end()), "image/jpeg")->status,
            201);
  const int64_t before = test::peak_resident_bytes(server.pid());
  struct Kind {
    Format format;
    const char* type;
  };
  for (const Kind& kind : {Kind{Format::kPng, "image/png"}, Kind{Format::kTiff, "image/tiff"},
                           Kind{Format::kJpeg, "image/jpeg"}, Kind{Format::kExr, "image/x-exr"}}) {
    // 60000² is 3.6 G pixels: 14 GB as the float image a decode would make.
    const Bytes bomb = test::image_declaring(kind.format, 60000, 60000);
    const std::string body(bomb.begin(), bomb.end());
    auto uploaded = c.Post("/v1/textures", body, kind.type);
    ASSERT_TRUE(uploaded);
    EXPECT_TRUE(uploaded->status == 413 || uploaded->status == 422)
        << format_name(kind.format) << ": " << uploaded->status << " " << uploaded->body;
    httplib::MultipartFormDataItems form = {{"image", body, "bomb", kind.type},
                                            {"recipe", R"({"width":64,"height":64})", "", ""}};
    auto created = c.Post("/v1/tiles", form);
    ASSERT_TRUE(created);
    EXPECT_TRUE(created->status == 413 || created->status == 422)
        << format_name(kind.format) << " in a form: " << created->status << " " << created->body;
  }
  const int64_t growth = test::peak_resident_bytes(server.pid()) - before;
  std::printf("  4 bombs declaring 60000x60000, each uploaded twice: peak RSS grew %.1f MiB\n",
              growth / 1048576.0);
  EXPECT_LT(growth, int64_t{32} << 20);
  EXPECT_EQ(c.Get("/healthz")->status, 200);
}

TEST(HostileClients, StalledConnectionsDoNotStarveOthers) {
  test::TempDir data;
  test::ServerProcess server({"--data-dir", data.path()});
  // 64 connections that send half a request line and headers, then nothing. Opening them is
  // itself a burst the listen backlog must absorb (at 5, some would wait for a SYN retransmit).
  std::vector<int> stalled;
  const auto burst = std::chrono::steady_clock::now();
  for (int i = 0; i < 64; ++i) {
    const int fd = test::connect_loopback(server.port());
    ASSERT_GE(fd, 0);
    const std::string half = "GET /v1/tiles/" + std::string(32, 'a') + " HTTP/1.1\r\nHost: x\r\nX-";
    ::send(fd, half.data(), half.size(), MSG_NOSIGNAL);
    stalled.push_back(fd);
  }
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - burst).count(), 0.9)
      << "64 connections took a SYN retransmit to open";
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  // Everyone else is still answered, at once.
  httplib::Client c = server.client();
  for (int i = 0; i < 5; ++i) {
    const auto start = std::chrono::steady_clock::now();
    auto made =
        c.Post("/v1/tiles",
               R"({"source":"perlin","width":64,"height":64,"seed":)" + std::to_string(i) + "}",
               "application/json");
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    ASSERT_TRUE(made) << "no answer beside 64 stalled connections";
    EXPECT_EQ(made->status, 201);
    EXPECT_LT(seconds, 2.0 * test::kTimeScale)
        << "request " << i << " waited behind the stalled connections";
    std::printf("  request %d beside 64 stalled connections: %.3f s\n", i, seconds);
  }
  for (int fd : stalled) close(fd);
}

TEST(HostileClients, AStalledRequestIsCutOffAtTheReadTimeout) {
  test::TempDir data;
  test::ServerProcess server({"--data-dir", data.path(), "--read-timeout", "1"});
  const int fd = test::connect_loopback(server.port());
  ASSERT_GE(fd, 0);
  const std::string half = "POST /v1/tiles HTTP/1.1\r\nHost: x\r\nContent-Le";
  ::send(fd, half.data(), half.size(), MSG_NOSIGNAL);
  const auto start = std::chrono::steady_clock::now();
  // The server gives up on the request and closes: recv sees the end within a few seconds.
  char buf[512];
  timeval wait{10, 0};
  setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &wait, sizeof wait);
  ssize_t n = 0;
  while ((n = recv(fd, buf, sizeof buf, 0)) > 0) {
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(n, 0) << "the connection was not closed by the server";
  EXPECT_LT(seconds, 5.0 * test::kTimeScale);
  std::printf("  a request stalled in its headers was cut off after %.1f s\n", seconds);
  close(fd);
}

}  // namespace
}  // namespace blendtile
