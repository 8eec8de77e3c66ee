// Status and Result: what each call returns, the one argument order, and that an ok Status never
// passes for a Result's error.
#include "blendtile/status.h"

#include <gtest/gtest.h>

#include <string>
#include <type_traits>

namespace blendtile {
namespace {

TEST(Status, OkHasNoCodeMessageOrField) {
  const Status ok = Status::Ok();
  EXPECT_TRUE(ok.ok());
  EXPECT_EQ(ok.code(), StatusCode::kOk);
  EXPECT_EQ(ok.message(), "");
  EXPECT_EQ(ok.field(), "");
  EXPECT_EQ(ok.ToString(), "");
  EXPECT_TRUE(Status().ok());
}

TEST(Status, EveryFactoryWithAFieldTakesTheFieldFirst) {
  const Status made[] = {
      Status::InvalidArgument("width", "must be even"), Status::Malformed("width", "must be even"),
      Status::Unsupported("width", "must be even"), Status::TooLarge("width", "must be even")};
  const StatusCode codes[] = {StatusCode::kInvalidArgument, StatusCode::kMalformed,
                              StatusCode::kUnsupported, StatusCode::kTooLarge};
  for (size_t i = 0; i < std::size(made); ++i) {
    EXPECT_FALSE(made[i].ok());
    EXPECT_EQ(made[i].code(), codes[i]);
    EXPECT_EQ(made[i].field(), "width");
    EXPECT_EQ(made[i].message(), "must be even");
    EXPECT_EQ(made[i].ToString(), "width: must be even");
  }
}

TEST(Status, FactoriesWithoutAFieldLeaveItEmpty) {
  const Status made[] = {Status::Unsupported("no encoder"), Status::TooLarge("too many pixels"),
                         Status::Unavailable("busy"),       Status::NotFound("no such tile"),
                         Status::CorruptData("truncated"),  Status::IoError("read failed"),
                         Status::NoSpace("disk full"),      Status::Internal("a bug")};
  const StatusCode codes[] = {StatusCode::kUnsupported, StatusCode::kTooLarge,
                              StatusCode::kUnavailable, StatusCode::kNotFound,
                              StatusCode::kCorruptData, StatusCode::kIoError,
                              StatusCode::kNoSpace,     StatusCode::kInternal};
  for (size_t i = 0; i < std::size(made); ++i) {
    EXPECT_EQ(made[i].code(), codes[i]);
    EXPECT_EQ(made[i].field(), "");
    EXPECT_EQ(made[i].ToString(), made[i].message());
  }
}

TEST(Status, AFieldIsANameAndOnlyALiteralConvertsToOne) {
  EXPECT_TRUE(Field::is_name("width"));
  EXPECT_TRUE(Field::is_name("texture.channel[0]"));
  EXPECT_TRUE(Field::is_name("max-body-mb"));
  EXPECT_FALSE(Field::is_name(""));
  EXPECT_FALSE(Field::is_name("must be even"));
  EXPECT_FALSE(Field::is_name("width:"));
  // A run-time string is a Field only when wrapped, so a message cannot take a field's place.
  static_assert(std::is_constructible_v<Field, std::string>);
  static_assert(!std::is_convertible_v<std::string, Field>);
  static_assert(!std::is_convertible_v<std::string_view, Field>);
  const std::string name = "a name from a request";
  EXPECT_EQ(Status::Malformed(Field(name), "unknown").field(), name);
}

TEST(Result, HoldsAValueOrAnError) {
  Result<int> value = 7;
  ASSERT_TRUE(value.ok());
  EXPECT_TRUE(value.status().ok());
  EXPECT_EQ(*value, 7);
  EXPECT_EQ(value.value(), 7);

  Result<int> error = Status::NotFound("no such tile");
  EXPECT_FALSE(error.ok());
  EXPECT_EQ(error.status().code(), StatusCode::kNotFound);
  EXPECT_EQ(error.status().message(), "no such tile");
}

TEST(Result, AnOkStatusIsNeverTakenForSuccess) {
#ifdef NDEBUG
  // Release builds keep an error: ok() and status().ok() agree, and both say it failed.
  Result<int> r = Status::Ok();
  EXPECT_FALSE(r.ok());
  EXPECT_FALSE(r.status().ok());
  EXPECT_EQ(r.status().code(), StatusCode::kInternal);
#else
  EXPECT_DEATH({ Result<int> r = Status::Ok(); }, "not from an ok Status");
#endif
}

Status fails_at(int step, int failing) {
  return step == failing ? Status::IoError("step " + std::to_string(step)) : Status::Ok();
}

Result<int> twice(Result<int> r) {
  BLENDTILE_ASSIGN_OR_RETURN(int v, std::move(r));
  return 2 * v;
}

Status steps(int failing, int& done) {
  for (int step = 0; step < 3; ++step) {
    BLENDTILE_RETURN_IF_ERROR(fails_at(step, failing));
    ++done;
  }
  return Status::Ok();
}

TEST(Result, MacrosReturnTheFirstError) {
  EXPECT_EQ(*twice(21), 42);
  EXPECT_EQ(twice(Status::CorruptData("bad")).status().message(), "bad");
  int done = 0;
  EXPECT_EQ(steps(1, done).message(), "step 1");
  EXPECT_EQ(done, 1);
  done = 0;
  EXPECT_TRUE(steps(-1, done).ok());
  EXPECT_EQ(done, 3);
}

}  // namespace
}  // namespace blendtile
