#include "server/domain/frame_renderer.h"

#include <chrono>
#include <limits>

#include "core/render/image_io.h"
#include "server/domain/domain_errors.h"

namespace de {

namespace {

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

Camera resolve_camera(const CameraChoice& c, const RenderScene& scene, int width, int height) {
  const Camera camera = c.fit ? fit_to_bounds(scene.bounds(), float(width) / float(height)) : c.camera;
  // A camera from the request was checked when it was parsed; a fitted one (or an orbit of
  // either) may still land beyond what a camera may be.
  if (const std::string bad = check_camera(camera); !bad.empty())
    throw InvalidField("camera", c.fit ? "the camera fitted to the scene cannot be used: " + bad : bad);
  return camera;
}

std::vector<unsigned char> encode_framebuffer(const Framebuffer& fb, ImageFormat format, int quality) {
  switch (format) {
    case ImageFormat::jpeg: {
      const auto rgb = fb.rgb8();
      return encode_jpeg(rgb.data(), fb.width(), fb.height(), {quality, ChromaSubsampling::s420});
    }
    case ImageFormat::png: return encode_png({fb.width(), fb.height(), fb.rgb8()});
    case ImageFormat::exr: return encode_linear_exr(fb.width(), fb.height(), fb.rgb());
    case ImageFormat::tiff: break;  // files only: not a served format
  }
  throw std::invalid_argument(std::string("cannot encode a frame as ") + format_info(format).name);
}

EncodedImage render_and_encode(const RenderScene& scene, const Camera& camera, const RenderSettings& settings, int accumulate,
                               bool reset, Framebuffer& fb, ImageFormat format, int quality, const RenderControl& control) {
  EncodedImage out;
  if (reset) fb.reset();
  const auto t0 = std::chrono::steady_clock::now();
  for (int f = 0; f < accumulate; ++f) {
    if (f > 0 && control.between_parts) control.between_parts();
    if (control.cancelled && control.cancelled()) throw RenderCancelled();
    out.rays += render_frame(scene, camera, settings, fb, control);
  }
  out.render_ms = ms_since(t0);
  const auto t1 = std::chrono::steady_clock::now();
  out.bytes = encode_framebuffer(fb, format, quality);
  out.encode_ms = ms_since(t1);
  out.accumulated = fb.frames();
  return out;
}

}  // namespace de
