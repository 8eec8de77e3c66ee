#include "blendtile/server/server.h"

#include <fcntl.h>
#include <httplib.h>
#include <malloc.h>
#include <poll.h>
#include <pthread.h>
#include <signal.h>
#include <spdlog/sinks/base_sink.h>
#include <spdlog/spdlog.h>
#include <strings.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <thread>

#include "blendtile/api/http_api.h"
#include "blendtile/api/problem.h"
#include "blendtile/parallel.h"
#include "blendtile/server/http_server.h"
#include "blendtile/server/request_id.h"
#include "blendtile/server/request_metrics.h"
#include "blendtile/server/store.h"
#include "blendtile/server/tile_service.h"

namespace blendtile::server {
namespace {

using Clock = std::chrono::steady_clock;

// Set by the pre-routing handler; a request is served start to end on one thread.
thread_local Clock::time_point t_request_start;

// SIGTERM and SIGINT are turned into a byte on this pipe (the only async-signal-safe way out of a
// handler), which a watcher thread reads to stop the server. Works whichever thread the signal
// hits.
int g_signal_pipe[2] = {-1, -1};

extern "C" void on_stop_signal(int signal) {
  const unsigned char byte = static_cast<unsigned char>(signal);
  [[maybe_unused]] ssize_t n = ::write(g_signal_pipe[1], &byte, 1);
}

// Blocks the stop signals in this thread (and so in every thread it starts) and installs the
// handler; the watcher unblocks them for itself, so the kernel delivers them only there.
bool install_stop_signals() {
  if (::pipe2(g_signal_pipe, O_CLOEXEC) != 0) return false;
  sigset_t stop;
  sigemptyset(&stop);
  sigaddset(&stop, SIGTERM);
  sigaddset(&stop, SIGINT);
  pthread_sigmask(SIG_BLOCK, &stop, nullptr);
  struct sigaction action {};
  action.sa_handler = on_stop_signal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESTART;
  ::signal(SIGPIPE, SIG_IGN);
  return ::sigaction(SIGTERM, &action, nullptr) == 0 && ::sigaction(SIGINT, &action, nullptr) == 0;
}

// Lines to stdout through stdio's buffer, written out on flush(). spdlog's stdout sink flushes
// every line, a write(2) per request that was a tenth of a cached response's cost; access lines
// are flushed by the watcher every 200 ms instead (as nginx's `access_log ... flush=`), every
// other line at once.
class BufferedStdoutSink final : public spdlog::sinks::base_sink<std::mutex> {
 protected:
  void sink_it_(const spdlog::details::log_msg& msg) override {
    spdlog::memory_buf_t formatted;
    formatter_->format(msg, formatted);
    std::fwrite(formatted.data(), 1, formatted.size(), stdout);
  }
  void flush_() override { std::fflush(stdout); }
};

std::shared_ptr<spdlog::logger> make_logger() {
  static char buffer[64 << 10];
  std::setvbuf(stdout, buffer, _IOFBF, sizeof buffer);
  auto logger =
      std::make_shared<spdlog::logger>("blendtile", std::make_shared<BufferedStdoutSink>());
  logger->set_pattern("%v");  // lines are written whole, text or JSON
  return logger;
}

std::string iso_now() {
  const auto now = std::chrono::system_clock::now();
  const std::time_t t = std::chrono::system_clock::to_time_t(now);
  const auto ms =
      std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count() % 1000;
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[80];
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", tm.tm_year + 1900,
                tm.tm_mon + 1, tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec, static_cast<int>(ms));
  return buf;
}

// The first value of header `name`, or "-" when there is none or it is empty.
std::string_view header_or_dash(const httplib::Headers& headers, const char* name) {
  const auto it = headers.equal_range(name).first;
  if (it == headers.end() || it->first.size() != std::strlen(name) ||
      strcasecmp(it->first.c_str(), name) != 0 || it->second.empty()) {
    return "-";
  }
  return it->second;
}

class Log {
 public:
  Log(std::shared_ptr<spdlog::logger> logger, bool json)
      : logger_(std::move(logger)), json_(json) {}

  void info(const std::string& message) { line("info", message); }
  // A line written as it is in either format: the start-up line that scripts wait for.
  void plain(const std::string& message) {
    logger_->info(message);
    logger_->flush();
  }
  void warn(const std::string& message) { line("warn", message); }
  void error(const std::string& message) { line("error", message); }
  // Access lines wait in the buffer until this (or another line) writes them out.
  void flush() { logger_->flush(); }

  void access(const httplib::Request& req, const httplib::Response& res, int status, double ms) {
    const size_t bytes = res.content_length_ > 0 ? res.content_length_ : res.body.size();
    // Views, not copies: a text line is formatted on the stack, with no allocation of its own.
    const std::string_view cache = header_or_dash(res.headers, "X-Cache");
    // Refused before routing (414, 431): no id was given.
    const std::string_view id = header_or_dash(res.headers, "X-Request-Id");
    std::string_view target = req.target.empty() ? req.path : req.target;
    const bool cut = target.size() > 300;
    if (cut) target = target.substr(0, 300);
    if (json_) {
      std::string path;
      path.append(target).append(cut ? "…" : "");
      logger_->info(nlohmann::json{
          {"ts", iso_now()},
          {"level", "info"},
          {"method", req.method},
          {"path", path},
          {"status", status},
          {"bytes", bytes},
          {"ms", ms},
          {"cache", cache},
          {"request_id",
           id}}.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
    } else {
      char timing[32];
      std::snprintf(timing, sizeof timing, "%.2f", ms);
      logger_->info("{} {}{} {} {} bytes {} ms {} {}", req.method, target, cut ? "…" : "", status,
                    bytes, std::string_view(timing), cache, id);
    }
  }

 private:
  void line(const char* level, const std::string& message) {
    if (json_) {
      logger_->info(nlohmann::json{{"ts", iso_now()}, {"level", level}, {"msg", message}}.dump(
          -1, ' ', false, nlohmann::json::error_handler_t::replace));
    } else {
      logger_->info(message);
    }
    logger_->flush();
  }

  std::shared_ptr<spdlog::logger> logger_;
  bool json_;
};

}  // namespace

// glibc's allocator, tuned for a long-running server of many threads: a fixed mmap threshold, so
// large buffers (encoded maps, planes) go back to the system when freed instead of raising the
// threshold and fragmenting the heaps, and a few arenas rather than 8 per core. Under the soak
// load resident memory kept growing over the second half without this. The map encoder's scratch
// space (6 bytes a symbol of EncodeOptions::map_deflate_block_symbols, 384 KiB by default) is over
// this threshold, so it too goes back after each map: kept under it, the encoder's buffers were
// reused from the heap (fewer page faults) but fragmented the arenas, and the soak's resident
// memory grew 13 % over its second half.
void tune_allocator() {
  mallopt(M_MMAP_THRESHOLD, 256 * 1024);
  mallopt(M_ARENA_MAX, 4);
}

// glibc's per-thread caches (tcache: up to 7 freed chunks of each size to 1 KiB, some 240 KiB a
// thread at most) hold chunks that malloc_trim never returns and other threads never reuse. A
// thread frees what others allocated (a cache entry it evicts, a response another thread built),
// so each of the 256 HTTP threads fills its cache over minutes with ever rarer sizes: under the
// soak's mix they held some 11 MiB (malloc_stats' in-use bytes against heaptrack's live heap)
// and were the memory's slow creep over its second half (docs/design.md §4.3). Only a tunable read
// at start-up turns them off, so the process starts itself again with it; a GLIBC_TUNABLES that
// sets the count is kept.
void exec_with_allocator_tunables(char** argv) {
  constexpr std::string_view kTcacheCount = "glibc.malloc.tcache_count";
  const char* given = std::getenv("GLIBC_TUNABLES");
  const std::string before = given ? given : "";
  if (before.find(kTcacheCount) != std::string::npos) return;
  const std::string tunables =
      before + (before.empty() ? "" : ":") + std::string(kTcacheCount) + "=0";
  if (::setenv("GLIBC_TUNABLES", tunables.c_str(), 1) != 0) return;
  ::execv("/proc/self/exe", argv);
  // Not started again (no /proc): run on with the caches, and say so in the environment.
  if (given) {
    ::setenv("GLIBC_TUNABLES", before.c_str(), 1);
  } else {
    ::unsetenv("GLIBC_TUNABLES");
  }
}

int run_server(const ServerConfig& config) {
  tune_allocator();
  Log log(make_logger(), config.log_format == "json");

  if (!install_stop_signals()) {
    log.error("cannot install the signal handlers");
    return 1;
  }

  FileStore store(config.data_dir);
  static constexpr std::string_view kKinds[] = {"textures", "tiles"};
  Result<int> opened = store.open(kKinds);
  if (!opened.ok()) {
    log.error("cannot use the data directory " + config.data_dir + ": " +
              opened.status().message());
    return 1;
  }
  if (*opened > 0)
    log.info("removed " + std::to_string(*opened) + " unfinished file(s) of an earlier run");

  const int workers = config.generation_workers > 0
                          ? config.generation_workers
                          : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  // One budget: the generations admitted at once and the library's computing threads are the
  // same number, so N workers on N cores run N threads, not N per worker.
  set_thread_count(workers);
  set_codec_limits(config.max_source_pixels);
  // JPEG, TIFF and EXR need OpenImageIO's module, loaded on the first such request, so a server
  // of PNG alone never pays for its libraries. Without it (the slim image) the server is PNG
  // only: those requests get a 415 that says so.
  if (Status codecs = find_codec_module(); !codecs.ok()) {
    log.warn("PNG only, JPEG, TIFF and OpenEXR requests get 415: " + codecs.message());
  }
  RequestMetrics requests;
  ServiceOptions service_options;
  // The whole bound is --cache-mb: 15/32 each for planes and bodies, 1/16 for the records of
  // tiles and textures (which, outside it, filled 20 MiB more under a stream of new tiles).
  const size_t cache_bytes = static_cast<size_t>(config.cache_mb) << 20;
  service_options.processed_cache_bytes = cache_bytes / 32 * 15;
  service_options.response_cache_bytes = cache_bytes / 32 * 15;
  service_options.info_cache_bytes = cache_bytes / 16;
  service_options.max_source_pixels = config.max_source_pixels;
  service_options.generation_workers = workers;
  service_options.generation_queue = config.generation_queue;
  TileService service(store, service_options, &requests);

  HttpServer http;
  http.set_http_threads(static_cast<size_t>(std::max(4, config.http_threads)));
  http.set_request_deadlines(std::chrono::seconds(config.header_timeout_s), config.min_body_rate);
  http.set_tcp_nodelay(true);
  http.set_keep_alive_timeout(config.keep_alive_s);
  http.set_keep_alive_max_count(10000);
  http.set_read_timeout(config.read_timeout_s);
  http.set_write_timeout(config.write_timeout_s);
  // Requests between routing and their access line, which httplib writes after the body: what a
  // drain waits for. httplib's own stop() cuts bodies still being sent, so it comes last.
  std::atomic<int> in_flight{0};
  std::atomic<bool> draining{false};
  api::HitPath hit_path;
  http.set_pre_routing_handler([&](const httplib::Request& req, httplib::Response& res) {
    t_request_start = Clock::now();
    HttpServer::headers_read();
    ++in_flight;
    const std::string given = req.get_header_value("X-Request-Id");
    res.set_header("X-Request-Id", is_acceptable_request_id(given) ? given : new_request_id());
    if (!draining) {
      return hit_path(req, res) ? httplib::Server::HandlerResponse::Handled
                                : httplib::Server::HandlerResponse::Unhandled;
    }
    // Shutting down: new requests go elsewhere (a proxy retries them) while in-flight ones end.
    res.status = 503;
    res.set_header("Retry-After", "1");
    res.set_header("Connection", "close");
    res.set_content(api::problem_json(api::make_problem(503, "the server is shutting down")),
                    "application/problem+json");
    return httplib::Server::HandlerResponse::Handled;
  });
  http.set_logger([&](const httplib::Request& req, const httplib::Response& res) {
    if (res.has_header("X-Request-Id")) --in_flight;  // it was counted at routing
    const double seconds = std::chrono::duration<double>(Clock::now() - t_request_start).count();
    // Cut off at its deadline: httplib's own 400 never reached the client, the 408 did.
    const int status = HttpServer::request_timed_out() ? 408 : res.status;
    requests.observe(api::route_of(req.path), status, seconds);
    log.access(req, res, status, seconds * 1000.0);
  });
  // Connections cut off before their request was in: a line each, as nginx logs its 408s.
  http.set_cut_off_observer([&](double seconds) {
    httplib::Request req;
    req.method = "-";
    req.target = "-";
    httplib::Response res;
    log.access(req, res, 408, seconds * 1000.0);
  });

  api::ApiOptions api_options;
  api_options.max_body_bytes = static_cast<size_t>(config.max_body_mb) << 20;
  api_options.max_tile_side = config.max_tile_side;
  api_options.max_map_pixels = config.max_map_pixels;
  api_options.log_error = [&log](const std::string& m) { log.error(m); };
  hit_path = api::register_routes(http, service, api_options);

  int port = config.port;
  if (port == 0) {
    port = http.bind_to_any_port(config.host);
  } else if (!http.bind_to_port(config.host, port)) {
    port = -1;
  }
  if (port <= 0) {
    log.error("cannot listen on " + config.host + ":" + std::to_string(config.port));
    return 1;
  }
  if (!http.raise_listen_backlog()) log.info("kept cpp-httplib's listen backlog of 5");
  log.plain("listening on http://" + config.host + ":" + std::to_string(port));

  std::atomic<bool> listen_returned{false};
  std::thread watcher([&] {
    sigset_t stop;
    sigemptyset(&stop);
    sigaddset(&stop, SIGTERM);
    sigaddset(&stop, SIGINT);
    pthread_sigmask(SIG_UNBLOCK, &stop, nullptr);
    // poll with a timeout, not a bare read: a runtime that defers signals to the end of a call
    // (ThreadSanitizer does) still gets to run the handler.
    unsigned char signal = 0;
    pollfd pipe_in{g_signal_pipe[0], POLLIN, 0};
    for (int polls = 1;; ++polls) {
      if (::poll(&pipe_in, 1, 200) > 0 && ::read(g_signal_pipe[0], &signal, 1) == 1) break;
      log.flush();
      // Every second, the free pages inside the allocator's heaps go back to the system. Cache
      // entries come and go in every size, and the holes they leave between live ones are
      // otherwise kept resident: under the soak's mix that was 5–8 MiB more within 5 s, and the
      // memory crept up by some 5 % a minute.
      if (polls % 5 == 0) malloc_trim(0);
    }
    if (signal == 0) return;  // the server ended on its own
    log.info(std::string("received ") + (signal == SIGTERM ? "SIGTERM" : "SIGINT") +
             ", draining in-flight requests");
    // stop() does nothing until listen_after_bind() has started: a signal right after start-up
    // must wait for it, or the server would listen on forever.
    while (!http.is_running() && !listen_returned.load()) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    draining = true;
    // A response whose client vanished before its headers went out is never logged, so the wait
    // has a bound: the write timeout, which such a write would have hit anyway.
    const auto deadline = Clock::now() + std::chrono::seconds(config.write_timeout_s + 1);
    while (in_flight.load() > 0 && Clock::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    if (in_flight.load() > 0) {
      log.info(std::to_string(in_flight.load()) + " request(s) still in flight at the deadline");
    }
    // A response is done for the server once the kernel has it; it is done for the client once
    // the client has acknowledged it (see unsent_bytes_on_port), within the same deadline.
    while (unsent_bytes_on_port(port) > 0 && Clock::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    http.stop();
  });

  http.listen_after_bind();  // returns once stopped and drained
  listen_returned = true;
  const unsigned char done = 0;
  [[maybe_unused]] ssize_t n = ::write(g_signal_pipe[1], &done, 1);
  watcher.join();
  log.info("stopped");
  return 0;
}

}  // namespace blendtile::server
