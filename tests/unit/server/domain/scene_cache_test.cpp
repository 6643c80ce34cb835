// The scene cache and the data-set catalog: only the selected elements become geometry, a
// selection is built once, the memory bound evicts least recently used scenes, and bad names
// or files are refused.
#include "server/domain/scene_cache.h"

#include <gtest/gtest.h>

#include <fstream>

#include "core/geometry/dee_file.h"
#include "core/demo/demo_scenes.h"
#include "tests/unit/support/render_test_support.h"
#include "tests/unit/support/temp_dir.h"

namespace de {
namespace {

struct Fixture {
  TempDir dir;
  Fixture() {
    write_dee(dir.file("population.dee"), demo_scene("population"));
    write_dee(dir.file("helix.dee"), demo_scene("helix"));
    std::ofstream(dir.file("bad.dee")) << "not a dee file";
    std::ofstream(dir.file(".hidden.dee")) << "x";
  }
};

ElementSelection ids(std::vector<std::uint64_t> v) { return {false, std::move(v)}; }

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

TEST(SceneCache, BuildsOnlyTheSelectedElementsOnce) {
  Fixture f;
  DatasetCatalog c(f.dir.path());
  SceneCache cache(test_device(), {}, 1ull << 30);
  const auto pop = c.find("population");
  const auto first = pop->stats()[0].id, second = pop->stats()[1].id;
  const auto a = cache.get(pop, ids({first, second}));
  ASSERT_EQ(a->scene->elements().size(), 2u);
  EXPECT_EQ(a->scene->elements()[0].id, first);
  const auto b = cache.get(pop, ids({first, second}));
  EXPECT_EQ(a.get(), b.get());
  EXPECT_EQ(cache.builds(), 1u);
  EXPECT_EQ(cache.get(pop, {})->scene->elements().size(), 200u);
  EXPECT_EQ(cache.builds(), 2u);
  EXPECT_THROW(cache.get(pop, ids({123456789})), NotFound);
  EXPECT_EQ(cache.size(), 2u);  // the failed build is not kept
}

TEST(SceneCache, TubeletOptionsMakeTheirOwnScenes) {
  Fixture f;
  DatasetCatalog c(f.dir.path());
  SceneCache cache(test_device(), {}, 1ull << 30);
  const auto helix = c.find("helix");
  const auto plain = cache.get(helix, {});
  const auto open = cache.get(helix, {}, {JointMode::miter, false});
  const auto gap = cache.get(helix, {}, {JointMode::gap, true});
  const auto round = cache.get(helix, {}, {JointMode::round, true});
  EXPECT_EQ(cache.builds(), 4u);
  EXPECT_NE(plain.get(), open.get());
  EXPECT_EQ(cache.get(helix, {}, {JointMode::miter, true}).get(), plain.get()) << "the defaults are miter, closed";
  EXPECT_NE(plain->scene->tubelets().front().caps & Tubelet::kCapAtMin, 0);
  EXPECT_EQ(open->scene->tubelets().front().caps & Tubelet::kCapAtMin, 0);
  EXPECT_EQ(plain->scene->tubelets().front().vmin, 0.0f);  // joined: the first tubelet starts at its sample
  EXPECT_GT(gap->scene->tubelets().front().vmin, 0.0f);    // gap: shortened by ε
  std::size_t spheroids = 0;
  for (const Tubelet& tb : round->scene->tubelets()) spheroids += tb.joint.present();
  EXPECT_GT(spheroids, 0u);
}

TEST(SceneCache, EvictsLeastRecentlyUsedOverTheBound) {
  Fixture f;
  DatasetCatalog c(f.dir.path());
  const auto pop = c.find("population");
  const auto& st = pop->stats();
  SceneCache probe(test_device(), {}, 1ull << 30);
  const std::uint64_t one = probe.get(pop, ids({st[0].id}))->bytes;
  // Room for about three single-element scenes.
  SceneCache cache(test_device(), {}, 3 * one + one / 2);
  auto keep = cache.get(pop, ids({st[0].id}));
  cache.get(pop, ids({st[1].id}));
  cache.get(pop, ids({st[2].id}));
  cache.get(pop, ids({st[0].id}));  // touch: now the most recent
  cache.get(pop, ids({st[3].id}));  // evicts st[1], the least recent
  EXPECT_GE(cache.evictions(), 1u);
  EXPECT_LE(cache.bytes(), 3 * one + one / 2 + one);
  const std::uint64_t builds = cache.builds();
  cache.get(pop, ids({st[0].id}));
  EXPECT_EQ(cache.builds(), builds);  // still cached
  cache.get(pop, ids({st[1].id}));
  EXPECT_EQ(cache.builds(), builds + 1);  // was evicted
  EXPECT_EQ(keep->scene->elements().size(), 1u);  // an evicted scene in use stays valid
}

}  // namespace
}  // namespace de
