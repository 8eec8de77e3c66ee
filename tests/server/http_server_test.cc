#include "blendtile/server/http_server.h"

#include <gtest/gtest.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <unistd.h>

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

}  // namespace
}  // namespace blendtile::server
