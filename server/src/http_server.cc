#include "blendtile/server/http_server.h"

namespace blendtile::server {

bool HttpServer::raise_listen_backlog(int backlog) {
  const socket_t fd = svr_sock_;
  if (fd == INVALID_SOCKET) return false;
  return ::listen(fd, backlog) == 0;
}

}  // namespace blendtile::server
