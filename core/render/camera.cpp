#include "core/render/camera.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

namespace de {

namespace {
constexpr double kDegrees = std::numbers::pi / 180;
}

std::string check_camera(const Camera& c) {
  if (!isfinite(c.position) || !isfinite(c.target) || !isfinite(c.up)) return "camera position, target and up must be finite";
  auto within = [](const Vec3d& v) { return std::max({std::fabs(v.x), std::fabs(v.y), std::fabs(v.z)}) <= kMaxCameraCoordinate; };
  if (!within(c.position) || !within(c.target) || !within(c.up))
    return "camera position, target and up must lie within ±1e12 cells";
  if (!(c.fovy_degrees >= kMinFovyDegrees && c.fovy_degrees <= kMaxFovyDegrees))
    return "camera fovy must be in [0.001, 179.999] degrees";
  const Vec3d view = c.target - c.position;
  if (!(length(view) > 0)) return "camera position and target coincide";
  if (!(length(cross(normalize(view), c.up)) > 1e-6)) return "camera up is zero or parallel to the view direction";
  return {};
}

CameraRays::CameraRays(const Camera& c, int width, int height, const Vec3d& frame_origin) {
  origin_ = Vec3f(c.position - frame_origin);
  const Vec3d forward = normalize(c.target - c.position);
  const Vec3d right = normalize(cross(forward, c.up));
  const Vec3d up = cross(right, forward);
  const double half_h = std::tan(0.5 * c.fovy_degrees * kDegrees);
  const double half_w = half_h * double(width) / double(height);
  forward_ = Vec3f(forward);
  right_ = Vec3f(half_w * right);
  up_ = Vec3f(half_h * up);
  inv_w_ = 1.0f / float(width);
  inv_h_ = 1.0f / float(height);
}

Camera fit_to_bounds(const Box3d& box, double aspect, double fovy_degrees, Vec3d view_direction, Vec3d up) {
  // The nearest camera on the line through the box's centre along view_direction from which all
  // eight corners lie inside the frustum (the paper's "bounding box fits just inside the view").
  const Vec3d centre = 0.5 * (box.lo + box.hi);
  const Vec3d dir = normalize(view_direction);
  if (length(cross(dir, up)) < 1e-6) up = any_perpendicular(dir);
  const Vec3d right = normalize(cross(dir, up));
  const Vec3d true_up = cross(right, dir);
  const double tan_v = std::tan(0.5 * fovy_degrees * kDegrees), tan_h = tan_v * aspect;
  double distance = 0;
  for (int i = 0; i < 8; ++i) {
    const Vec3d corner{(i & 1) ? box.hi.x : box.lo.x, (i & 2) ? box.hi.y : box.lo.y, (i & 4) ? box.hi.z : box.lo.z};
    const Vec3d r = corner - centre;
    // With the camera at centre − d·dir the corner is at depth d + r·dir; it is inside when
    // |r·right| ≤ depth·tan_h and |r·up| ≤ depth·tan_v.
    const double along = dot(r, dir);
    distance = std::max({distance, std::fabs(dot(r, right)) / tan_h - along, std::fabs(dot(r, true_up)) / tan_v - along});
  }
  const double extent = length(box.hi - box.lo);
  distance = std::max(distance, 1e-3 * extent + 1e-6);
  return {centre - distance * dir, centre, up, fovy_degrees};
}

Camera orbit(const Camera& c, double angle) {
  // Rodrigues' rotation of the offset from the target about the unit up axis.
  const Vec3d k = normalize(c.up);
  const Vec3d r = c.position - c.target;
  const double cs = std::cos(angle), sn = std::sin(angle);
  const Vec3d rotated = cs * r + sn * cross(k, r) + (1 - cs) * dot(k, r) * k;
  Camera out = c;
  out.position = c.target + rotated;
  return out;
}

}  // namespace de
