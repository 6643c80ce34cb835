// Built scenes (tubelets and their BVH) of the element selections that requests asked for,
// kept for the next request with the same selection and evicted least recently used first once
// their estimated memory passes the bound. A scene in use stays alive until its last user is
// done with it, even if evicted. Two requests for the same new selection build it once.
#pragma once

#include <cstdint>
#include <future>
#include <list>
#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "core/render/render_scene.h"
#include "protocol/cpp/render_request.h"
#include "server/domain/dataset_catalog.h"
#include "server/domain/domain_errors.h"

namespace de {

struct CachedScene {
  std::shared_ptr<const Dataset> dataset;
  std::unique_ptr<RenderScene> scene;
  std::uint64_t bytes = 0;  // estimate: tubelets, Embree's BVH (its memory monitor: 80 B a tubelet), samples
  double build_ms = 0;
  // Gives the freed memory back to the system (malloc_trim): what glibc keeps of a large scene
  // otherwise stays in the process, and scene after scene grew it far past the cache's bound.
  ~CachedScene();
};

class SceneCache {
 public:
  SceneCache(const EmbreeDevice& device, TubeletSettings tubelets, std::uint64_t max_bytes);

  // The scene of `selection` in `dataset`, built on first use. Throws NotFound naming "elements"
  // for an id the data set does not have (or a data set without elements), or DeeError.
  std::shared_ptr<const CachedScene> get(const std::shared_ptr<const Dataset>& dataset, const ElementSelection& selection,
                                         const TubeletOptions& options = {});

  std::uint64_t bytes() const;
  std::size_t size() const;
  std::uint64_t builds() const;
  std::uint64_t evictions() const;

 private:
  using Future = std::shared_future<std::shared_ptr<const CachedScene>>;
  struct Entry {
    Future scene;
    std::uint64_t bytes = 0;  // 0 until built
    std::uint64_t generation = 0;
    std::list<std::string>::iterator lru;
  };
  std::shared_ptr<const CachedScene> build(const std::shared_ptr<const Dataset>& dataset, const ElementSelection& selection,
                                           const TubeletOptions& options) const;
  // With lock_ held: evicts the least recently used scenes, but `keep` (the one just built) and
  // those still being built, until the cache is within its bound.
  void evict_over_bound(const std::string& keep);
  void drop(std::map<std::string, Entry>::iterator it);

  const EmbreeDevice& device_;
  TubeletSettings tubelets_;
  std::uint64_t max_bytes_;
  mutable std::mutex lock_;
  std::map<std::string, Entry> entries_;
  std::list<std::string> lru_;  // most recently used first
  std::uint64_t bytes_ = 0, builds_ = 0, evictions_ = 0, generations_ = 0;
};

// The cache key of a selection and its tubelet options.
std::string selection_key(const std::string& dataset, const ElementSelection& s, const TubeletOptions& o);

}  // namespace de
