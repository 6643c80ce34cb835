// The perspective camera and the conventions of protocol/camera.md: how a pixel's ray is built,
// fitting a camera to a box, and orbiting.
#pragma once

#include <string>

#include "core/geometry/tubelet.h"
#include "core/util/vec3.h"

namespace de {

struct Camera {
  Vec3f position{0, 0, 1};
  Vec3f target{0, 0, 0};
  Vec3f up{0, 1, 0};
  float fovy_degrees = 45;  // vertical field of view
};

// Returns "" if the camera can be used, else what is wrong with it.
std::string check_camera(const Camera& c);

// Precomputed per frame: the ray through image position (x, y) in pixels, where (0, 0) is the
// top-left corner of the top-left pixel and pixel (i, j) has its centre at (i + ½, j + ½).
class CameraRays {
 public:
  CameraRays(const Camera& c, int width, int height);
  // Direction of the ray through image position (x, y): to the image plane at distance 1, so
  // not of unit length (normalise it, or scale distances by its length).
  Vec3f plane_direction(float x, float y) const {
    return forward_ + (x * inv_w_ * 2 - 1) * right_ + (1 - y * inv_h_ * 2) * up_;
  }
  // Unit direction of the ray through image position (x, y).
  Vec3f direction(float x, float y) const { return normalize(plane_direction(x, y)); }
  const Vec3f& origin() const { return origin_; }

 private:
  Vec3f origin_, forward_, right_, up_;  // right_ and up_ scaled to the half-extent of the image plane
  float inv_w_, inv_h_;
};

// The camera looking at the box's centre from `view_direction` (pointing from the camera to
// the target), as close as it can be with the box's bounding sphere inside the view frustum.
Camera fit_to_bounds(const Box3f& box, float aspect, float fovy_degrees = 45,
                     Vec3f view_direction = {-1, -0.75f, -0.6f}, Vec3f up = {0, 0, 1});

// The camera turned by `angle` radians about the line through its target along its up vector.
Camera orbit(const Camera& c, float angle);

}  // namespace de
