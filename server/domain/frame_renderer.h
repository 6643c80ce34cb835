// The one render step every path shares (REST, sessions, jobs): a scene, a camera choice and
// settings in; an encoded image with its timings and ray counts out.
#pragma once

#include <vector>

#include "core/render/render_scene.h"
#include "core/render/renderer.h"
#include "protocol/cpp/render_request.h"

namespace de {

struct EncodedImage {
  std::vector<unsigned char> bytes;
  double render_ms = 0, encode_ms = 0;
  RayCounts rays;
  int accumulated = 0;
};

// "fit" becomes the camera fitted to the scene for this image's aspect.
Camera resolve_camera(const CameraChoice& c, const RenderScene& scene, int width, int height);

// Renders `accumulate` frames into fb (resetting it first if `reset`) and encodes the result.
// `control` steers every frame (and is asked between frames too); a cancelled render throws
// RenderCancelled and leaves fb to be reset.
EncodedImage render_and_encode(const RenderScene& scene, const Camera& camera, const RenderSettings& settings, int accumulate,
                               bool reset, Framebuffer& fb, ImageFormat format, int quality, const RenderControl& control = {});
// Encodes what fb holds.
std::vector<unsigned char> encode_framebuffer(const Framebuffer& fb, ImageFormat format, int quality);

}  // namespace de
