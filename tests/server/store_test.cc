#include "blendtile/server/store.h"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "test_util.h"

namespace blendtile::server {
namespace {

const Bytes kHello = {'h', 'e', 'l', 'l', 'o'};

void exercise(Store& store) {
  EXPECT_FALSE(store.exists("textures", "abc"));
  EXPECT_EQ(store.get("textures", "abc").status().code(), StatusCode::kNotFound);
  ASSERT_TRUE(store.put("textures", "abc", kHello).ok());
  EXPECT_TRUE(store.exists("textures", "abc"));
  EXPECT_EQ(*store.get("textures", "abc"), kHello);
  // A second write of a name changes nothing: names are content hashes.
  ASSERT_TRUE(store.put("textures", "abc", Bytes{'x'}).ok());
  EXPECT_EQ(*store.get("textures", "abc"), kHello);
  ASSERT_TRUE(store.put("tiles", "abc.json", kHello).ok());
  EXPECT_TRUE(store.check().ok());
}

TEST(Store, MemoryStore) {
  MemoryStore store;
  exercise(store);
  EXPECT_FALSE(store.exists("textures", "../abc")) << "a name the store refuses";
  store.set_failing(true);
  EXPECT_EQ(store.get("textures", "abc").status().code(), StatusCode::kIoError);
  EXPECT_EQ(store.put("textures", "def", kHello).code(), StatusCode::kIoError);
  EXPECT_FALSE(store.exists("textures", "abc")) << "exists while failing";
  EXPECT_FALSE(store.check().ok());
  store.set_failing(false);
  EXPECT_TRUE(store.exists("textures", "abc"));
}

TEST(Store, FileStoreWritesWholeFilesUnderRealNames) {
  test::TempDir dir;
  FileStore store(dir.path());
  constexpr std::string_view kinds[] = {"textures", "tiles"};
  ASSERT_TRUE(store.open(kinds).ok());
  exercise(store);
  // Only the real names remain: no temporary file is left behind.
  int files = 0;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir.path())) {
    if (e.is_regular_file()) {
      ++files;
      EXPECT_FALSE(e.path().filename().string().ends_with(".tmp")) << e.path();
    }
  }
  EXPECT_EQ(files, 2);
}

TEST(Store, FileStoreRemovesLeftoversOfACrashAtOpen) {
  test::TempDir dir;
  std::filesystem::create_directories(dir.file("textures"));
  std::ofstream(dir.file("textures/.abc.123.0.tmp")) << "half a file";
  std::ofstream(dir.file("textures/abc")) << "whole";
  FileStore store(dir.path());
  constexpr std::string_view kinds[] = {"textures", "tiles"};
  Result<int> removed = store.open(kinds);
  ASSERT_TRUE(removed.ok());
  EXPECT_EQ(*removed, 1);
  EXPECT_FALSE(std::filesystem::exists(dir.file("textures/.abc.123.0.tmp")));
  EXPECT_TRUE(store.exists("textures", "abc"));
}

// Replicas share a data directory: one starting up must not remove a file another is writing now.
// A writer holds an flock on its temporary file; a lock taken through another open file description
// conflicts the same way within one process as across two.
TEST(Store, FileStoreLeavesATemporaryFileAnotherWriterHolds) {
  test::TempDir dir;
  std::filesystem::create_directories(dir.file("textures"));
  const std::string held = dir.file("textures/.abc.0123456789abcdef.0.tmp");
  std::ofstream(held) << "being written";
  std::ofstream(dir.file("textures/.def.fedcba9876543210.0.tmp")) << "abandoned";
  const int fd = ::open(held.c_str(), O_RDONLY);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::flock(fd, LOCK_EX), 0);
  FileStore store(dir.path());
  constexpr std::string_view kinds[] = {"textures", "tiles"};
  Result<int> removed = store.open(kinds);
  ::close(fd);
  ASSERT_TRUE(removed.ok());
  EXPECT_EQ(*removed, 1);
  EXPECT_TRUE(std::filesystem::exists(held));
  EXPECT_FALSE(std::filesystem::exists(dir.file("textures/.def.fedcba9876543210.0.tmp")));
}

TEST(Store, RefusesNamesThatCouldBecomePaths) {
  MemoryStore memory;
  test::TempDir dir;
  FileStore file(dir.path());
  constexpr std::string_view kinds[] = {"textures"};
  ASSERT_TRUE(file.open(kinds).ok());
  for (Store* s : {static_cast<Store*>(&memory), static_cast<Store*>(&file)}) {
    for (std::string_view bad : std::initializer_list<std::string_view>{
             "../etc/passwd", "..", "a/b", "", "ABC", "abc.", ".json", "abc.j/son",
             std::string_view("abc\0def", 7)}) {
      EXPECT_EQ(s->put("textures", bad, kHello).code(), StatusCode::kInvalidArgument) << bad;
      EXPECT_FALSE(s->get("textures", bad).ok()) << bad;
    }
    EXPECT_EQ(s->put("../textures", "abc", kHello).code(), StatusCode::kInvalidArgument);
  }
  EXPECT_TRUE(is_store_name("0123abcdef.json"));
}

TEST(Store, FileStoreReportsAnUnwritableDirectory) {
  FileStore store("/proc/blendtile-no-such-dir");
  EXPECT_FALSE(store.check().ok());
}

}  // namespace
}  // namespace blendtile::server
