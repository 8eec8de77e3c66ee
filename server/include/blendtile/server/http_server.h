// cpp-httplib's Server with what its 0.11 lacks: whole-request deadlines (request_deadlines.h),
// connections held off the HTTP threads until a whole request is in (request_waiter.h), and a
// listen backlog above 5.
#pragma once

#include <httplib.h>
#include <sys/socket.h>

#include <cstddef>
#include <functional>
#include <memory>

#include "blendtile/server/request_deadlines.h"

namespace blendtile::server {

class RequestWaiter;
struct HeldConnection;

class HttpServer : public httplib::Server {
 public:
  HttpServer();
  ~HttpServer() override;

  // Connections served at once: the HTTP threads.
  void set_http_threads(size_t threads);
  // The header and body deadlines; the read, write and keep-alive timeouts are httplib's own.
  void set_request_deadlines(std::chrono::milliseconds header_timeout, int64_t min_body_rate);
  // Called (from another thread) for each connection cut off before its request reached an HTTP
  // thread, with the seconds since its request's header clock started.
  void set_cut_off_observer(std::function<void(double seconds)> observer);

  // For the handlers, on the thread serving the request. The pre-routing handler calls this once
  // the headers are read: the body deadline starts.
  static void headers_read();
  // True (in the logger) when the request was cut off at its deadline and answered with a 408.
  static bool request_timed_out();

  // cpp-httplib listens with a backlog of 5, compiled into Debian's library: a burst of new
  // connections past that waits for a SYN retransmit (1 s, then 3 s). listen() again on the bound
  // socket raises it. The socket is the one this server bound (httplib keeps it in a protected
  // member), never found by scanning descriptors. False before bind_to_port or when listen fails.
  bool raise_listen_backlog(int backlog = SOMAXCONN);

 private:
  class Queue;
  // Called by the accept loop (through Queue, on its own thread): hands the socket to the waiter.
  bool process_and_close_socket(socket_t sock) override;
  // On an HTTP thread: the connection's next request, whose bytes the waiter gathered (and the
  // ones after it that come whole at once); then the connection goes back to the waiter (kept
  // alive) or is closed.
  void serve(HeldConnection held);
  // After a response: reads up to a few milliseconds for the next request; true when it is whole
  // and needs no more reading, its bytes in `held`.
  bool next_request_is_here(HeldConnection& held) const;
  RequestDeadlines current_deadlines() const;

  size_t threads_ = 8;
  RequestDeadlines deadlines_;
  std::function<void(double)> cut_off_observer_;
  Queue* queue_ = nullptr;  // owned by httplib while listening
};

// Bytes written but not yet acknowledged by the peers, over this machine's (network namespace's)
// TCP connections whose local port is `port`, read from /proc/net/tcp and /proc/net/tcp6; 0 if
// neither can be read. A drain waits for it to reach 0 before the process exits: a container's
// network goes away with its last process, and what the kernel still held to send would be lost
// (a large map cut short by `docker stop`).
size_t unsent_bytes_on_port(int port);

}  // namespace blendtile::server
