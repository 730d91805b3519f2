#include "io/text_lines.h"

#include <cmath>

#include <gtest/gtest.h>

namespace flue::io {
namespace {

TEST(TextLines, SecondsParseExactlyToNanoseconds) {
  EXPECT_EQ(ParseSecondsToNs("1403636580.838555648"), 1403636580838555648LL);
  EXPECT_EQ(ParseSecondsToNs("1403636580.8"), 1403636580800000000LL);
  EXPECT_EQ(ParseSecondsToNs("12"), 12000000000LL);
  EXPECT_EQ(ParseSecondsToNs(".5"), 500000000LL);
  EXPECT_EQ(ParseSecondsToNs("1.0000000015"), 1000000002LL);  // rounded at the 10th digit
  EXPECT_EQ(ParseSecondsToNs("1.5e3"), 1500000000000LL);
  EXPECT_EQ(ParseSecondsToNs("-0.25"), -250000000LL);
  EXPECT_FALSE(ParseSecondsToNs("12a"));
  EXPECT_FALSE(ParseSecondsToNs(""));
  EXPECT_FALSE(ParseSecondsToNs("."));
}

TEST(TextLines, NanosecondsFormatAndParseBack) {
  for (std::int64_t t : {0LL, 1LL, 999999999LL, 1403636580838555648LL, -250000000LL}) {
    EXPECT_EQ(ParseSecondsToNs(FormatNsAsSeconds(t)), t) << FormatNsAsSeconds(t);
  }
  EXPECT_EQ(FormatNsAsSeconds(1403636580838555648LL), "1403636580.838555648");
}

TEST(TextLines, FieldsAndNumbers) {
  const auto csv = SplitFields(" 1, 2 ,,x ", ',');
  ASSERT_EQ(csv.size(), 4u);
  EXPECT_EQ(csv[1], "2");
  EXPECT_EQ(csv[2], "");
  const auto tum = SplitFields("1.0  2\t3 ", ' ');
  ASSERT_EQ(tum.size(), 3u);
  EXPECT_EQ(tum[2], "3");
  EXPECT_EQ(ParseInt64("1403636580838555648"), 1403636580838555648LL);
  EXPECT_FALSE(ParseInt64("1e9"));
  EXPECT_FALSE(ParseInt64("99999999999999999999"));
  EXPECT_TRUE(std::isnan(*ParseDouble("nan")));
  EXPECT_FALSE(ParseDouble("1.0.0"));
}

TEST(TextLines, LinesKeepNumbersAndDropCarriageReturns) {
  const auto lines = SplitLines("a\r\n\nb");
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(lines[0].text, "a");
  EXPECT_EQ(lines[2].number, 3);
  EXPECT_EQ(lines[2].text, "b");
}

}  // namespace
}  // namespace flue::io
