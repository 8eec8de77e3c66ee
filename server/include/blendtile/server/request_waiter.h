// Holds new connections off the HTTP threads until their first request has arrived: its headers
// and, for a body of a known small length, that too. cpp-httplib gives each connection a thread
// of its pool from the accept on, so a few hundred clients that drip a request (more than
// --http-threads) would otherwise hold every thread and starve everyone else. One thread watches
// them all with epoll, only peeking at their bytes, and hands each over (`ready`) once it can be
// served at once, or cuts it off at its deadline with a 408 (request_deadlines.h). A connection
// that sends nothing is closed at the keep-alive timeout, as cpp-httplib does.
#pragma once

#include <sys/types.h>

#include <functional>
#include <mutex>
#include <thread>
#include <unordered_map>

#include "blendtile/server/request_deadlines.h"

namespace blendtile::server {

class RequestWaiter {
 public:
  using Ready = std::function<void(int sock, Clock::time_point accepted)>;
  using CutOff = std::function<void(double seconds)>;

  RequestWaiter(const RequestDeadlines& deadlines, Ready ready, CutOff cut_off);
  ~RequestWaiter();
  RequestWaiter(const RequestWaiter&) = delete;
  RequestWaiter& operator=(const RequestWaiter&) = delete;

  // A just-accepted connection: handed to `ready` at once if its request is already there,
  // otherwise watched. Never blocks.
  void admit(int sock);
  // Stops the thread and closes what it still watches.
  void stop();

 private:
  struct Watched {
    Clock::time_point accepted;
    Clock::time_point last_byte;
    Clock::time_point headers_done;  // when the headers were complete and a body awaited
    size_t received = 0;             // bytes seen (peeked) so far
    size_t header_bytes = 0;         // once the headers are complete
  };
  enum class Verdict { kWait, kReady, kClose };

  void run();
  // Peeks at the connection's bytes; kReady when its request can be served.
  Verdict examine(int sock, Watched& watched, Clock::time_point now);
  // kClose when the connection is past its deadline (a 408 written if anything came).
  Verdict check_deadline(int sock, const Watched& watched, Clock::time_point now);
  void forget(int sock);

  const RequestDeadlines& deadlines_;
  Ready ready_;
  CutOff cut_off_;
  int epoll_ = -1;
  int wake_ = -1;  // an eventfd that stop() writes
  std::mutex mutex_;
  std::unordered_map<int, Watched> watched_;
  std::thread thread_;
};

}  // namespace blendtile::server
