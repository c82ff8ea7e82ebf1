#include "shared/core/status.h"

#include <gtest/gtest.h>

namespace longmap::core {
namespace {

Expected<int> ParsePositive(int x) {
  if (x <= 0) return InvalidArgument("field 'x': expected > 0, got " + std::to_string(x));
  return x;
}

Expected<int> Doubled(int x) {
  LONGMAP_ASSIGN_OR_RETURN(int v, ParsePositive(x));
  return 2 * v;
}

Status CheckBoth(int a, int b) {
  LONGMAP_RETURN_IF_ERROR(ParsePositive(a).status());
  LONGMAP_RETURN_IF_ERROR(ParsePositive(b).status());
  return Status::Ok();
}

TEST(Status, OkAndErrorAndContext) {
  EXPECT_TRUE(Status::Ok().ok());
  const Status s = NotFound("map.lmap: no such file");
  EXPECT_FALSE(s.ok());
  EXPECT_EQ(s.code(), StatusCode::kNotFound);
  EXPECT_EQ(s.ToString(), "not found: map.lmap: no such file");
  EXPECT_EQ(s.WithContext("loading map").message(), "loading map: map.lmap: no such file");
  EXPECT_EQ(s.WithContext("loading map").code(), StatusCode::kNotFound);
}

TEST(Expected, ValueOrStatusPropagates) {
  EXPECT_EQ(Doubled(4).value(), 8);
  const Expected<int> bad = Doubled(-1);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(bad.status().message(), "field 'x': expected > 0, got -1");
  EXPECT_TRUE(CheckBoth(1, 2).ok());
  EXPECT_EQ(CheckBoth(1, 0).message(), "field 'x': expected > 0, got 0");
}

TEST(ExpectedDeathTest, ValueOfErrorIsABug) {
  const Expected<int> bad = ParsePositive(0);
  EXPECT_DEATH((void)bad.value(), "value\\(\\) of a failed Expected");
}

}  // namespace
}  // namespace longmap::core
