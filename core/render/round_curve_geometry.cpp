#include "core/render/round_curve_geometry.h"

#include <algorithm>
#include <cmath>

namespace de {

RoundCurveGeometry::RoundCurveGeometry(const EmbreeDevice& device, const std::vector<const Element*>& elements,
                                       double min_radius, const Vec3d& origin) {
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
  auto* flags = static_cast<unsigned char*>(
      rtcSetNewGeometryBuffer(geometry_, RTC_BUFFER_TYPE_FLAGS, 0, RTC_FORMAT_UCHAR, 1, segments));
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
}

RoundCurveGeometry::~RoundCurveGeometry() { rtcReleaseGeometry(geometry_); }

}  // namespace de
