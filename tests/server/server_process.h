// Starts the real blendtile-server binary on port 0 for end-to-end tests, and talks to it.
#pragma once

#include <gtest/gtest.h>
#include <httplib.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "blendtile/codec.h"

namespace blendtile::test {

// A TCP connection to 127.0.0.1:port, for tests that speak HTTP by hand; -1 if refused.
inline int connect_loopback(int port) {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    close(fd);
    return -1;
  }
  return fd;
}

// Creates a tile from a JSON recipe; returns its path ("/v1/tiles/ID"), or "" after a failure.
inline std::string post_tile(httplib::Client& c, const std::string& recipe) {
  auto made = c.Post("/v1/tiles", recipe, "application/json");
  const bool ok = made && made->status == 201;
  EXPECT_TRUE(ok) << (made ? made->body : "no answer");
  if (!ok) return "";
  const size_t at = made->body.find("\"id\":\"");
  return "/v1/tiles/" + made->body.substr(at + 6, 32);
}

class ServerProcess {
 public:
  // Starts the server with --port 0 and `args`; waits for its "listening on" line.
  explicit ServerProcess(const std::vector<std::string>& args) {
    // A server may close a connection while a client still sends (413 before the whole body).
    ::signal(SIGPIPE, SIG_IGN);
    start(args);
  }
  ~ServerProcess() { stop(SIGKILL); }

  void start(const std::vector<std::string>& args) {
    args_ = args;
    int out[2];
    EXPECT_EQ(pipe(out), 0);
    pid_ = fork();
    if (pid_ == 0) {
      dup2(out[1], 1);
      dup2(out[1], 2);
      close(out[0]);
      std::vector<std::string> all = {BLENDTILE_SERVER_PATH, "--port", "0"};
      all.insert(all.end(), args.begin(), args.end());
      std::vector<char*> argv;
      for (auto& a : all) argv.push_back(a.data());
      argv.push_back(nullptr);
      execv(argv[0], argv.data());
      _exit(127);
    }
    close(out[1]);
    fd_ = out[0];
    reader_ = std::thread([this] { read_output(); });
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    std::unique_lock lock(mutex_);
    while (port_ == 0 && !eof_ && std::chrono::steady_clock::now() < deadline) {
      lock.unlock();
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
      lock.lock();
    }
    ASSERT_NE(port_, 0) << "the server did not start:\n" << output_;
  }

  // Sends `signal` and waits up to 30 s for the exit; returns the exit status (128 + signal if
  // killed), or -1 if the server had to be killed because it did not stop.
  int stop(int signal = SIGTERM) {
    if (pid_ <= 0) return exit_status_;
    kill(pid_, signal);
    int status = 0;
    bool exited = false;
    for (int i = 0; i < 3000 && !exited; ++i) {
      exited = waitpid(pid_, &status, WNOHANG) == pid_;
      if (!exited) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    if (!exited) {
      kill(pid_, SIGKILL);
      waitpid(pid_, &status, 0);
    }
    pid_ = -1;
    if (reader_.joinable()) reader_.join();
    close(fd_);
    exit_status_ = !exited ? -1 : WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    return exit_status_;
  }

  // Kills and starts again with the same arguments (a new port).
  void restart(int signal = SIGKILL) {
    stop(signal);
    {
      std::lock_guard lock(mutex_);
      port_ = 0;
      eof_ = false;
      output_.clear();
    }
    start(args_);
  }

  int port() const { return port_; }
  pid_t pid() const { return pid_; }
  std::string url() const { return "http://127.0.0.1:" + std::to_string(port_); }
  httplib::Client client() const {
    httplib::Client c("127.0.0.1", port_);
    c.set_read_timeout(60);
    return c;
  }
  std::string output() {
    std::lock_guard lock(mutex_);
    return output_;
  }

 private:
  void read_output() {
    char buf[4096];
    for (;;) {
      const ssize_t n = read(fd_, buf, sizeof buf);
      std::lock_guard lock(mutex_);
      if (n <= 0) {
        eof_ = true;
        return;
      }
      output_.append(buf, static_cast<size_t>(n));
      static const std::regex listening("listening on http://127\\.0\\.0\\.1:([0-9]+)\n");
      std::smatch m;
      if (port_ == 0 && std::regex_search(output_, m, listening)) port_ = std::stoi(m[1]);
    }
  }

  std::vector<std::string> args_;
  pid_t pid_ = -1;
  int fd_ = -1;
  int exit_status_ = -1;
  std::thread reader_;
  std::mutex mutex_;
  std::string output_;
  std::atomic<int> port_{0};
  bool eof_ = false;
};

// A file's bytes as a string, and a response body decoded by the project's own decoder (an empty
// image, and a test failure, if it does not decode).
inline std::string file_text(const std::string& path) {
  Bytes b = *read_file(path);
  return std::string(b.begin(), b.end());
}

inline Image decode_body(const std::string& body) {
  Result<Image> img =
      decode_image(std::span(reinterpret_cast<const unsigned char*>(body.data()), body.size()));
  EXPECT_TRUE(img.ok()) << img.status().ToString();
  return img.ok() ? *img : Image();
}

}  // namespace blendtile::test
