// The server runs with glibc's per-thread malloc caches off (exec_with_allocator_tunables in
// server.h): it starts itself again, same pid, with the tunable added to GLIBC_TUNABLES, and
// keeps a GLIBC_TUNABLES that sets the count already.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <iterator>
#include <optional>
#include <string>

#include "server_process.h"
#include "test_util.h"

namespace blendtile {
namespace {

// The environment process `pid` runs with now (after any exec), its variables joined by ':'. glibc
// splits GLIBC_TUNABLES in place at each ':' as it reads it, so its tunables come out as separate
// entries of /proc/PID/environ; joined again, they read as they were given.
std::string environment_of(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/environ", std::ios::binary);
  std::string all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (char& c : all) {
    if (c == '\0') c = ':';
  }
  return ":" + all;
}

// The environment of a server started with GLIBC_TUNABLES=`given` (none: unset) in its own.
std::string environment_of_server_given(const char* given) {
  const char* saved = std::getenv("GLIBC_TUNABLES");
  const std::optional<std::string> restore =
      saved ? std::optional<std::string>(saved) : std::nullopt;
  if (given) {
    setenv("GLIBC_TUNABLES", given, 1);
  } else {
    unsetenv("GLIBC_TUNABLES");
  }
  test::TempDir data;
  std::string seen;
  {
    test::ServerProcess server({"--data-dir", data.path()});
    httplib::Client c = server.client();
    auto health = c.Get("/healthz");  // serving: the exec, if any, is behind it
    EXPECT_TRUE(health && health->status == 200);
    seen = environment_of(server.pid());
  }
  if (restore) {
    setenv("GLIBC_TUNABLES", restore->c_str(), 1);
  } else {
    unsetenv("GLIBC_TUNABLES");
  }
  return seen;
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

TEST(AllocatorTunables, TheServerRunsWithoutPerThreadCaches) {
  const std::string seen = environment_of_server_given(nullptr);
  EXPECT_TRUE(contains(seen, ":GLIBC_TUNABLES=glibc.malloc.tcache_count=0:")) << seen;
}

TEST(AllocatorTunables, OtherTunablesAreKept) {
  const std::string seen = environment_of_server_given("glibc.malloc.arena_max=2");
  EXPECT_TRUE(
      contains(seen, ":GLIBC_TUNABLES=glibc.malloc.arena_max=2:glibc.malloc.tcache_count=0:"))
      << seen;
}

TEST(AllocatorTunables, AGivenCountIsKept) {
  const std::string seen = environment_of_server_given("glibc.malloc.tcache_count=3");
  EXPECT_TRUE(contains(seen, ":GLIBC_TUNABLES=glibc.malloc.tcache_count=3:")) << seen;
  EXPECT_FALSE(contains(seen, "tcache_count=0")) << seen;
}

}  // namespace
}  // namespace blendtile
