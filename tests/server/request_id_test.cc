#include "blendtile/server/request_id.h"

#include <gtest/gtest.h>

#include <set>

namespace blendtile::server {
namespace {

TEST(RequestId, NewIdsAre32HexDigitsAndDistinct) {
  std::set<std::string> seen;
  for (int i = 0; i < 10000; ++i) {
    const std::string id = new_request_id();
    ASSERT_EQ(id.size(), 32u);
    for (char c : id) ASSERT_TRUE((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f')) << id;
    ASSERT_TRUE(is_acceptable_request_id(id));
    seen.insert(id);
  }
  EXPECT_EQ(seen.size(), 10000u);
}

TEST(RequestId, AcceptsOnlyShortPlainIds) {
  EXPECT_TRUE(is_acceptable_request_id("a"));
  EXPECT_TRUE(is_acceptable_request_id("0123456789abcdef0123456789ABCDEF"));
  EXPECT_TRUE(is_acceptable_request_id("build-42_step.3"));
  EXPECT_TRUE(is_acceptable_request_id(std::string(64, 'x')));
  EXPECT_FALSE(is_acceptable_request_id(""));
  EXPECT_FALSE(is_acceptable_request_id(std::string(65, 'x')));
  // What could break a log line or a header: spaces, quotes, newlines, non-ASCII.
  for (const char* bad : {"a b", "a\"b", "a\nb", "a\r\nX-Evil: 1", "caf\xc3\xa9", "a/b", "{}"}) {
    EXPECT_FALSE(is_acceptable_request_id(bad)) << bad;
  }
}

}  // namespace
}  // namespace blendtile::server
