#include "blendtile/server/http_server.h"

#include <cstdio>

namespace blendtile::server {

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
