#include "yaml_scalar.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <random>
#include <regex>
#include <string>

#include <gtest/gtest.h>

namespace dst::sweep {
namespace {

// The scalar rules as they were first written, with regular expressions: the
// hand-written matcher in yaml_scalar.cpp (regexes cost a sixth of planning) must
// read every text exactly as this does.
ScalarReading ReferenceReading(const std::string& text) {
  static const std::regex kInteger("[-+]?[0-9]+");
  static const std::regex kFloat("[-+]?(\\.[0-9]+|[0-9]+(\\.[0-9]*)?)([eE][-+]?[0-9]+)?");
  static const std::regex kNonFinite("[-+]?(\\.inf|inf|infinity|\\.nan|nan)");
  std::string lower = text;
  std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return std::tolower(c); });
  ScalarReading r;
  if (lower == "null" || lower == "~" || text.empty()) {
    r.kind = ScalarKind::kNull;
  } else if (lower == "true" || lower == "false") {
    r.kind = ScalarKind::kBoolean;
    r.boolean = lower == "true";
  } else if (std::regex_match(lower, kNonFinite)) {
    r.kind = ScalarKind::kNonFinite;
  } else if (std::regex_match(text, kInteger) || std::regex_match(text, kFloat)) {
    double value = 0;
    const char* first = text.data() + (text[0] == '+' ? 1 : 0);
    if (std::from_chars(first, text.data() + text.size(), value).ec == std::errc::result_out_of_range) {
      if (lower.find("e-") == std::string::npos) {
        r.kind = ScalarKind::kNonFinite;
        return r;
      }
      value = 0.0;  // underflow
    }
    r.kind = std::regex_match(text, kInteger) ? ScalarKind::kInteger : ScalarKind::kNumber;
    r.number = value;
  }
  return r;
}

void ExpectSameReading(const std::string& text) {
  const ScalarReading expected = ReferenceReading(text);
  const ScalarReading got = ReadScalar(YAML::Node(text));
  ASSERT_EQ(static_cast<int>(got.kind), static_cast<int>(expected.kind)) << "'" << text << "'";
  ASSERT_EQ(got.boolean, expected.boolean) << "'" << text << "'";
  ASSERT_EQ(std::memcmp(&got.number, &expected.number, sizeof(double)), 0)
      << "'" << text << "': " << got.number << " vs " << expected.number;
}

TEST(YamlScalar, EveryShortTextReadsAsTheRegularExpressionsSay) {
  // Every text of up to 4 characters over the characters the rules look at, then
  // random longer ones.
  const std::string alphabet = "09+-.eE~ xinfatyl";
  std::vector<std::string> texts = {""};
  for (std::size_t length = 1, begin = 0; length <= 4; ++length) {
    const std::size_t end = texts.size();
    for (std::size_t i = begin; i < end; ++i) {
      for (char c : alphabet) texts.push_back(texts[i] + c);
    }
    begin = end;
  }
  std::mt19937 random(20261223);
  const std::string digits_heavy = "0123456789.eE+-";
  for (int i = 0; i < 20000; ++i) {
    std::string t;
    const int length = 5 + static_cast<int>(random() % 12);
    for (int k = 0; k < length; ++k) t += digits_heavy[random() % digits_heavy.size()];
    texts.push_back(t);
  }
  for (const std::string& t : texts) ExpectSameReading(t);
}

TEST(YamlScalar, NamedSpellingsKeepTheirReading) {
  for (const char* text :
       {"null", "NULL", "Null", "~", "true", "TRUE", "False", ".inf", "-.Inf", "+INF", "Infinity", ".NaN", "nan",
        "infinit", "0x10", "0o17", " 1", "1 ", "01", "+1", "-0", "1.", ".5", ".", "-.", "1e", "1e+", "1_000",
        "1e400", "-1e400", "1e-400", "4.9e-324", "2.2250738585072014e-308", "99999999999999999999",
        "18446744073709551615", "1.0e-5", "3E2", "yes", "no", "abc"}) {
    ExpectSameReading(text);
  }
  EXPECT_EQ(ReadScalar(YAML::Node("4.9e-324")).number, 4.9e-324);  // subnormals are numbers
  EXPECT_EQ(ReadScalar(YAML::Node("0x10")).kind, ScalarKind::kString);  // hex is refused
  EXPECT_EQ(ReadScalar(YAML::Node(" 1")).kind, ScalarKind::kString);    // padding is refused
  EXPECT_EQ(ReadInt64(YAML::Node("18446744073709551615")), std::nullopt);
  EXPECT_EQ(ReadUInt64(YAML::Node("18446744073709551615")), 18446744073709551615ull);
  EXPECT_EQ(ReadUInt64(YAML::Node("-1")), std::nullopt);
  EXPECT_EQ(ReadInt64(YAML::Node("+12")), 12);
  EXPECT_EQ(ReadInt64(YAML::Node("3e2")), 300);
}

TEST(YamlScalar, QuotedAndStrTaggedTextsAreStrings) {
  EXPECT_EQ(ReadScalar(YAML::Load("'0.01'")).kind, ScalarKind::kString);
  EXPECT_EQ(ReadScalar(YAML::Load("!!str 0.01")).kind, ScalarKind::kString);
  EXPECT_EQ(ReadScalar(YAML::Load("0.01")).kind, ScalarKind::kNumber);
}

}  // namespace
}  // namespace dst::sweep
