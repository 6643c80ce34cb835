#include "core/render/round_curve_geometry.h"

#include <algorithm>
#include <cmath>

namespace de {

RoundCurveGeometry::RoundCurveGeometry(const EmbreeDevice& device, const std::vector<const Element*>& elements, double min_radius,
                                       const Vec3d& origin) {
  std::size_t vertices = 0, segments = 0;
  for (const Element* e : elements) {
    vertices += e->samples.size();
    segments += e->samples.size() - 1;
  }
  geometry_ = rtcNewGeometry(device.get(), RTC_GEOMETRY_TYPE_ROUND_LINEAR_CURVE);
  device.check("creating the round-curve geometry");
  auto* v = static_cast<float*>(
      rtcSetNewGeometryBuffer(geometry_, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT4, 4 * sizeof(float), vertices));
  auto* index = static_cast<unsigned*>(
      rtcSetNewGeometryBuffer(geometry_, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT, sizeof(unsigned), segments));
  auto* flags =
      static_cast<unsigned char*>(rtcSetNewGeometryBuffer(geometry_, RTC_BUFFER_TYPE_FLAGS, 0, RTC_FORMAT_UCHAR, 1, segments));
  device.check("allocating the round-curve buffers");
  element_.reserve(segments);
  segment_.reserve(segments);
  std::size_t vi = 0, si = 0;
  for (std::size_t e = 0; e < elements.size(); ++e) {
    const auto& samples = elements[e]->samples;
    const std::size_t first = vi;
    for (const Sample& s : samples) {
      const Vec3d c = s.c - origin;
      v[4 * vi + 0] = float(c.x);
      v[4 * vi + 1] = float(c.y);
      v[4 * vi + 2] = float(c.z);
      v[4 * vi + 3] = float(std::sqrt(std::max(s.r1, min_radius) * std::max(s.r2, min_radius)));
      ++vi;
    }
    for (std::size_t k = 0; k + 1 < samples.size(); ++k, ++si) {
      index[si] = unsigned(first + k);
      flags[si] = (k > 0 ? RTC_CURVE_FLAG_NEIGHBOR_LEFT : 0) | (k + 2 < samples.size() ? RTC_CURVE_FLAG_NEIGHBOR_RIGHT : 0);
      element_.push_back(std::uint32_t(e));
      segment_.push_back(std::uint32_t(k));
    }
  }
  rtcCommitGeometry(geometry_);
  device.check("committing the round-curve geometry");
  vertices_ = v;
  first_vertex_ = index;
}

// A round linear segment is the union of the spheres swept from one vertex to the next with the
// radius interpolated linearly (the convex hull of the two end spheres). In the plane through
// the axis, with p at x along the axis and y off it, the distance to the sphere at parameter s
// less its radius is convex in s; its minimum lies where the axis offset x − s·L equals
// −k·y/√(1 − k²), k = (r_b − r_a)/L (clamped to the segment), unless one end sphere holds the
// other (|k| ≥ 1).
bool RoundCurveGeometry::contains(unsigned primID, const Vec3d& p, float& u) const {
  const float* va = vertices_ + 4 * first_vertex_[primID];
  const float* vb = va + 4;
  const Vec3d a{va[0], va[1], va[2]}, b{vb[0], vb[1], vb[2]};
  const double ra = va[3], rb = vb[3];
  const Vec3d q = p - a, d = b - a;
  const double len = length(d);
  auto inside_at = [&](double s) { return length(q - s * d) <= ra + s * (rb - ra); };
  double s = 0;
  if (len > 0 && std::fabs(rb - ra) < len) {
    const double k = (rb - ra) / len, x = dot(q, d) / len;
    const double y = std::sqrt(std::max(0.0, dot(q, q) - x * x));
    s = std::clamp((x + k * y / std::sqrt(1 - k * k)) / len, 0.0, 1.0);
  } else {
    s = rb > ra ? 1 : 0;  // the larger end sphere holds the whole segment
  }
  if (!inside_at(s)) return false;
  u = float(s);
  return true;
}

RoundCurveGeometry::~RoundCurveGeometry() { rtcReleaseGeometry(geometry_); }

}  // namespace de
