// The option parser of the suma binary (tools/cli/args.*): numbers and lists of numbers.
#include <functional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "args.hpp"

namespace suma::cli {
namespace {

Args parse(std::vector<std::string> argv) { return Args(argv, {"--x", "--origin", "--n"}, {"--flag"}); }

std::string usageMessage(const std::function<void()>& f) {
  try {
    f();
  } catch (const UsageError& e) {
    return e.what();
  }
  return "no UsageError";
}

TEST(Args, DoubleValueReadsTheWholeText) {
  EXPECT_EQ(parse({"--x", "2.5"}).doubleValue("--x", 1.0), 2.5);
  EXPECT_EQ(parse({"--x=-1e-3"}).doubleValue("--x", 1.0), -1e-3);
  EXPECT_EQ(parse({"--x", "7"}).doubleValue("--x", 1.0), 7.0);
  EXPECT_EQ(parse({}).doubleValue("--x", 1.25), 1.25);
  EXPECT_EQ(parse({"--x", "1", "--x", "3"}).doubleValue("--x", 0.0), 3.0);  // the last one wins
}

TEST(Args, DoubleValueRejectsWhatIsNotOneFiniteNumber) {
  for (const char* bad : {"", "abc", "8m", "1.5.2", " 3", "3 ", "nan", "NaN", "inf", "-inf", "1e999", "0x"}) {
    const std::string msg = usageMessage([&] { parse({"--x", bad}).doubleValue("--x", 0.0); });
    EXPECT_EQ(msg, "option --x expects a number, got '" + std::string(bad) + "'");
  }
}

TEST(Args, DoubleListSplitsOnCommas) {
  EXPECT_EQ(parse({"--origin", "49.0,8.4"}).doubleList("--origin", 2), (std::vector<double>{49.0, 8.4}));
  EXPECT_EQ(parse({"--origin=-33.9,151.2"}).doubleList("--origin", 2), (std::vector<double>{-33.9, 151.2}));
  EXPECT_EQ(parse({"--x", "10,20,50"}).doubleList("--x"), (std::vector<double>{10, 20, 50}));
  EXPECT_EQ(parse({"--x", "10"}).doubleList("--x"), (std::vector<double>{10}));
  EXPECT_FALSE(parse({}).doubleList("--x").has_value());
}

TEST(Args, DoubleListNamesTheBadItem) {
  EXPECT_EQ(usageMessage([] {
              parse({"--x", "10,x"}).doubleList("--x");
            }),
            "option --x expects numbers separated by commas, got 'x' in '10,x'");
  EXPECT_EQ(usageMessage([] {
              parse({"--x", "10,,20"}).doubleList("--x");
            }),
            "option --x expects numbers separated by commas, got '' in '10,,20'");
  EXPECT_EQ(usageMessage([] {
              parse({"--x", "10,"}).doubleList("--x");
            }),
            "option --x expects numbers separated by commas, got '' in '10,'");
  EXPECT_EQ(usageMessage([] {
              parse({"--x", "1,nan"}).doubleList("--x");
            }),
            "option --x expects numbers separated by commas, got 'nan' in '1,nan'");
  EXPECT_EQ(usageMessage([] {
              parse({"--origin", "49.0"}).doubleList("--origin", 2);
            }),
            "option --origin expects 2 numbers separated by commas, got '49.0'");
  EXPECT_EQ(usageMessage([] {
              parse({"--origin", "1,2,3"}).doubleList("--origin", 2);
            }),
            "option --origin expects 2 numbers separated by commas, got '1,2,3'");
}

TEST(Args, IntValueStaysStrict) {
  EXPECT_EQ(parse({"--n", "12"}).intValue("--n", 0), 12);
  EXPECT_EQ(usageMessage([] {
              parse({"--n", "12.5"}).intValue("--n", 0);
            }),
            "option --n expects an integer, got '12.5'");
}

}  // namespace
}  // namespace suma::cli
