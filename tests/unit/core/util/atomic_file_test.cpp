#include "core/util/atomic_file.h"

#include <gtest/gtest.h>

#include <fstream>
#include <iterator>

#include "tests/unit/support/temp_dir.h"

namespace de {
namespace {

std::string read(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

TEST(AtomicFile, CommitPutsTheWholeFileInPlace) {
  TempDir dir;
  AtomicFile f(dir.file("a.bin"));
  f.append(".....world", 10);
  f.overwrite(0, "hello", 5);
  EXPECT_EQ(f.size(), 10u);
  EXPECT_FALSE(std::filesystem::exists(dir.file("a.bin"))) << "nothing under the final name before commit";
  f.commit();
  EXPECT_EQ(read(dir.file("a.bin")), "helloworld");
  EXPECT_EQ(dir.entries(), 1u);
}

TEST(AtomicFile, UncommittedLeavesTheOldFileAndNoTemporary) {
  TempDir dir;
  write_file_atomically(dir.file("keep.txt"), "old", 3);
  {
    AtomicFile f(dir.file("keep.txt"));
    f.append("new contents", 12);
  }  // destroyed without commit: as if an exception had passed
  EXPECT_EQ(read(dir.file("keep.txt")), "old");
  EXPECT_EQ(dir.entries(), 1u);
}

TEST(AtomicFile, ErrorsNameTheTarget) {
  TempDir dir;
  const std::string bad = dir.file("no/such/folder/x.bin");
  try {
    AtomicFile f(bad);
    FAIL() << "created a file in a missing folder";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find(bad), std::string::npos) << e.what();
  }
  AtomicFile f(dir.file("y.bin"));
  f.append("ab", 2);
  EXPECT_THROW(f.overwrite(1, "xyz", 3), FileError) << "past the bytes written";
  f.commit();
  EXPECT_THROW(f.append("c", 1), FileError) << "after commit";
}

}  // namespace
}  // namespace de
