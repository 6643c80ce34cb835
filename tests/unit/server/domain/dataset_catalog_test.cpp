// The data-set catalog: .dee files of the data folder, only regular files inside it (links
// followed only within it), messages naming files relative to it, a changed file a new version
// (whose scenes are built afresh).
#include "server/domain/dataset_catalog.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "server/domain/scene_cache.h"
#include "tests/unit/support/data_folder.h"
#include "tests/unit/support/render_test_support.h"

namespace de {
namespace {

using Fixture = DataFolder;

TEST(DatasetCatalog, ListsDeeFilesAndRefusesNamesThatLeaveTheFolder) {
  Fixture f;
  DatasetCatalog c(f.dir.path());
  ASSERT_EQ(c.list().size(), 3u);  // bad, helix, population (not the hidden one)
  EXPECT_TRUE(c.find("helix"));
  EXPECT_FALSE(c.find("../helix"));
  EXPECT_FALSE(c.find(".hidden"));
  EXPECT_FALSE(c.find("helix.dee"));
  EXPECT_FALSE(c.find(""));
  ASSERT_TRUE(c.find("bad"));
  EXPECT_TRUE(c.find("bad")->error().has_value());
  EXPECT_EQ(c.find("population")->stats().size(), 200u);
  EXPECT_THROW(DatasetCatalog(f.dir.file("helix.dee")), std::runtime_error);
}

TEST(DatasetCatalog, ServesOnlyFilesInsideTheFolder) {
  Fixture f;
  TempDir outside;
  write_dee(outside.file("secret.dee"), demo_scene("helix"));
  std::filesystem::create_symlink(outside.file("secret.dee"), f.dir.file("escape.dee"));
  std::filesystem::create_symlink("/etc/passwd", f.dir.file("passwd.dee"));
  std::filesystem::create_symlink(f.dir.file("helix.dee"), f.dir.file("alias.dee"));  // stays inside
  std::filesystem::create_directory(f.dir.file("folder.dee"));
  DatasetCatalog c(f.dir.path());
  EXPECT_FALSE(c.find("escape"));
  EXPECT_FALSE(c.find("passwd"));
  EXPECT_FALSE(c.find("folder"));
  ASSERT_TRUE(c.find("alias"));
  EXPECT_EQ(c.find("alias")->stats().size(), c.find("helix")->stats().size());
  EXPECT_EQ(c.list().size(), 4u);  // alias, bad, helix, population
}

TEST(DatasetCatalog, MessagesNameFilesRelativeToTheFolder) {
  Fixture f;
  DatasetCatalog c(f.dir.path());
  const auto error = c.find("bad")->error();
  ASSERT_TRUE(error);
  EXPECT_EQ(error->rfind("bad.dee: ", 0), 0u) << *error;
  EXPECT_EQ(error->find(f.dir.path().string()), std::string::npos) << *error;
}

TEST(DatasetCatalog, AChangedFileIsANewVersion) {
  Fixture f;
  DatasetCatalog c(f.dir.path());
  SceneCache cache(test_device(), {}, 1ull << 30);
  const auto before = c.find("helix");
  const auto old_scene = cache.get(before, {});
  EXPECT_EQ(c.find("helix"), before);  // unchanged: the same object

  // Replaced by rename (a new inode), as tools that write atomically do.
  write_dee(f.dir.file("new.tmp"), demo_scene("population"));
  std::filesystem::rename(f.dir.file("new.tmp"), f.dir.file("helix.dee"));
  const auto renamed = c.find("helix");
  ASSERT_NE(renamed, before);
  EXPECT_NE(renamed->version(), before->version());
  EXPECT_EQ(renamed->stats().size(), 200u);
  const auto new_scene = cache.get(renamed, {});
  EXPECT_NE(new_scene.get(), old_scene.get());
  EXPECT_EQ(new_scene->scene->elements().size(), 200u);
  EXPECT_EQ(old_scene->scene->elements().size(), before->stats().size());  // in use: still whole

  // Rewritten in place (the same inode, another size and time).
  write_dee(f.dir.file("source.tmp"), demo_scene("helix"));
  {
    std::ifstream in(f.dir.file("source.tmp"), std::ios::binary);
    std::ofstream out(f.dir.file("helix.dee"), std::ios::binary | std::ios::trunc);
    out << in.rdbuf();
  }
  const auto rewritten = c.find("helix");
  ASSERT_NE(rewritten, renamed);
  EXPECT_EQ(rewritten->stats().size(), before->stats().size());
}

}  // namespace
}  // namespace de
