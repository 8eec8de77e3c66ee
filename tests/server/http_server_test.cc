#include "blendtile/server/http_server.h"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <unistd.h>

#include <vector>

namespace blendtile::server {
namespace {

// The backlog a listening socket was given: Linux reports it in tcpi_sacked.
int backlog_of(int fd) {
  tcp_info info{};
  socklen_t length = sizeof info;
  if (::getsockopt(fd, IPPROTO_TCP, TCP_INFO, &info, &length) != 0) return -1;
  return static_cast<int>(info.tcpi_sacked);
}

// A socket of someone else's listening on 127.0.0.2 at `port`, with a backlog of 3.
int listen_elsewhere(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(static_cast<uint16_t>(port));
  address.sin_addr.s_addr = htonl(0x7f000002);
  if (::bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0 ||
      ::listen(fd, 3) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

TEST(HttpServer, RaisesTheBacklogOfItsOwnSocketOnly) {
  HttpServer http;
  EXPECT_FALSE(http.raise_listen_backlog());  // nothing bound yet
  const int port = http.bind_to_any_port("127.0.0.1");
  ASSERT_GT(port, 0);
  // Another listener on the same port, at another address: not the server's to touch.
  const int foreign = listen_elsewhere(port);
  ASSERT_GE(foreign, 0);
  ASSERT_EQ(backlog_of(foreign), 3);
  ASSERT_TRUE(http.raise_listen_backlog(200));
  EXPECT_EQ(backlog_of(foreign), 3);
  // The server's socket: the one listening on 127.0.0.1:port among this process's descriptors.
  int own_backlog = -1;
  for (int fd = 0; fd < 1024; ++fd) {
    sockaddr_in address{};
    socklen_t length = sizeof address;
    if (fd == foreign || ::getsockname(fd, reinterpret_cast<sockaddr*>(&address), &length) != 0 ||
        address.sin_family != AF_INET || ntohs(address.sin_port) != port) {
      continue;
    }
    own_backlog = backlog_of(fd);
  }
  EXPECT_EQ(own_backlog, 200);
  ::close(foreign);
}

// A connection on loopback whose server side writes until the kernel takes no more, while the
// client reads nothing: those bytes are unsent for the server's port, and none once read.
TEST(HttpServer, CountsTheBytesItsPeersHaveNotAcknowledged) {
  const int listener = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::bind(listener, reinterpret_cast<sockaddr*>(&address), sizeof address), 0);
  ASSERT_EQ(::listen(listener, 1), 0);
  socklen_t length = sizeof address;
  ASSERT_EQ(::getsockname(listener, reinterpret_cast<sockaddr*>(&address), &length), 0);
  const int port = ntohs(address.sin_port);
  EXPECT_EQ(unsent_bytes_on_port(port), 0u);

  const int client = ::socket(AF_INET, SOCK_STREAM, 0);
  int small = 4096;  // a small receive window, so the sender's queue fills
  ASSERT_EQ(::setsockopt(client, SOL_SOCKET, SO_RCVBUF, &small, sizeof small), 0);
  ASSERT_EQ(::connect(client, reinterpret_cast<sockaddr*>(&address), sizeof address), 0);
  const int served = ::accept(listener, nullptr, nullptr);
  ASSERT_GE(served, 0);
  ::fcntl(served, F_SETFL, ::fcntl(served, F_GETFL) | O_NONBLOCK);
  std::vector<char> chunk(65536, 'x');
  size_t written = 0;
  for (ssize_t n; (n = ::write(served, chunk.data(), chunk.size())) > 0;) written += n;
  ASSERT_GT(written, 0u);
  const size_t unsent = unsent_bytes_on_port(port);
  EXPECT_GT(unsent, 0u);
  EXPECT_LE(unsent, written);

  size_t read = 0;
  while (read < written) {
    const ssize_t n = ::read(client, chunk.data(), chunk.size());
    ASSERT_GT(n, 0);
    read += n;
  }
  // The last acknowledgement may trail the last read by a moment.
  size_t left = unsent;
  for (int i = 0; i < 200 && (left = unsent_bytes_on_port(port)) > 0; ++i) ::usleep(5000);
  EXPECT_EQ(left, 0u);
  ::close(client);
  ::close(served);
  ::close(listener);
}

}  // namespace
}  // namespace blendtile::server
