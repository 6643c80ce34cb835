// The same centre lines as Embree's native round linear curves (radius √(r1·r2) per sample):
// the peer that the tubelet renderer is benchmarked and checked against.
#pragma once

#include <embree3/rtcore.h>

#include <cstdint>
#include <vector>

#include "core/geometry/element.h"
#include "core/render/embree_device.h"

namespace de {

class RoundCurveGeometry {
 public:
  // One curve per element; radii below min_radius are raised to it, as the tubelet builder does.
  // Vertices relative to `origin` (the scene's local frame).
  RoundCurveGeometry(const EmbreeDevice& device, const std::vector<const Element*>& elements, double min_radius,
                     const Vec3d& origin);
  ~RoundCurveGeometry();
  RoundCurveGeometry(const RoundCurveGeometry&) = delete;
  RoundCurveGeometry& operator=(const RoundCurveGeometry&) = delete;

  RTCGeometry handle() const { return geometry_; }
  std::size_t segment_count() const { return element_.size(); }
  std::uint32_t element(unsigned primID) const { return element_[primID]; }
  std::uint32_t segment(unsigned primID) const { return segment_[primID]; }
  // Whether segment `primID` holds point p (the scene's local frame), and if so the curve
  // parameter there (0 at its first vertex, 1 at the next).
  bool contains(unsigned primID, const Vec3d& p, float& u) const;

 private:
  RTCGeometry geometry_ = nullptr;
  const float* vertices_ = nullptr;  // x, y, z, radius per vertex (Embree's buffer)
  const unsigned* first_vertex_ = nullptr;
  std::vector<std::uint32_t> element_, segment_;
};

}  // namespace de
