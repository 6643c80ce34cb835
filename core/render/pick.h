// Picking: which element, and which of its sample pairs, is under an image position, traced
// with the same primary ray the renderer's first frame uses there.
#pragma once

#include <cstdint>
#include <optional>

#include "core/geometry/spatial_region.h"
#include "core/render/camera.h"
#include "core/render/render_scene.h"

namespace de {

struct PickResult {
  std::uint64_t element_id = 0;
  std::uint32_t segment = 0;  // sample pair (k, k+1)
  Vec3d point;                // the hit, world space (the local hit moved back in double)
  float depth = 0;            // distance from the camera position
};

// The hit under image position (x, y) in pixels of a width × height image (pixel (i, j) has its
// centre at (i + ½, j + ½)), or none where the ray misses every element. With a clipping band
// (world coordinates, as RenderSettings::clip) the ray is cut as the renderer cuts it. Throws
// std::invalid_argument for a camera check_camera refuses.
std::optional<PickResult> pick(const RenderScene& scene, const Camera& camera, int width, int height, double x, double y,
                               const std::optional<PlaneBand>& clip = {});

}  // namespace de
