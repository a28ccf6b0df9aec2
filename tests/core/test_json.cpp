#include <cmath>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "suma/core/json.hpp"

namespace suma {
namespace {

TEST(Json, StringsAreEscapedAsRfc8259Asks) {
  EXPECT_EQ(jsonString(""), "\"\"");
  EXPECT_EQ(jsonString("plain text"), "\"plain text\"");
  EXPECT_EQ(jsonString("est \"a\".txt"), "\"est \\\"a\\\".txt\"");
  EXPECT_EQ(jsonString("a\\b\n"), "\"a\\\\b\\u000a\"");
  EXPECT_EQ(jsonString(std::string("\t\r\x01\x1f", 4)), "\"\\u0009\\u000d\\u0001\\u001f\"");
  EXPECT_EQ(jsonString(std::string("a\0b", 3)), "\"a\\u0000b\"");   // an embedded NUL is kept, escaped
  EXPECT_EQ(jsonString("/ and \x7f stay"), "\"/ and \x7f stay\"");  // no escape needed (RFC 8259 sec. 7)
  EXPECT_EQ(jsonString("M\xc3\xbcnchen"), "\"M\xc3\xbcnchen\"");    // UTF-8 passes unchanged
}

TEST(Json, NumbersRoundTripAndNonFiniteIsNull) {
  EXPECT_EQ(jsonNumber(0.0), "0");
  EXPECT_EQ(jsonNumber(49.0), "49");
  EXPECT_EQ(jsonNumber(-2.5e-7, 6), "-2.5e-07");
  EXPECT_EQ(jsonNumber(-0.25), "-0.25");
  EXPECT_EQ(jsonNumber(0.1), "0.10000000000000001");  // 17 digits: the same double reads back
  EXPECT_EQ(std::stod(jsonNumber(0.1)), 0.1);
  EXPECT_EQ(std::stod(jsonNumber(3.14159265358979323846)), 3.14159265358979323846);
  EXPECT_EQ(jsonNumber(1234.5678, 6), "1234.57");
  EXPECT_EQ(jsonNumber(std::nan("")), "null");
  EXPECT_EQ(jsonNumber(std::numeric_limits<double>::infinity()), "null");
  EXPECT_EQ(jsonNumber(-std::numeric_limits<double>::infinity(), 6), "null");
}

}  // namespace
}  // namespace suma
