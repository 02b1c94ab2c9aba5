// The text readers' small helpers (cforb/io/text_file.h): field and token splitting, strict number parsing.
#include "cforb/io/text_file.h"

#include <gtest/gtest.h>

#include "cforb/io/error.h"

namespace cforb::io_internal {
namespace {

using Fields = std::vector<std::string>;

TEST(SplitFields, KeepsEmptyFields) {
  EXPECT_EQ(SplitFields("a,,b,", ','), (Fields{"a", "", "b", ""}));
  EXPECT_EQ(SplitFields("", ','), (Fields{""}));
  EXPECT_EQ(SplitFields("one", ','), (Fields{"one"}));
  EXPECT_EQ(SplitFields("x\ty z", '\t'), (Fields{"x", "y z"}));
}

TEST(SplitTokens, MergesWhitespaceAndExtraSeparators) {
  EXPECT_EQ(SplitTokens("  1 2\t3  "), (Fields{"1", "2", "3"}));
  EXPECT_EQ(SplitTokens("1,2, 3", ","), (Fields{"1", "2", "3"}));
}

TEST(ParseFiniteDouble, RejectsPartialAndNonFinite) {
  EXPECT_DOUBLE_EQ(ParseFiniteDouble("-2.5e1", "f", 3), -25.0);
  for (const char* bad : {"1.5x", "nan", "inf", ""}) {
    EXPECT_THROW(ParseFiniteDouble(bad, "f", 3), InputError) << bad;
  }
}

}  // namespace
}  // namespace cforb::io_internal
