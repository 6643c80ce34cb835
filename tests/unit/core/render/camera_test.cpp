// Camera conventions (protocol/camera.md): pixel centres, vertical field of view, rows
// top-down; fitting to a box; orbiting.
#include "core/render/camera.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace de {
namespace {

constexpr float kPi = std::numbers::pi_v<float>;

// Where a world point lands in the image (pixel coordinates, (0,0) top-left corner).
bool project(const Camera& c, int w, int h, const Vec3d& p, float& x, float& y) {
  const Vec3d f = normalize(c.target - c.position), r = normalize(cross(f, c.up)), u = cross(r, f);
  const Vec3d d = p - c.position;
  const double z = dot(d, f);
  if (z <= 0) return false;
  const double th = std::tan(0.5 * c.fovy_degrees * kPi / 180), tw = th * double(w) / double(h);
  x = float((dot(d, r) / (z * tw) + 1) * 0.5 * double(w));
  y = float((1 - dot(d, u) / (z * th)) * 0.5 * double(h));
  return true;
}

TEST(Camera, CentreOfTheImageLooksAtTheTarget) {
  const Camera c{{0, -10, 0}, {0, 0, 0}, {0, 0, 1}, 60};
  const CameraRays rays(c, 640, 480);
  const Vec3f d = rays.direction(320, 240);
  EXPECT_NEAR(d.y, 1.0f, 1e-6f);
  EXPECT_NEAR(d.x, 0.0f, 1e-6f);
}

TEST(Camera, VerticalFieldOfViewAndRowsTopDown) {
  const Camera c{{0, 0, 0}, {0, 1, 0}, {0, 0, 1}, 90};
  const CameraRays rays(c, 200, 100);
  // The top edge of the image (y = 0) is 45° above the view direction; x grows to the right.
  const Vec3f top = rays.direction(100, 0);
  EXPECT_NEAR(std::atan2(top.z, top.y), kPi / 4, 1e-6f);
  const Vec3f right = rays.direction(200, 50);
  EXPECT_GT(right.x, 0);
  EXPECT_NEAR(std::atan2(right.x, right.y), std::atan(2.0f), 1e-6f);  // aspect 2: tan(half width) = 2
  // Pixel (0, 0) is sampled at its centre (0.5, 0.5).
  float x, y;
  ASSERT_TRUE(project(c, 200, 100, c.position + Vec3d(rays.direction(0.5f, 0.5f)), x, y));
  EXPECT_NEAR(x, 0.5f, 1e-4f);
  EXPECT_NEAR(y, 0.5f, 1e-4f);
}

TEST(Camera, FitToBoundsKeepsEveryCornerInsideAndTouchesAnEdge) {
  const Box3d box{{-3, 10, 2}, {5, 14, 30}};
  for (const Vec3d view : {Vec3d{-1, -0.75, -0.6}, Vec3d{0, 1, 0}, Vec3d{1, 0, -0.2}}) {
    const Camera c = fit_to_bounds(box, 4.0 / 3, 45, view);
    float min_margin = 1e9f;
    for (int i = 0; i < 8; ++i) {
      const Vec3d p{(i & 1) ? box.hi.x : box.lo.x, (i & 2) ? box.hi.y : box.lo.y, (i & 4) ? box.hi.z : box.lo.z};
      float x, y;
      ASSERT_TRUE(project(c, 1024, 768, p, x, y));
      EXPECT_GE(x, -0.01f);
      EXPECT_LE(x, 1024.01f);
      EXPECT_GE(y, -0.01f);
      EXPECT_LE(y, 768.01f);
      min_margin = std::min({min_margin, x, 1024 - x, y, 768 - y});
    }
    EXPECT_LT(min_margin, 0.5f) << "the fit is not tight";
  }
}

TEST(Camera, OrbitKeepsDistanceAndComesBack) {
  const Camera c{{10, 3, 4}, {1, 2, 3}, {0, 0, 1}, 45};
  const double d0 = length(c.position - c.target);
  Camera o = c;
  for (int i = 0; i < 100; ++i) {
    o = orbit(c, 2 * kPi * float(i) / 100);
    EXPECT_NEAR(length(o.position - o.target), d0, 1e-4f);
    EXPECT_NEAR(o.position.z, c.position.z, 1e-4f) << "orbit is about the up axis";
  }
  const Camera back = orbit(c, 2 * kPi);
  EXPECT_LT(length(back.position - c.position), 1e-4f);
}

TEST(Camera, ChecksBadCameras) {
  EXPECT_EQ(check_camera({{0, 0, 5}, {0, 0, 0}, {0, 1, 0}, 45}), "");
  EXPECT_NE(check_camera({{0, 0, 5}, {0, 0, 5}, {0, 1, 0}, 45}), "");
  EXPECT_NE(check_camera({{0, 0, 5}, {0, 0, 0}, {0, 0, 1}, 45}), "");
  EXPECT_NE(check_camera({{0, 0, 5}, {0, 0, 0}, {0, 1, 0}, 180}), "");
  EXPECT_NE(check_camera({{0, 0, NAN}, {0, 0, 0}, {0, 1, 0}, 45}), "");
}

}  // namespace
}  // namespace de
