#include "blendtile/server/store.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <random>

namespace blendtile::server {
namespace {

namespace fs = std::filesystem;

constexpr std::string_view kTempSuffix = ".tmp";

bool is_kind(std::string_view kind) {
  if (kind.empty()) return false;
  for (char c : kind) {
    if (c < 'a' || c > 'z') return false;
  }
  return true;
}

Status check_names(std::string_view kind, std::string_view name) {
  if (!is_kind(kind) || !is_store_name(name)) {
    return Status::InvalidArgument("id", "not a valid stored name");
  }
  return Status::Ok();
}

// A full disk or quota is its own failure (507): waiting will not help, freeing space will.
Status io_error(const std::string& what) {
  const int error = errno;
  std::string message = what + ": " + std::strerror(error);
  if (error == ENOSPC || error == EDQUOT) return Status::NoSpace(std::move(message));
  return Status::IoError(std::move(message));
}

// Temporary names must not collide between replicas sharing the directory; in containers every
// replica may be pid 1, so the name carries a random token drawn once per process.
const std::string& process_token() {
  static const std::string token = [] {
    std::random_device device;
    const uint64_t value = (uint64_t{device()} << 32) ^ device();
    char buf[17];
    std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(value));
    return std::string(buf);
  }();
  return token;
}

// A leftover temporary file is one no live writer holds: writers keep an exclusive flock on it
// until it is renamed or removed, and the kernel drops the lock when a writer dies.
bool remove_if_abandoned(const fs::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  const bool abandoned = ::flock(fd, LOCK_EX | LOCK_NB) == 0;
  if (abandoned) ::unlink(path.c_str());
  ::close(fd);
  return abandoned;
}

Status fsync_path(const std::string& path, int flags) {
  const int fd = ::open(path.c_str(), flags | O_CLOEXEC);
  if (fd < 0) return io_error("cannot open " + path);
  const int rc = ::fsync(fd);
  ::close(fd);
  if (rc != 0) return io_error("cannot fsync " + path);
  return Status::Ok();
}

}  // namespace

bool is_store_name(std::string_view name) {
  if (name.empty() || name.size() > 80) return false;
  const size_t dot = name.find('.');
  const std::string_view stem = name.substr(0, dot);
  if (stem.empty()) return false;
  for (char c : stem) {
    if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'))) return false;
  }
  if (dot == std::string_view::npos) return true;
  const std::string_view ext = name.substr(dot + 1);
  if (ext.empty()) return false;
  for (char c : ext) {
    if (c < 'a' || c > 'z') return false;
  }
  return true;
}

Result<int> FileStore::open(std::span<const std::string_view> kinds) {
  int removed = 0;
  std::error_code ec;
  for (std::string_view kind : kinds) {
    const fs::path folder = fs::path(dir_) / kind;
    fs::create_directories(folder, ec);
    if (ec) return Status::IoError("cannot create " + folder.string() + ": " + ec.message());
    for (const auto& entry : fs::directory_iterator(folder, ec)) {
      const std::string name = entry.path().filename().string();
      if (name.size() > kTempSuffix.size() && name.ends_with(kTempSuffix) &&
          remove_if_abandoned(entry.path())) {
        ++removed;
      }
    }
    if (ec) return Status::IoError("cannot list " + folder.string() + ": " + ec.message());
  }
  return removed;
}

std::string FileStore::path_of(std::string_view kind, std::string_view name) const {
  return dir_ + "/" + std::string(kind) + "/" + std::string(name);
}

Status FileStore::put(std::string_view kind, std::string_view name,
                      std::span<const unsigned char> bytes) {
  BLENDTILE_RETURN_IF_ERROR(check_names(kind, name));
  const std::string target = path_of(kind, name);
  if (::access(target.c_str(), F_OK) == 0) return Status::Ok();  // same name, same content

  static std::atomic<uint64_t> counter{0};
  const std::string temp = dir_ + "/" + std::string(kind) + "/." + std::string(name) + "." +
                           process_token() + "." + std::to_string(counter++) +
                           std::string(kTempSuffix);
  const int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) return io_error("cannot create " + temp);
  // Held until the file is renamed or removed: another replica starting up leaves it alone.
  if (::flock(fd, LOCK_EX) != 0) {
    Status s = io_error("cannot lock " + temp);
    ::close(fd);
    ::unlink(temp.c_str());
    return s;
  }
  size_t written = 0;
  while (written < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + written, bytes.size() - written);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      Status s = io_error("cannot write " + temp);
      ::close(fd);
      ::unlink(temp.c_str());
      return s;
    }
    written += static_cast<size_t>(n);
  }
  if (::fsync(fd) != 0) {
    Status s = io_error("cannot fsync " + temp);
    ::close(fd);
    ::unlink(temp.c_str());
    return s;
  }
  if (::rename(temp.c_str(), target.c_str()) != 0) {
    Status s = io_error("cannot rename into " + target);
    ::unlink(temp.c_str());
    ::close(fd);
    return s;
  }
  ::close(fd);
  // The rename itself must reach the disk before the write is acknowledged.
  return fsync_path(dir_ + "/" + std::string(kind), O_RDONLY | O_DIRECTORY);
}

Result<Bytes> FileStore::get(std::string_view kind, std::string_view name) {
  BLENDTILE_RETURN_IF_ERROR(check_names(kind, name));
  const std::string path = path_of(kind, name);
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    if (errno == ENOENT)
      return Status::NotFound(std::string(kind) + " '" + std::string(name) + "' not found");
    return io_error("cannot open " + path);
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    Status s = io_error("cannot stat " + path);
    ::close(fd);
    return s;
  }
  Bytes bytes(static_cast<size_t>(st.st_size));
  size_t got = 0;
  while (got < bytes.size()) {
    const ssize_t n = ::read(fd, bytes.data() + got, bytes.size() - got);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    got += static_cast<size_t>(n);
  }
  ::close(fd);
  if (got != bytes.size()) return Status::IoError("short read of " + path);
  return bytes;
}

bool FileStore::exists(std::string_view kind, std::string_view name) {
  if (!check_names(kind, name).ok()) return false;
  return ::access(path_of(kind, name).c_str(), F_OK) == 0;
}

Status FileStore::check() {
  // A real write and read, the way every upload will go.
  static const unsigned char kProbe[] = {'o', 'k'};
  const std::string probe = dir_ + "/.ready-probe." + process_token() + std::string(kTempSuffix);
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return io_error("data directory not writable");
  const bool ok = ::write(fd, kProbe, sizeof kProbe) == static_cast<ssize_t>(sizeof kProbe);
  ::close(fd);
  ::unlink(probe.c_str());
  if (!ok) return io_error("data directory not writable");
  if (::access(dir_.c_str(), R_OK | X_OK) != 0) return io_error("data directory not readable");
  return Status::Ok();
}

Status MemoryStore::put(std::string_view kind, std::string_view name,
                        std::span<const unsigned char> bytes) {
  BLENDTILE_RETURN_IF_ERROR(check_names(kind, name));
  std::lock_guard lock(mutex_);
  if (fail_) return Status::IoError("store failing");
  blobs_.try_emplace(std::string(kind) + "/" + std::string(name), bytes.begin(), bytes.end());
  return Status::Ok();
}

Result<Bytes> MemoryStore::get(std::string_view kind, std::string_view name) {
  BLENDTILE_RETURN_IF_ERROR(check_names(kind, name));
  std::lock_guard lock(mutex_);
  if (fail_) return Status::IoError("store failing");
  auto it = blobs_.find(std::string(kind) + "/" + std::string(name));
  if (it == blobs_.end())
    return Status::NotFound(std::string(kind) + " '" + std::string(name) + "' not found");
  return it->second;
}

bool MemoryStore::exists(std::string_view kind, std::string_view name) {
  if (!check_names(kind, name).ok()) return false;
  std::lock_guard lock(mutex_);
  if (fail_) return false;
  return blobs_.count(std::string(kind) + "/" + std::string(name)) > 0;
}

}  // namespace blendtile::server
