// Tubelets as an Embree user geometry. In the manner of OSPRay's geometry types, this small
// host file owns the primitives and registers the callbacks; the math lives in
// tubelet_intersect.h (the kernel) and tubelet.h (bounds).
//
// The callbacks take ray packets of any width N (single rays are N = 1), leave lanes whose
// valid mask is not −1 untouched, and pass every candidate hit through the geometry's and the
// context's filter functions before committing it.
//
// Embree's primitives are leaves: runs of up to `leaf_tubelets` consecutive tubelets of one
// element (a chain along its centre line), each leaf's box the union of its tubelets' boxes and
// its callback testing them all, so that a ray pays one callback and one box per leaf where it
// paid one per tubelet. A leaf of 1 is one primitive per tubelet, its float reject scalar; a
// leaf of several rejects for all its tubelets at once (chain_reject.h) and runs the exact
// kernel on the ones left.
//
// Hit attributes: Ng is the outward normal, u the position along the tubelet's sample pair (0
// at the first sample, 1 at the next; Tubelet::pair_position), v is 1 on a cap and 0 on the
// wall; primID indexes tubelets() (the tubelet hit, not the leaf).
#pragma once

#include <embree3/rtcore.h>
#include <tbb/enumerable_thread_specific.h>

#include <cstdint>
#include <span>
#include <vector>

#include "core/geometry/chain_reject.h"
#include "core/geometry/tubelet.h"
#include "core/render/embree_device.h"
#include "core/render/tubelet_array.h"

namespace de {

inline constexpr unsigned kMaxLeafTubelets = kChainLanes;
inline constexpr unsigned kDefaultLeafTubelets = kChainLanes;
// Tubelets chain into a leaf where its box, by surface area, is at most this share of their
// boxes apart. A chain's test costs more than a single tubelet's (its vectors, seven cache lines
// of frames): measured on the DNS and 20,000-DE populations and the helix (docs/decisions.md),
// chaining only where the union saves a quarter of the area halves the DNS frame and leaves the
// others as they were, where chaining at any saving (a ratio of 1) made them 8–16% slower.
// Infinity chains every run of leaf_tubelets.
inline constexpr float kChainAreaRatio = 0.75f;

class TubeletGeometry {
 public:
  // Creates and commits the geometry. The tubelets are kept here: Embree calls back into them.
  // leaf_tubelets ∈ [1, kMaxLeafTubelets], chain_area_ratio ≥ 0.
  TubeletGeometry(const EmbreeDevice& device, TubeletArray tubelets, unsigned leaf_tubelets = kDefaultLeafTubelets,
                  float chain_area_ratio = kChainAreaRatio);
  ~TubeletGeometry();
  TubeletGeometry(const TubeletGeometry&) = delete;
  TubeletGeometry& operator=(const TubeletGeometry&) = delete;

  RTCGeometry handle() const { return geometry_; }
  std::span<const Tubelet> tubelets() const { return tubelets_.span(); }
  // Embree's primitives: leaf l holds tubelets [first, first + count); a leaf of several has
  // its chain reject at `chain` of the chains of its length (up to kShortChainLanes, or more).
  struct Leaf {
    std::uint32_t first = 0;
    std::uint8_t count = 0;   // ≤ kMaxLeafTubelets
    bool any_joint = false;   // a tubelet of a chain has a round joint
    std::uint32_t chain = 0;  // 12 bytes
  };
  const std::vector<Leaf>& leaves() const { return leaves_; }
  // What the callbacks read: tubelets, leaves and chain rejects (and the leaves' boxes, until
  // the scene is built).
  std::size_t bytes() const {
    return tubelets_.size() * sizeof(Tubelet) + leaves_.size() * sizeof(Leaf) +
           chains_.size() * sizeof(ChainReject<kChainLanes>) + short_chains_.size() * sizeof(ChainReject<kShortChainLanes>) +
           leaf_boxes_.size() * sizeof(Box3f);
  }
  // Leaf l's box, the union of its tubelets' (tubelet_bounds): what Embree's bounds callback
  // gives. Held since the constructor computed it, until scene_built(); computed anew after.
  Box3f leaf_bounds(unsigned leaf) const;
  // The scene holding this geometry has built its BVH: the leaves' boxes are let go.
  void scene_built();
  // The lowest tubelet of leaf `leaf` that holds point p (the scene's local frame, on the
  // surface included), and the position along its sample pair there.
  bool contains(unsigned leaf, const Vec3d& p, unsigned& tubelet, float& u) const;

  // Counting for the benchmark; off unless switched on. `callbacks`: lanes Embree handed to a
  // leaf's callback; `tested`: ray–tubelet tests (kernel calls); `exact`: the tests that the
  // float step 0 could not decide and left to the double kernel.
  struct KernelCalls {
    std::uint64_t callbacks = 0, tested = 0, exact = 0;
  };
  void count_kernel_calls(bool on) { counting_ = on; }
  KernelCalls kernel_calls() const;
  void reset_kernel_calls();

 private:
  // Embree hands packets of at most 16 rays to user geometry callbacks.
  static constexpr unsigned kMaxPacket = 16;
  // Room for an RTCHitN of up to kMaxPacket lanes (fields are laid out with stride N).
  struct alignas(64) HitPacket {
    float data[sizeof(RTCHit16) / sizeof(float)];
    RTCHitN* get() { return reinterpret_cast<RTCHitN*>(data); }
  };
  struct Lanes {
    int filter_valid[kMaxPacket];
    float old_tfar[kMaxPacket];
    bool had_candidate[kMaxPacket];
  };
  // The float reject for all tubelets of a leaf at once: per lane, maybe has bit k set if the
  // ray may hit the leaf's k-th tubelet, and entry[k] a distance it does not hit it before.
  struct ChainStep0 {
    std::uint32_t maybe[kMaxPacket];
    float entry[kMaxPacket][kChainLanes];
  };
  // Tests tubelet `primID` against the lanes whose `valid` is −1; hits: the rays' current hits
  // (intersection), null for occlusion. step0: null, or the chain's float reject done for the
  // lanes already, primID its k-th tubelet; the exact kernel runs where the ray still reaches
  // the entry.
  template <class Args>
  bool test_lanes(const Args* args, unsigned primID, const int* valid, const ChainStep0* step0, unsigned k, RTCRayN* rays,
                  RTCHitN* hits, HitPacket& candidate, Lanes& lanes, KernelCalls& calls) const;
  template <class Args>
  void chain_step0(const Args* args, const int* valid, RTCRayN* rays, ChainStep0& step0, KernelCalls& calls) const;
  // The lanes whose bit k of `maybe` is set; false if none.
  static bool lanes_for(const std::uint32_t* maybe, unsigned k, unsigned N, int* valid);

  void add_counts(const KernelCalls& c) const;
  static void bounds(const RTCBoundsFunctionArguments* args);
  static void intersect(const RTCIntersectFunctionNArguments* args);
  static void occluded(const RTCOccludedFunctionNArguments* args);

  TubeletArray tubelets_;
  std::vector<Leaf> leaves_;                                 // Embree's primitives
  std::vector<ChainReject<kChainLanes>> chains_;             // one per leaf of more than kShortChainLanes
  std::vector<ChainReject<kShortChainLanes>> short_chains_;  // one per leaf of 2 to kShortChainLanes
  std::vector<Box3f> leaf_boxes_;                            // per leaf, until scene_built()
  bool counting_ = false;
  mutable tbb::enumerable_thread_specific<KernelCalls> calls_;
  RTCGeometry geometry_ = nullptr;
};

}  // namespace de
