#include "mmt/core/atomic_file.h"

#include <gtest/gtest.h>

#include <chrono>
#include <fstream>

#include "../support/temp_dir.h"
#include "mmt/core/error.h"
#include "mmt/core/text.h"

namespace mmt {
namespace {

int CountFiles(const std::filesystem::path& dir) {
  int n = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir)) ++n;
  return n;
}

TEST(AtomicFile, WritesCompleteFilesAndLeavesNoTemporary) {
  testing::TempDir dir;
  WriteFileAtomic(dir / "sub/out.txt", "hello\n");
  EXPECT_EQ(ReadTextFile(dir / "sub/out.txt"), "hello\n");
  EXPECT_EQ(CountFiles(dir / "sub"), 1);
  WriteFileAtomic(dir / "sub/out.txt", "replaced");
  EXPECT_EQ(ReadTextFile(dir / "sub/out.txt"), "replaced");
  EXPECT_EQ(CountFiles(dir / "sub"), 1);
}

TEST(AtomicFile, SameBytesLeaveTheFileAndItsTimeAlone) {
  testing::TempDir dir;
  const auto file = dir / "stamp.txt";
  WriteFileAtomic(file, "same content");
  const auto earlier = std::filesystem::file_time_type::clock::now() - std::chrono::hours(1);
  std::filesystem::last_write_time(file, earlier);
  WriteFileAtomic(file, "same content");
  EXPECT_EQ(std::filesystem::last_write_time(file), earlier) << "an unchanged rewrite keeps the time later stages' stamps name";
  EXPECT_EQ(CountFiles(dir.path()), 1) << "and leaves no temporary";
  WriteFileAtomic(file, "same contenT");  // same size, other bytes
  EXPECT_EQ(ReadTextFile(file), "same contenT");
  EXPECT_NE(std::filesystem::last_write_time(file), earlier);
  EXPECT_EQ(CountFiles(dir.path()), 1);
}

TEST(AtomicFile, UncommittedOutputVanishes) {
  testing::TempDir dir;
  {
    AtomicOutputFile out(dir / "image.png");
    EXPECT_EQ(out.temp_path().extension(), ".png");  // writers pick the format by extension
    std::ofstream(out.temp_path()) << "partial";
    EXPECT_EQ(CountFiles(dir.path()), 1);
  }  // a failure before Commit()
  EXPECT_EQ(CountFiles(dir.path()), 0);
  EXPECT_FALSE(std::filesystem::exists(dir / "image.png"));
}

TEST(AtomicFile, CommitWithoutContentIsAnError) {
  testing::TempDir dir;
  AtomicOutputFile out(dir / "x.txt");
  EXPECT_THROW(out.Commit(), Error);
}

TEST(AtomicFile, ExistingFileSurvivesAFailedRewrite) {
  testing::TempDir dir;
  WriteFileAtomic(dir / "keep.txt", "old");
  {
    AtomicOutputFile out(dir / "keep.txt");
    std::ofstream(out.temp_path()) << "new but never committed";
  }
  EXPECT_EQ(ReadTextFile(dir / "keep.txt"), "old");
}

}  // namespace
}  // namespace mmt
