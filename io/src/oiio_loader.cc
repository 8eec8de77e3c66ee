#include <dlfcn.h>
#include <unistd.h>

#include <climits>
#include <cstdlib>
#include <mutex>
#include <vector>

#include "oiio_backend.h"

namespace blendtile {
namespace {

constexpr const char* kModuleName = "blendtile_oiio.so";

std::string program_directory() {
  char path[PATH_MAX];
  const ssize_t n = readlink("/proc/self/exe", path, sizeof(path) - 1);
  if (n <= 0) return "";
  std::string p(path, static_cast<size_t>(n));
  return p.substr(0, p.rfind('/'));
}

std::vector<std::string> candidates() {
  std::vector<std::string> paths;
  if (const char* env = std::getenv("BLENDTILE_CODEC_MODULE"); env != nullptr && *env != '\0') {
    paths.push_back(env);
  }
  const std::string dir = program_directory();
  if (!dir.empty()) paths.push_back(dir + "/../lib/blendtile/" + kModuleName);
  paths.push_back(BLENDTILE_CODEC_MODULE_BUILD);
  paths.push_back(BLENDTILE_CODEC_MODULE_INSTALL);
  return paths;
}

Result<const OiioBackend*> load() {
  std::string tried;
  for (const std::string& path : candidates()) {
    // RTLD_LOCAL: OpenImageIO's symbols stay out of the program's namespace.
    void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (handle == nullptr) {
      if (access(path.c_str(), F_OK) == 0) tried += std::string(" ") + dlerror() + ";";
      continue;
    }
    using Entry = const OiioBackend* (*)();
    auto entry = reinterpret_cast<Entry>(dlsym(handle, "blendtile_oiio_backend"));
    const OiioBackend* backend = entry != nullptr ? entry() : nullptr;
    if (backend != nullptr && backend->abi == kOiioBackendAbi) return backend;
    tried += " " + path + " is of another version;";
    dlclose(handle);
  }
  return Status::Unsupported("the OpenImageIO codec module (" + std::string(kModuleName) +
                             ") could not be loaded:" + (tried.empty() ? " not found" : tried));
}

}  // namespace

Result<std::string> oiio_module_path() {
  std::string looked;
  for (const std::string& path : candidates()) {
    if (access(path.c_str(), R_OK) == 0) return path;
    looked += " " + path;
  }
  return Status::Unsupported("the OpenImageIO codec module (" + std::string(kModuleName) +
                             ") is in none of:" + looked);
}

Result<const OiioBackend*> oiio_backend() {
  static const Result<const OiioBackend*> loaded = load();
  return loaded;
}

}  // namespace blendtile
