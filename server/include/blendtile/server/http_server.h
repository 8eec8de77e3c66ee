// cpp-httplib's Server, able to raise the backlog of the socket it listens on.
#pragma once

#include <httplib.h>
#include <sys/socket.h>

#include <cstddef>

namespace blendtile::server {

class HttpServer : public httplib::Server {
 public:
  // cpp-httplib listens with a backlog of 5, compiled into Debian's library: a burst of new
  // connections past that waits for a SYN retransmit (1 s, then 3 s). listen() again on the bound
  // socket raises it. The socket is the one this server bound (httplib keeps it in a protected
  // member), never found by scanning descriptors. False before bind_to_port or when listen fails.
  bool raise_listen_backlog(int backlog = SOMAXCONN);
};

// Bytes written but not yet acknowledged by the peers, over this machine's (network namespace's)
// TCP connections whose local port is `port`, read from /proc/net/tcp and /proc/net/tcp6; 0 if
// neither can be read. A drain waits for it to reach 0 before the process exits: a container's
// network goes away with its last process, and what the kernel still held to send would be lost
// (a large map cut short by `docker stop`).
size_t unsent_bytes_on_port(int port);

}  // namespace blendtile::server
