// The store: named blobs in a few kinds ("textures", "tiles"), written so that a crash never leaves
// a half file under a real name. Names are content hashes, so replicas sharing one directory agree
// and a second write of a name is a no-op. FileStore is the real one (a data directory);
// MemoryStore keeps them in memory (and is the tests' fake). Thread-safe.
#pragma once

#include <atomic>
#include <map>
#include <mutex>
#include <span>
#include <string>
#include <string_view>

#include "blendtile/codec.h"
#include "blendtile/status.h"

namespace blendtile::server {

class Store {
 public:
  virtual ~Store() = default;

  // Stores bytes under kind/name durably, or does nothing if the name exists. Names are lowercase
  // hex, optionally with one ".ext"; anything else is refused (kInvalidArgument) before any path is
  // built.
  virtual Status put(std::string_view kind, std::string_view name,
                     std::span<const unsigned char> bytes) = 0;
  // The bytes; kNotFound when absent, kInvalidArgument for a name the store refuses, kIoError when
  // the store cannot be read.
  virtual Result<Bytes> get(std::string_view kind, std::string_view name) = 0;
  // True if kind/name is stored; false if it is absent, if the name is one the store refuses, and
  // when the store cannot be read (any error of access(2) for FileStore; while failing for
  // MemoryStore): a caller that needs the difference calls get().
  virtual bool exists(std::string_view kind, std::string_view name) = 0;
  // Ok when the store can be read and written now; kIoError otherwise.
  virtual Status check() = 0;
};

// True for names the store accepts.
bool is_store_name(std::string_view name);

// A data directory: DIR/KIND/NAME. Each write goes to a temporary file in the same folder (named
// with a per-process random token and held under an flock while written), is fsynced, renamed into
// place, and the folder fsynced. Several processes may share one directory.
class FileStore : public Store {
 public:
  explicit FileStore(std::string dir) : dir_(std::move(dir)) {}

  // Creates the folders and removes leftover temporary files of an earlier crash: those no live
  // writer holds (another replica's file in progress stays). Returns how many were removed.
  Result<int> open(std::span<const std::string_view> kinds);

  Status put(std::string_view kind, std::string_view name,
             std::span<const unsigned char> bytes) override;
  Result<Bytes> get(std::string_view kind, std::string_view name) override;
  bool exists(std::string_view kind, std::string_view name) override;
  Status check() override;

 private:
  std::string path_of(std::string_view kind, std::string_view name) const;
  std::string dir_;
};

// Blobs in memory: a supported store (a process that needs none on disk), and the tests' fake.
// It obeys the same rules as FileStore, names included, and set_failing() fails every call.
class MemoryStore : public Store {
 public:
  Status put(std::string_view kind, std::string_view name,
             std::span<const unsigned char> bytes) override;
  Result<Bytes> get(std::string_view kind, std::string_view name) override;
  bool exists(std::string_view kind, std::string_view name) override;
  Status check() override { return fail_ ? Status::IoError("store failing") : Status::Ok(); }
  // Makes every later call fail, as a broken disk would: put, get and check with kIoError, and
  // exists answers false.
  void set_failing(bool fail) { fail_ = fail; }

 private:
  std::mutex mutex_;
  std::map<std::string, Bytes, std::less<>> blobs_;
  std::atomic<bool> fail_{false};
};

}  // namespace blendtile::server
