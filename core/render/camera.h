// The perspective camera and the conventions of protocol/camera.md: how a pixel's ray is built,
// fitting a camera to a box, and orbiting.
#pragma once

#include <string>

#include "core/geometry/tubelet.h"
#include "core/util/vec3.h"

namespace de {

// World coordinates in double: a camera 10⁵ cells from the origin keeps its digits until it is
// expressed in a scene's local frame (CameraRays).
struct Camera {
  Vec3d position{0, 0, 1};
  Vec3d target{0, 0, 0};
  Vec3d up{0, 1, 0};
  double fovy_degrees = 45;  // vertical field of view
};

struct Box3d {
  Vec3d lo, hi;
};

// What a camera may be: its coordinates (position, target, up) within ±kMaxCameraCoordinate
// cells (a thousand times the data's own bound, Element's kMaxCoordinate, and far inside what
// Embree's rays hold), and its field of view within [kMinFovyDegrees, kMaxFovyDegrees].
inline constexpr double kMaxCameraCoordinate = 1e12;
inline constexpr double kMinFovyDegrees = 1e-3, kMaxFovyDegrees = 179.999;

// Returns "" if the camera can be used, else what is wrong with it.
std::string check_camera(const Camera& c);

// Precomputed per frame: the ray through image position (x, y) in pixels, where (0, 0) is the
// top-left corner of the top-left pixel and pixel (i, j) has its centre at (i + ½, j + ½), in
// the frame whose origin is `frame_origin` (a scene's local frame): the camera is moved there in
// double, before its rays become float.
class CameraRays {
 public:
  CameraRays(const Camera& c, int width, int height, const Vec3d& frame_origin = {0, 0, 0});
  // Direction of the ray through image position (x, y): to the image plane at distance 1, so
  // not of unit length (normalise it, or scale distances by its length).
  Vec3f plane_direction(float x, float y) const { return forward_ + (x * inv_w_ * 2 - 1) * right_ + (1 - y * inv_h_ * 2) * up_; }
  // Unit direction of the ray through image position (x, y).
  Vec3f direction(float x, float y) const { return normalize(plane_direction(x, y)); }
  const Vec3f& origin() const { return origin_; }

 private:
  Vec3f origin_, forward_, right_, up_;  // right_ and up_ scaled to the half-extent of the image plane
  float inv_w_, inv_h_;
};

// The camera looking at the box's centre from `view_direction` (pointing from the camera to
// the target), as close as it can be with the box's bounding sphere inside the view frustum.
Camera fit_to_bounds(const Box3d& box, double aspect, double fovy_degrees = 45, Vec3d view_direction = {-1, -0.75, -0.6},
                     Vec3d up = {0, 0, 1});

// The camera turned by `angle` radians about the line through its target along its up vector.
Camera orbit(const Camera& c, double angle);

}  // namespace de
