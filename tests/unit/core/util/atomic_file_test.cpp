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

// The one file in `dir` (a temporary, while an AtomicFile is open).
std::string only_entry(const TempDir& dir) {
  EXPECT_EQ(dir.entries(), 1u);
  return std::filesystem::directory_iterator(dir.path())->path().filename().string();
}

TEST(AtomicFile, TemporaryNamesOfBothMakersAreRecognised) {
  TempDir dir;
  for (const char* target : {"frame_00001.png", "frames.tar", "job.json", "noext", ".hidden", "a.tmp-1-2.png"}) {
    const std::string beside = std::filesystem::path(temporary_path_beside(dir.file(target))).filename().string();
    EXPECT_TRUE(is_temporary_name(beside)) << beside;
    AtomicFile open(dir.file(target));
    const std::string made = only_entry(dir);
    EXPECT_NE(made.find(kTemporaryMarker), std::string::npos) << made;
    EXPECT_TRUE(is_temporary_name(made)) << made;
  }
  EXPECT_TRUE(is_temporary_name(".frame_00001.tmp-4242-17.png"));
  EXPECT_TRUE(is_temporary_name(".frames.tmp-1-0.tar"));
  EXPECT_TRUE(is_temporary_name(".frame_00000.png.tmp-aZ09bY"));
}

TEST(AtomicFile, OrdinaryNamesAreNotTemporaries) {
  for (const char* name :
       {"frame_00001.png", "frames.tar", "job.json", ".hidden", "", ".", "..", "frames.tmp-1-2.tar", ".frames.tmp-.tar",
        ".frames.tmp-12.tar", ".frames.tmp-1-.tar", ".frames.tmp-x-2.tar", ".frames.tmp-1-2.tar.gz", ".tmp-1-2", ".tmp-abcdef",
        ".job.json.tmp-abcde", ".job.json.tmp-abcdefg", ".job.json.tmp-abc-ef", ".job.json.tmp-abcdef/x"}) {
    EXPECT_FALSE(is_temporary_name(name)) << '"' << name << '"';
  }
}

}  // namespace
}  // namespace de
