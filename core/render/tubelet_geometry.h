// Tubelets as an Embree user geometry. In the manner of OSPRay's geometry types, this small
// host file owns the primitives and registers the callbacks; the math lives in
// tubelet_intersect.h (the kernel) and tubelet.h (bounds).
//
// The callbacks take ray packets of any width N (single rays are N = 1), leave lanes whose
// valid mask is not −1 untouched, and pass every candidate hit through the geometry's and the
// context's filter functions before committing it.
//
// Hit attributes: Ng is the outward normal, u the position along the tubelet's sample pair (0
// at the first sample, 1 at the next; Tubelet::pair_position), v is 1 on a cap and 0 on the
// wall; primID indexes tubelets(), one Embree primitive each.
#pragma once

#include <embree3/rtcore.h>
#include <tbb/enumerable_thread_specific.h>

#include <cstdint>
#include <vector>

#include "core/geometry/tubelet.h"
#include "core/render/embree_device.h"

namespace de {

class TubeletGeometry {
 public:
  // Creates and commits the geometry. The tubelets are kept here: Embree calls back into them.
  TubeletGeometry(const EmbreeDevice& device, std::vector<Tubelet> tubelets);
  ~TubeletGeometry();
  TubeletGeometry(const TubeletGeometry&) = delete;
  TubeletGeometry& operator=(const TubeletGeometry&) = delete;

  RTCGeometry handle() const { return geometry_; }
  const std::vector<Tubelet>& tubelets() const { return tubelets_; }
  // Whether tubelet `primID` holds point p (the scene's local frame, on the surface included);
  // if so, the position along its sample pair there.
  bool contains(unsigned primID, const Vec3d& p, float& u) const;

  // Counting kernel calls (ray–tubelet tests) for the benchmark; off unless switched on. `exact`
  // counts the calls that the float step 0 could not decide and left to the double kernel.
  struct KernelCalls {
    std::uint64_t tested = 0, exact = 0;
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
  // hits: the ray's current hits (intersection), null for occlusion.
  template <class Args>
  bool test_lanes(const Args* args, RTCRayN* rays, RTCHitN* hits, HitPacket& candidate, Lanes& lanes) const;

  static void bounds(const RTCBoundsFunctionArguments* args);
  static void intersect(const RTCIntersectFunctionNArguments* args);
  static void occluded(const RTCOccludedFunctionNArguments* args);

  std::vector<Tubelet> tubelets_;  // Embree's primitives
  bool counting_ = false;
  mutable tbb::enumerable_thread_specific<KernelCalls> calls_;
  RTCGeometry geometry_ = nullptr;
};

}  // namespace de
