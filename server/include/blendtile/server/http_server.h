// cpp-httplib's Server, able to raise the backlog of the socket it listens on.
#pragma once

#include <httplib.h>
#include <sys/socket.h>

namespace blendtile::server {

class HttpServer : public httplib::Server {
 public:
  // cpp-httplib listens with a backlog of 5, compiled into Debian's library: a burst of new
  // connections past that waits for a SYN retransmit (1 s, then 3 s). listen() again on the bound
  // socket raises it. The socket is the one this server bound (httplib keeps it in a protected
  // member), never found by scanning descriptors. False before bind_to_port or when listen fails.
  bool raise_listen_backlog(int backlog = SOMAXCONN);
};

}  // namespace blendtile::server
