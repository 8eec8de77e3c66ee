// Holds connections off the HTTP threads until a whole request has arrived: a new connection
// until its first request, a kept-alive one (given back after each response) until its next.
// cpp-httplib gives each connection a thread of its pool for as long as it is open, so a few
// hundred clients that drip a request (more than --http-threads) would otherwise hold every
// thread and starve everyone else. One thread watches them all with epoll and reads their bytes
// as they come: the headers, then the body (of a Content-Length up to the body limit, or chunked),
// and hands the connection over with those bytes (`ready`) once its request can be served at
// once, or cuts it off at its deadline with a 408 (request_deadlines.h). A connection that sends
// nothing is closed at the keep-alive timeout, as cpp-httplib does. The bytes held for requests
// still arriving are bounded as a whole: a connection that would pass the bound gets a 503.
#pragma once

#include <sys/types.h>

#include <atomic>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <unordered_map>

#include "blendtile/server/request_deadlines.h"

namespace blendtile::server {

// A connection between requests, as it passes between the waiter and an HTTP thread.
struct HeldConnection {
  int sock = -1;
  std::string bytes;        // received and not yet served: the next request, whole or begun
  Clock::time_point since;  // when its next request's header clock started
  size_t served = 0;        // requests answered on it so far
};

class RequestWaiter {
 public:
  using Ready = std::function<void(HeldConnection connection)>;
  using CutOff = std::function<void(double seconds)>;

  // `max_body_bytes`: a larger body is handed over at its headers, for the HTTP layer's 413.
  // `held_bytes_limit`: the bytes held for all the connections watched.
  RequestWaiter(const RequestDeadlines& deadlines, size_t max_body_bytes, size_t held_bytes_limit,
                Ready ready, CutOff cut_off);
  ~RequestWaiter();
  RequestWaiter(const RequestWaiter&) = delete;
  RequestWaiter& operator=(const RequestWaiter&) = delete;

  // A just-accepted connection: its header clock starts now. Never blocks.
  void admit(int sock);
  // A connection whose response was just written: idle up to the keep-alive timeout, then its
  // next request's header clock starts at its first byte (at once, for bytes already held).
  // May call `ready` at once, on the calling thread. Never blocks.
  void resume(HeldConnection connection);
  // Stops the thread and closes what it still watches, and what is resumed from now on.
  void stop();

  // The bytes held now, for the tests' and the metrics' sake.
  size_t held_bytes() const { return held_bytes_.load(); }

 private:
  struct Watched {
    HeldConnection connection;
    Clock::time_point idle_since;  // the accept or the previous response
    Clock::time_point last_byte;
    Clock::time_point headers_done;  // when the headers were complete and a body awaited
    bool header_clock = false;       // connection.since is set
    ArrivedRequest arrived;          // once the headers are complete
    ChunkScan chunks;
    // Answered and refused (refusal_of): what still comes is read and dropped until the peer
    // stops, so that closing does not reset the connection before the answer is read.
    bool lingering = false;
    Clock::time_point answered;
  };
  enum class Verdict { kWait, kReady, kClose };

  void run();
  void watch(Watched watched, Clock::time_point now);
  // Reads what has come; kReady when the request can be served, kClose when the connection is
  // done (its peer left before a request, or it was refused).
  Verdict examine(Watched& watched, Clock::time_point now);
  // What the bytes held say; kWait when more must come.
  Verdict judge(Watched& watched, Clock::time_point now);
  // kClose when the connection is past its deadline (a 408 written if anything came).
  Verdict check_deadline(const Watched& watched, Clock::time_point now);
  // Off the books: the connection leaves the waiter.
  void release(Watched& watched);
  // Reads and drops what a lingering connection sends; kClose at the end of its stream.
  Verdict drop_input(Watched& watched, Clock::time_point now);

  const RequestDeadlines& deadlines_;
  const size_t max_body_bytes_;
  const size_t held_bytes_limit_;
  Ready ready_;
  CutOff cut_off_;
  int epoll_ = -1;
  int wake_ = -1;  // an eventfd that stop() writes
  std::atomic<size_t> held_bytes_{0};
  std::mutex mutex_;
  bool stopped_ = false;
  std::unordered_map<int, Watched> watched_;
  std::thread thread_;
};

}  // namespace blendtile::server
