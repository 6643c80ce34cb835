// A renderable scene: the chosen elements only, as tubelets (or, for comparison, as Embree's
// native round curves), in one Embree BVH. Elements the scene was not asked for are never
// turned into geometry.
//
// The geometry lives in a local frame centred on the elements' bounding box (origin()), so that
// float keeps its digits for elements far from the world origin; cameras and pick rays are
// moved into it in double (CameraRays), and world positions come back as origin() + local.
#pragma once

#include <embree3/rtcore.h>

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "core/geometry/tubelet.h"
#include "core/render/camera.h"
#include "core/render/embree_device.h"
#include "core/render/round_curve_geometry.h"
#include "core/render/tubelet_geometry.h"

namespace de {

enum class GeometryKind { tubelets, round_curves };

// What the renderer and picking need to know of each element in the scene.
struct SceneElement {
  std::uint64_t id = 0;
  double linear_length = 0;        // distance between the first and last centre (the extrema)
  double scalar_difference = 0;    // phi_max − phi_min
  std::uint32_t first_sample = 0;  // where its samples start in the scene's per-sample quantities
};

// What varies along the elements, one value per sample, for colouring (element_stats.h).
enum class SampleQuantity { sigma, eccentricity, curvature };

// Where a hit came from: position in RenderScene::elements() and sample pair (k, k+1).
struct HitSource {
  std::uint32_t element = 0;
  std::uint32_t segment = 0;
};

// A point inside an element's solid: the primitive holding it (as a hit's primID: source()
// tells the element and sample pair) and the position along the pair there.
struct SolidPoint {
  unsigned prim = 0;
  float u = 0;
};

// How the BVH is built: Embree's build quality (HIGH: a better tree for long renders, slower to
// build; MEDIUM/LOW: faster builds for interactive scene changes).
struct SceneBuild {
  RTCBuildQuality quality = RTC_BUILD_QUALITY_HIGH;
  unsigned leaf_tubelets = kDefaultLeafTubelets;  // consecutive tubelets of an element per Embree primitive
  float chain_area_ratio = kChainAreaRatio;       // ... where their boxes overlap this much (TubeletGeometry)
};

class RenderScene {
 public:
  // `elements` are borrowed only during construction.
  RenderScene(const EmbreeDevice& device, const std::vector<const Element*>& elements, const TubeletSettings& settings,
              GeometryKind kind = GeometryKind::tubelets, RTCSceneFlags flags = RTC_SCENE_FLAG_NONE,
              const SceneBuild& build = {});
  ~RenderScene();
  RenderScene(const RenderScene&) = delete;
  RenderScene& operator=(const RenderScene&) = delete;

  RTCScene handle() const { return scene_; }
  GeometryKind kind() const { return kind_; }
  const std::vector<SceneElement>& elements() const { return elements_; }
  HitSource source(unsigned primID) const;
  // The primitive whose solid holds p (local frame, surface included; the lowest primID where
  // neighbours overlap, so the answer does not depend on how Embree traverses), or none.
  std::optional<SolidPoint> solid_at(const Vec3d& p) const;
  // A quantity at every sample of every element, element after element (SceneElement::first_sample).
  const std::vector<float>& sample_values(SampleQuantity q) const { return sample_values_[int(q)]; }
  // The local frame's origin in world coordinates.
  const Vec3d& origin() const { return origin_; }
  // The BVH's box, in the local frame and in world coordinates.
  Box3f local_bounds() const { return bounds_; }
  Box3d bounds() const;
  std::size_t primitive_count() const;  // tubelets or curve segments
  std::size_t leaf_count() const;       // Embree's primitives: leaves of tubelets, or curve segments
  // Offset for rays leaving a surface (shadow and AO rays): relative to the scene's size.
  float ray_epsilon() const { return epsilon_; }
  // The tubelets, when kind() is tubelets (empty otherwise).
  std::span<const Tubelet> tubelets() const;
  // Bytes the tubelet geometry holds for Embree's callbacks (tubelets, leaves, chain rejects);
  // Embree's own (BVH, buffers) are EmbreeDevice::bytes_in_use.
  std::size_t tubelet_bytes() const;
  // Kernel calls of the tubelets (the benchmark's counter; 0 for curves or unless switched on).
  void count_kernel_calls(bool on) const;
  TubeletGeometry::KernelCalls kernel_calls() const;
  void reset_kernel_calls() const;

 private:
  static bool point_query(RTCPointQueryFunctionArguments* args);
  GeometryKind kind_;
  RTCScene scene_ = nullptr;
  std::unique_ptr<TubeletGeometry> tubelets_;
  std::unique_ptr<RoundCurveGeometry> curves_;
  std::vector<SceneElement> elements_;
  std::array<std::vector<float>, 3> sample_values_;
  Vec3d origin_{0, 0, 0};
  Box3f bounds_;
  float epsilon_ = 0;
};

}  // namespace de
