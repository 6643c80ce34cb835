#include "core/render/camera.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

namespace de {

namespace {
constexpr float kDegrees = std::numbers::pi_v<float> / 180;
}

std::string check_camera(const Camera& c) {
  if (!isfinite(c.position) || !isfinite(c.target) || !isfinite(c.up)) return "camera position, target and up must be finite";
  if (!(c.fovy_degrees > 0 && c.fovy_degrees < 180)) return "camera fovy must be in (0, 180) degrees";
  const Vec3f view = c.target - c.position;
  if (!(length(view) > 0)) return "camera position and target coincide";
  if (!(length(cross(normalize(view), c.up)) > 1e-6f)) return "camera up is zero or parallel to the view direction";
  return {};
}

CameraRays::CameraRays(const Camera& c, int width, int height) {
  origin_ = c.position;
  forward_ = normalize(c.target - c.position);
  const Vec3f right = normalize(cross(forward_, c.up));
  const Vec3f up = cross(right, forward_);
  const float half_h = std::tan(0.5f * c.fovy_degrees * kDegrees);
  const float half_w = half_h * float(width) / float(height);
  right_ = half_w * right;
  up_ = half_h * up;
  inv_w_ = 1.0f / float(width);
  inv_h_ = 1.0f / float(height);
}

Camera fit_to_bounds(const Box3f& box, float aspect, float fovy_degrees, Vec3f view_direction, Vec3f up) {
  // The nearest camera on the line through the box's centre along view_direction from which all
  // eight corners lie inside the frustum (the paper's "bounding box fits just inside the view").
  const Vec3f centre = 0.5f * (box.lo + box.hi);
  const Vec3f dir = normalize(view_direction);
  if (length(cross(dir, up)) < 1e-6f) up = any_perpendicular(dir);
  const Vec3f right = normalize(cross(dir, up));
  const Vec3f true_up = cross(right, dir);
  const float tan_v = std::tan(0.5f * fovy_degrees * kDegrees), tan_h = tan_v * aspect;
  float distance = 0;
  for (int i = 0; i < 8; ++i) {
    const Vec3f corner{(i & 1) ? box.hi.x : box.lo.x, (i & 2) ? box.hi.y : box.lo.y, (i & 4) ? box.hi.z : box.lo.z};
    const Vec3f r = corner - centre;
    // With the camera at centre − d·dir the corner is at depth d + r·dir; it is inside when
    // |r·right| ≤ depth·tan_h and |r·up| ≤ depth·tan_v.
    const float along = dot(r, dir);
    distance = std::max({distance, std::fabs(dot(r, right)) / tan_h - along, std::fabs(dot(r, true_up)) / tan_v - along});
  }
  const float extent = length(box.hi - box.lo);
  distance = std::max(distance, 1e-3f * extent + 1e-6f);
  return {centre - distance * dir, centre, up, fovy_degrees};
}

Camera orbit(const Camera& c, float angle) {
  // Rodrigues' rotation of the offset from the target about the unit up axis.
  const Vec3f k = normalize(c.up);
  const Vec3f r = c.position - c.target;
  const float cs = std::cos(angle), sn = std::sin(angle);
  const Vec3f rotated = cs * r + sn * cross(k, r) + (1 - cs) * dot(k, r) * k;
  Camera out = c;
  out.position = c.target + rotated;
  return out;
}

}  // namespace de
