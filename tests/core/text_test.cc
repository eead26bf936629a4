#include "mmt/core/text.h"

#include <gtest/gtest.h>

#include <random>

#include "../support/temp_dir.h"
#include "mmt/core/error.h"

namespace mmt {
namespace {

TEST(Text, ParseNumberAcceptsDecimalForms) {
  double v = 0;
  EXPECT_EQ(ParseNumber("1", &v), NumberStatus::kOk);
  EXPECT_EQ(v, 1.0);
  EXPECT_EQ(ParseNumber("-2.5e3", &v), NumberStatus::kOk);
  EXPECT_EQ(v, -2500.0);
  EXPECT_EQ(ParseNumber("+.5", &v), NumberStatus::kOk);
  EXPECT_EQ(v, 0.5);
  EXPECT_EQ(ParseNumber(".0083333", &v), NumberStatus::kOk);  // as CMU's BVH writes its frame time
  EXPECT_EQ(v, 0.0083333);
  EXPECT_EQ(ParseNumber("-0.00000", &v), NumberStatus::kOk);
  EXPECT_EQ(v, 0.0);
}

TEST(Text, ParseNumberRejectsGarbageAndNonFinite) {
  double v = 42;
  for (const char* s : {"", "1x", "x1", "1.2.3", "--1", "1e", "0x10", " 1"}) {
    EXPECT_EQ(ParseNumber(s, &v), NumberStatus::kSyntax) << "'" << s << "'";
  }
  for (const char* s : {"nan", "NaN", "-nan", "inf", "-Inf", "infinity", "1e999"}) {
    EXPECT_EQ(ParseNumber(s, &v), NumberStatus::kNotFinite) << s;
  }
  EXPECT_EQ(v, 42.0) << "a rejected number must not be stored";
}

TEST(Text, ParseInteger) {
  long long v = 0;
  EXPECT_TRUE(ParseInteger("2752", &v));
  EXPECT_EQ(v, 2752);
  EXPECT_TRUE(ParseInteger("+3", &v));
  EXPECT_EQ(v, 3);
  EXPECT_FALSE(ParseInteger("3.0", &v));
  EXPECT_FALSE(ParseInteger("", &v));
  EXPECT_FALSE(ParseInteger("12a", &v));
}

TEST(Text, TokenizerCountsLines) {
  Tokenizer t("HIERARCHY\nROOT Hips\r\n{\n\n  OFFSET 1 2 3\n}");
  Token k;
  std::vector<std::pair<std::string, int>> got;
  while (t.Next(&k)) got.emplace_back(std::string(k.text), k.line);
  const std::vector<std::pair<std::string, int>> want = {{"HIERARCHY", 1}, {"ROOT", 2}, {"Hips", 2}, {"{", 3}, {"OFFSET", 5},
                                                         {"1", 5},         {"2", 5},    {"3", 5},    {"}", 6}};
  EXPECT_EQ(got, want);
}

TEST(Text, RestOfLineKeepsSpacesInsideNames) {
  Tokenizer t("JOINT  Left Upper Arm  \n{");
  Token k;
  ASSERT_TRUE(t.Next(&k));
  EXPECT_EQ(t.RestOfLine(), "Left Upper Arm");
  ASSERT_TRUE(t.Next(&k));
  EXPECT_EQ(k.text, "{");
  EXPECT_EQ(k.line, 2);
}

TEST(Text, FormatDoubleReadsBackBitExactly) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1e4, 1e4);
  for (int i = 0; i < 1000; ++i) {
    const double x = u(rng) * (i % 3 == 0 ? 1e-7 : 1.0);
    double y = 0;
    ASSERT_EQ(ParseNumber(FormatDouble(x), &y), NumberStatus::kOk);
    EXPECT_EQ(x, y);
  }
  EXPECT_EQ(FormatDouble(-0.0), "0");
  EXPECT_EQ(FormatDouble(0.5), "0.5");
}

TEST(Text, SplitLinesHandlesCrLfAndMissingFinalNewline) {
  const auto lines = SplitLines("a\r\nb\n\nc");
  ASSERT_EQ(lines.size(), 4u);
  EXPECT_EQ(lines[0], "a");
  EXPECT_EQ(lines[2], "");
  EXPECT_EQ(lines[3], "c");
  EXPECT_EQ(SplitLines("a\n").size(), 1u);
}

TEST(Text, ReadTextFileNamesTheFileWhenItCannot) {
  testing::TempDir dir;
  try {
    ReadTextFile(dir / "missing.bvh");
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("missing.bvh"), std::string::npos);
    EXPECT_EQ(e.message(), "cannot open file");
  }
  EXPECT_THROW(ReadTextFile(dir.path()), InputError);
}

TEST(Error, MessageNamesFileLineAndField) {
  const InputError e("rig.yaml", 12, "cameras[3].K", "is 2x3, expected 3x3");
  EXPECT_STREQ(e.what(), "rig.yaml:12: cameras[3].K: is 2x3, expected 3x3");
  EXPECT_STREQ(InputError("a.bvh", 0, "", "no such file").what(), "a.bvh: no such file");
  EXPECT_EQ(e.line(), 12);
  EXPECT_EQ(e.field(), "cameras[3].K");
}

TEST(Text, SplitFieldsKeepsEmptyCells) {
  const auto f = SplitFields("a,,b");
  ASSERT_EQ(f.size(), 3u);
  EXPECT_EQ(f[0], "a");
  EXPECT_EQ(f[1], "");
  EXPECT_EQ(f[2], "b");
  EXPECT_EQ(SplitFields("").size(), 1u);
  EXPECT_EQ(SplitFields("x;y", ';').size(), 2u);
  EXPECT_EQ(SplitFields("1,2,").back(), "");
}

}  // namespace
}  // namespace mmt
