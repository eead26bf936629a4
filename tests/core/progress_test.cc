#include "mmt/core/progress.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

namespace mmt {
namespace {

std::string Contents(std::FILE* f) {
  std::fflush(f);
  std::rewind(f);
  std::string s;
  char buf[256];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof(buf), f)) > 0) s.append(buf, n);
  return s;
}

TEST(Progress, FormatShowsCountPercentAndEta) {
  const std::string s = Progress::Format("hull", 25, 100, 2.0, 20);
  EXPECT_EQ(s.substr(0, 27), "hull [#####...............]");
  EXPECT_NE(s.find("25/100"), std::string::npos);
  EXPECT_NE(s.find(" 25%"), std::string::npos);
  EXPECT_NE(s.find("eta 6.0 s"), std::string::npos);
  const std::string done = Progress::Format("hull", 100, 100, 8.0, 20);
  EXPECT_NE(done.find("[####################]"), std::string::npos);
  EXPECT_EQ(done.find("eta"), std::string::npos);
}

TEST(Progress, SilentWhenNotATerminal) {
  unsetenv("MMT_PROGRESS");
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  {
    Progress p("render", 10, f);
    EXPECT_FALSE(p.enabled());
    for (int i = 0; i < 10; ++i) p.Advance();
    EXPECT_EQ(p.done(), 10);
  }
  EXPECT_EQ(Contents(f), "");
  std::fclose(f);
}

TEST(Progress, ForcedOnDrawsAndEndsTheLine) {
  setenv("MMT_PROGRESS", "1", 1);
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  {
    Progress p("track", 4, f);
    EXPECT_TRUE(p.enabled());
    std::vector<std::thread> workers;
    for (int t = 0; t < 4; ++t) workers.emplace_back([&p] { p.Advance(); });
    for (auto& w : workers) w.join();
  }
  unsetenv("MMT_PROGRESS");
  const std::string out = Contents(f);
  EXPECT_NE(out.find("track ["), std::string::npos);
  EXPECT_NE(out.find("4/4 100%"), std::string::npos);
  EXPECT_EQ(out.back(), '\n');
  std::fclose(f);
}

TEST(Progress, EnvironmentCanSilenceIt) {
  setenv("MMT_PROGRESS", "0", 1);
  EXPECT_FALSE(Progress::ShouldDraw(stderr));
  unsetenv("MMT_PROGRESS");
}

}  // namespace
}  // namespace mmt
