// The scene cache: only the selected elements become geometry, a selection is built once, the
// memory bound evicts least recently used scenes.
#include "server/domain/scene_cache.h"

#include <gtest/gtest.h>

#include "tests/unit/support/data_folder.h"
#include "tests/unit/support/render_test_support.h"

namespace de {
namespace {

using Fixture = DataFolder;

ElementSelection ids(std::vector<std::uint64_t> v) { return {false, std::move(v)}; }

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
  EXPECT_EQ(cache.builds(), builds + 1);          // was evicted
  EXPECT_EQ(keep->scene->elements().size(), 1u);  // an evicted scene in use stays valid
}

}  // namespace
}  // namespace de
