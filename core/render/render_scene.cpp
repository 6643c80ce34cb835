#include "core/render/render_scene.h"

#include "core/geometry/element_stats.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

namespace de {

namespace {

// The centre of the box around every sample centre. Kept in double: local coordinates are then
// the same floats wherever in the world the elements are (a float origin 10⁵ cells out would be
// off by up to 4·10⁻³ cells, and the local coordinates rounded differently).
Vec3d frame_origin(const std::vector<const Element*>& elements) {
  Vec3d lo{HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi = -lo;
  for (const Element* e : elements)
    for (const Sample& s : e->samples) {
      lo = vmin(lo, s.c);
      hi = vmax(hi, s.c);
    }
  if (!(lo.x <= hi.x)) return {0, 0, 0};
  return 0.5 * (lo + hi);
}

// Every element's tubelets, in element order (the same array as one element after another on
// one thread), built in parallel over blocks of elements and gathered in parallel.
TubeletArray build_tubelets(const std::vector<const Element*>& elements, const TubeletSettings& settings, const Vec3d& origin) {
  constexpr std::size_t kBlock = 64;
  const std::size_t blocks = (elements.size() + kBlock - 1) / kBlock;
  std::vector<std::vector<Tubelet>> parts(blocks);
  tbb::parallel_for(std::size_t(0), blocks, [&](std::size_t b) {
    for (std::size_t i = b * kBlock; i < std::min(elements.size(), (b + 1) * kBlock); ++i)
      append_tubelets(*elements[i], std::uint32_t(i), settings, parts[b], origin);
  });
  return TubeletArray::gather(parts);
}

}  // namespace

RenderScene::RenderScene(const EmbreeDevice& device, const std::vector<const Element*>& elements, const TubeletSettings& settings,
                         GeometryKind kind, RTCSceneFlags flags, const SceneBuild& build)
    : kind_(kind), origin_(frame_origin(elements)) {
  elements_.reserve(elements.size());
  std::size_t samples = 0;
  for (const Element* e : elements) {
    elements_.push_back({e->id, linear_length(*e), scalar_difference(*e), std::uint32_t(samples)});
    samples += e->samples.size();
  }
  for (auto& v : sample_values_) v.reserve(samples);
  for (const Element* e : elements) {
    const std::vector<double> curvature = centre_line_curvatures(*e);
    for (std::size_t k = 0; k < e->samples.size(); ++k) {
      sample_values_[int(SampleQuantity::sigma)].push_back(float(e->samples[k].sigma));
      sample_values_[int(SampleQuantity::eccentricity)].push_back(float(section_eccentricity(e->samples[k])));
      sample_values_[int(SampleQuantity::curvature)].push_back(float(curvature[k]));
    }
  }

  scene_ = rtcNewScene(device.get());
  device.check("creating a scene");
  rtcSetSceneFlags(scene_, flags);
  rtcSetSceneBuildQuality(scene_, build.quality);
  if (kind == GeometryKind::tubelets) {
    TubeletArray tubelets = build_tubelets(elements, settings, origin_);
    if (!tubelets.empty()) {
      tubelets_ = std::make_unique<TubeletGeometry>(device, std::move(tubelets), build.leaf_tubelets, build.chain_area_ratio);
      rtcAttachGeometry(scene_, tubelets_->handle());
    }
  } else if (!elements.empty()) {
    curves_ = std::make_unique<RoundCurveGeometry>(device, elements, settings.min_radius, origin_);
    rtcAttachGeometry(scene_, curves_->handle());
  }
  rtcCommitScene(scene_);
  device.check("building the scene's BVH");
  if (tubelets_) tubelets_->scene_built();

  RTCBounds b;
  rtcGetSceneBounds(scene_, &b);
  bounds_ = {{b.lower_x, b.lower_y, b.lower_z}, {b.upper_x, b.upper_y, b.upper_z}};
  if (primitive_count() == 0) bounds_ = {{0, 0, 0}, {0, 0, 0}};
  const Vec3f diag = bounds_.hi - bounds_.lo;
  const float extent = std::max({std::fabs(bounds_.lo.x), std::fabs(bounds_.lo.y), std::fabs(bounds_.lo.z),
                                 std::fabs(bounds_.hi.x), std::fabs(bounds_.hi.y), std::fabs(bounds_.hi.z)});
  epsilon_ = 1e-5f * length(diag) + 4e-7f * extent;
}

RenderScene::~RenderScene() { rtcReleaseScene(scene_); }

Box3d RenderScene::bounds() const { return {origin_ + Vec3d(bounds_.lo), origin_ + Vec3d(bounds_.hi)}; }

HitSource RenderScene::source(unsigned primID) const {
  if (tubelets_) {
    const Tubelet& t = tubelets_->tubelets()[primID];
    return {t.element, t.segment};
  }
  return {curves_->element(primID), curves_->segment(primID)};
}

namespace {

struct SolidQuery {
  const RenderScene* scene;
  Vec3d p;
  std::optional<SolidPoint> found;
};

}  // namespace

bool RenderScene::point_query(RTCPointQueryFunctionArguments* args) {
  auto* q = static_cast<SolidQuery*>(args->userPtr);
  const RenderScene& scene = *q->scene;
  unsigned prim = args->primID;
  float u = 0;
  bool inside = false;
  if (scene.tubelets_) {
    inside = scene.tubelets_->contains(args->primID, q->p, prim, u);  // prim: the tubelet, not the leaf
  } else if (scene.curves_) {
    inside = scene.curves_->contains(args->primID, q->p, u);
  }
  if (inside && (!q->found || prim < q->found->prim)) q->found = SolidPoint{prim, u};
  return false;  // the query's radius stays 0
}

std::optional<SolidPoint> RenderScene::solid_at(const Vec3d& p) const {
  if (primitive_count() == 0) return std::nullopt;
  SolidQuery q{this, p, std::nullopt};
  RTCPointQuery query;
  query.x = float(p.x);
  query.y = float(p.y);
  query.z = float(p.z);
  query.radius = 0;
  query.time = 0;
  RTCPointQueryContext context;
  rtcInitPointQueryContext(&context);
  rtcPointQuery(scene_, &query, &context, &RenderScene::point_query, &q);
  return q.found;
}

std::size_t RenderScene::primitive_count() const {
  if (tubelets_) return tubelets_->tubelets().size();
  return curves_ ? curves_->segment_count() : 0;
}

std::size_t RenderScene::leaf_count() const {
  if (tubelets_) return tubelets_->leaves().size();
  return curves_ ? curves_->segment_count() : 0;
}

void RenderScene::count_kernel_calls(bool on) const {
  if (tubelets_) tubelets_->count_kernel_calls(on);
}

TubeletGeometry::KernelCalls RenderScene::kernel_calls() const {
  return tubelets_ ? tubelets_->kernel_calls() : TubeletGeometry::KernelCalls{};
}

void RenderScene::reset_kernel_calls() const {
  if (tubelets_) tubelets_->reset_kernel_calls();
}

std::size_t RenderScene::tubelet_bytes() const { return tubelets_ ? tubelets_->bytes() : 0; }

std::span<const Tubelet> RenderScene::tubelets() const { return tubelets_ ? tubelets_->tubelets() : std::span<const Tubelet>(); }

}  // namespace de
