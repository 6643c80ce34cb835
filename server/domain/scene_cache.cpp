#include "server/domain/scene_cache.h"

#include <malloc.h>

#include <chrono>
#include <functional>

namespace de {

CachedScene::~CachedScene() {
  scene.reset();
  ::malloc_trim(0);
}

std::string selection_key(const std::string& dataset, const ElementSelection& s, const TubeletOptions& o) {
  const std::string geometry = "|" + std::string(joint_mode_name(o.joints)) + (o.closed_ends ? "|closed" : "|open");
  if (s.all) return dataset + geometry + "|all";
  // Long lists are keyed by a hash of the ids plus their count (a collision would need the same
  // count too; the key also holds the first and last id).
  std::uint64_t h = 1469598103934665603ull;
  for (std::uint64_t id : s.ids) h = (h ^ id) * 1099511628211ull;
  return dataset + geometry + "|" + std::to_string(s.ids.size()) + ":" + std::to_string(s.ids.front()) + "-" +
         std::to_string(s.ids.back()) + ":" + std::to_string(h);
}

SceneCache::SceneCache(const EmbreeDevice& device, TubeletSettings tubelets, std::uint64_t max_bytes)
    : device_(device), tubelets_(tubelets), max_bytes_(max_bytes) {}

std::shared_ptr<const CachedScene> SceneCache::build(const std::shared_ptr<const Dataset>& dataset,
                                                     const ElementSelection& selection, const TubeletOptions& options) const {
  const auto t0 = std::chrono::steady_clock::now();
  const DeeReader& reader = dataset->reader();
  std::vector<Element> elements;
  if (selection.all) {
    elements.reserve(reader.index().size());
    for (std::size_t i = 0; i < reader.index().size(); ++i) elements.push_back(reader.load(i));
  } else {
    elements.reserve(selection.ids.size());
    for (std::uint64_t id : selection.ids) {
      const auto pos = reader.find(id);
      if (!pos) throw NotFound("elements", "no element with id " + std::to_string(id) + " in data set '" + dataset->name() + "'");
      elements.push_back(reader.load(*pos));
    }
  }
  if (elements.empty()) throw NotFound("elements", "data set '" + dataset->name() + "' has no elements");
  std::vector<const Element*> ptrs;
  for (const Element& e : elements) ptrs.push_back(&e);
  auto out = std::make_shared<CachedScene>();
  out->dataset = dataset;
  TubeletSettings settings = tubelets_;
  settings.joints = options.joints;
  settings.closed_ends = options.closed_ends;
  out->scene = std::make_unique<RenderScene>(device_, ptrs, settings);
  // The tubelet geometry's arrays; Embree's BVH takes about 80 bytes a primitive (a leaf; its
  // memory monitor); each sample has three quantities for colouring.
  constexpr std::size_t kBvhBytesPerPrimitive = 80;
  out->bytes = out->scene->tubelet_bytes() + out->scene->leaf_count() * kBvhBytesPerPrimitive +
               sizeof(SceneElement) * elements.size() +
               3 * sizeof(float) * out->scene->sample_values(SampleQuantity::sigma).size();
  out->build_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

std::shared_ptr<const CachedScene> SceneCache::get(const std::shared_ptr<const Dataset>& dataset,
                                                   const ElementSelection& selection, const TubeletOptions& options) {
  // Per version of the file: a changed file is built afresh, never mixed with the old one.
  const std::string key = selection_key(dataset->name() + "@" + std::to_string(dataset->version()), selection, options);
  std::promise<std::shared_ptr<const CachedScene>> promise;
  Future future;
  std::uint64_t generation = 0;
  bool ours = false;
  {
    std::lock_guard<std::mutex> g(lock_);
    auto it = entries_.find(key);
    if (it != entries_.end() && it->second.bytes > 0 && it->second.scene.get()->dataset != dataset) {
      drop(it);  // the file changed since this scene was built
      it = entries_.end();
    }
    if (it != entries_.end()) {
      lru_.splice(lru_.begin(), lru_, it->second.lru);
      future = it->second.scene;
    } else {
      lru_.push_front(key);
      future = promise.get_future().share();
      generation = ++generations_;
      entries_[key] = {future, 0, generation, lru_.begin()};
      ours = true;
    }
  }
  if (ours) {
    try {
      const std::shared_ptr<const CachedScene> built = build(dataset, selection, options);
      promise.set_value(built);
      std::lock_guard<std::mutex> g(lock_);
      ++builds_;
      if (auto it = entries_.find(key); it != entries_.end() && it->second.generation == generation) {
        it->second.bytes = built->bytes;
        bytes_ += built->bytes;
        evict_over_bound(key);
      }
    } catch (...) {
      promise.set_exception(std::current_exception());
      std::lock_guard<std::mutex> g(lock_);  // a failed build is not kept
      if (auto it = entries_.find(key); it != entries_.end() && it->second.generation == generation) drop(it);
    }
  }
  return future.get();
}

void SceneCache::drop(std::map<std::string, Entry>::iterator it) {
  bytes_ -= it->second.bytes;
  lru_.erase(it->second.lru);
  entries_.erase(it);
}

void SceneCache::evict_over_bound(const std::string& keep) {
  // Oldest first. The scene just built stays even if it alone is over the bound (else it would
  // be built anew for every frame), and scenes still being built (bytes 0) are left alone.
  for (auto key = lru_.end(); bytes_ > max_bytes_ && key != lru_.begin();) {
    --key;
    auto it = entries_.find(*key);
    if (it->second.bytes == 0 || *key == keep) continue;
    ++evictions_;
    const auto older = std::next(key);
    drop(it);
    key = older;
  }
}

std::uint64_t SceneCache::bytes() const {
  std::lock_guard<std::mutex> g(lock_);
  return bytes_;
}

std::size_t SceneCache::size() const {
  std::lock_guard<std::mutex> g(lock_);
  return entries_.size();
}

std::uint64_t SceneCache::builds() const {
  std::lock_guard<std::mutex> g(lock_);
  return builds_;
}

std::uint64_t SceneCache::evictions() const {
  std::lock_guard<std::mutex> g(lock_);
  return evictions_;
}

}  // namespace de
