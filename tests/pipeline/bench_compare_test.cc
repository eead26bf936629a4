// mmt bench all's two runs side by side (bench/all.h): the comparison table from two summaries,
// a malformed summary named by file and line, and the block placed at the top of the Markdown.

#include <gtest/gtest.h>

#include <fstream>

#include "../support/temp_dir.h"
#include "mmt/bench/all.h"
#include "mmt/core/error.h"

namespace mmt {
namespace {

void Write(const std::filesystem::path& p, const std::string& text) { std::ofstream(p) << text; }

TEST(BenchCompare, TableHasBothRunsAndTheirRatioInTheStagesOrder) {
  testing::TempDir dir;
  Write(dir / "a.csv", "stage,key,value\ntrack,mpjpe_mm,4\ntrack,ms_per_frame,92.5\nhull,hull_ms,12.5\nmodel,ms_total,240000\n");
  Write(dir / "b.csv", "stage,key,value\r\ntrack,mpjpe_mm,3\r\ntrack,ms_per_frame,30.8\r\nhull,hull_ms,5\r\nmesh,ms_total,300\r\n");
  const std::string t = bench::CompareBenchAll(dir / "a.csv", "before", dir / "b.csv", "after");
  EXPECT_NE(t.find("| stage | figure | before | after | after / before |"), std::string::npos) << t;
  EXPECT_NE(t.find("| track | MPJPE, mm | 4 | 3 | 0.75 |"), std::string::npos) << t;
  EXPECT_NE(t.find("| track | ms/frame | 92.5 | 30.8 | 0.333 |"), std::string::npos) << t;
  EXPECT_NE(t.find("| hull | one hull, ms | 12.5 | 5 | 0.4 |"), std::string::npos) << t;
  // A figure one run lacks: a dash, no ratio.
  EXPECT_NE(t.find("| model | model, ms | 240000 | - | - |"), std::string::npos) << t;
  EXPECT_NE(t.find("| mesh | mesh, ms | - | 300 | - |"), std::string::npos) << t;
  // Stages in the pipeline's order (hull before model before track before mesh), whatever the files'.
  EXPECT_LT(t.find("| hull |"), t.find("| model |"));
  EXPECT_LT(t.find("| model |"), t.find("| track |"));
  EXPECT_LT(t.find("| track |"), t.find("| mesh |"));
  // A figure neither run has is left out.
  EXPECT_EQ(t.find("| render |"), std::string::npos) << t;
}

TEST(BenchCompare, MalformedSummaryNamesFileAndLine) {
  testing::TempDir dir;
  Write(dir / "good.csv", "stage,key,value\ntrack,mpjpe_mm,3\n");
  Write(dir / "bad.csv", "stage,key,value\ntrack,mpjpe_mm,3\ntrack,ms_per_frame,fast\n");
  Write(dir / "header.csv", "stage;key;value\n");
  try {
    bench::CompareBenchAll(dir / "good.csv", "before", dir / "bad.csv", "after");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), (dir / "bad.csv").string());
    EXPECT_EQ(e.line(), 3);
    EXPECT_NE(std::string(e.what()).find("fast"), std::string::npos) << e.what();
  }
  EXPECT_THROW(bench::CompareBenchAll(dir / "header.csv", "before", dir / "good.csv", "after"), InputError);
  EXPECT_THROW(bench::CompareBenchAll(dir / "none.csv", "before", dir / "good.csv", "after"), InputError);
}

TEST(BenchCompare, BlockGoesAtTheTopOnceAndIsReplacedInPlace) {
  const std::string md = "# Benchmarks\n\nAn opening paragraph\nof two lines.\n\n## First section\n\ntext\n";
  const std::string once = bench::ReplaceComparisonBlock(md, "| a |\n");
  EXPECT_EQ(once,
            "# Benchmarks\n\nAn opening paragraph\nof two lines.\n\n<!-- bench all compared: begin -->\n| a |\n<!-- bench all compared: end -->\n\n"
            "## First section\n\ntext\n");
  const std::string twice = bench::ReplaceComparisonBlock(once, "| b |\n");
  EXPECT_EQ(twice, once.substr(0, once.find("| a |")) + "| b |\n" + once.substr(once.find("| a |") + 6));
  // Without a title: at the very top.
  EXPECT_EQ(bench::ReplaceComparisonBlock("plain\n", "| c |\n").rfind("<!-- bench all compared: begin -->", 0), 0u);
}

}  // namespace
}  // namespace mmt
