// What sessions and jobs need of the render side, and nothing more: checks of what a request
// names, a place in the scheduler's queues, a scene, and an image of it. ServerRenderService is
// the one that serves; unit tests give sessions and jobs a fake one.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "core/render/framebuffer.h"
#include "protocol/cpp/render_request.h"
#include "server/domain/frame_renderer.h"
#include "server/domain/metrics.h"
#include "server/domain/render_scheduler.h"
#include "server/domain/scene_cache.h"

namespace de {

// One image to render.
struct ImageOrder {
  CameraChoice camera;
  std::optional<float> orbit_angle;     // then the camera turned about its target by this angle (radians)
  int view_width = 0, view_height = 0;  // "fit" fits the camera to this aspect (the full view's)
  RenderSettings settings;              // the image's own size and its shading
  int accumulate = 1;                   // frames added to fb
  bool reset = true;                    // start fb afresh first
  ImageFormat format = ImageFormat::jpeg;
  int quality = 90;
  FrameKind kind = FrameKind::rest;           // what the metrics count it as
  Priority priority = Priority::request;      // its queue: more urgent frames waiting run between its parts
  const std::atomic<bool>* cancel = nullptr;  // set: abandon the image (render throws RenderCancelled)
};

// The order for one image of a render request: its camera, size, shading, accumulation and
// encoding (a job then replaces the camera by its path's).
inline ImageOrder image_order(const RenderRequest& r, FrameKind kind) {
  ImageOrder order;
  order.camera = r.camera;
  order.view_width = r.settings.width;
  order.view_height = r.settings.height;
  order.settings = r.settings;
  order.settings.in_focus = r.scene.in_focus;
  order.accumulate = r.accumulate;
  order.format = r.format;
  order.quality = r.quality;
  order.kind = kind;
  order.priority = kind == FrameKind::batch  ? Priority::batch
                   : kind == FrameKind::rest ? Priority::request
                                             : Priority::interactive;
  return order;
}

struct RenderedImage : EncodedImage {
  Camera camera;                          // the one used (the fitted one for "fit")
  std::optional<ColorRange> color_range;  // what the colour map spans (element_colors.h)
};

class RenderService {
 public:
  virtual ~RenderService() = default;
  // Throws NotFound or InvalidField naming "dataset" unless the data set exists and can be read.
  virtual void check_dataset(const std::string& name) = 0;
  // Throws TooLarge naming "width" for an image over the server's pixel cap.
  virtual void check_image_size(int width, int height) const = 0;
  // Throws TooLarge if `frames` frames of these settings are over the server's work limit.
  virtual void check_work(const RenderSettings& settings, int frames) const = 0;
  // Queues a task (RenderScheduler::post); false, and the task dropped, once stopped.
  virtual bool schedule(Priority priority, std::uint64_t owner, std::function<void()> task) = 0;
  // The scene a request selects (scene_for's errors). Holding it keeps it alive.
  virtual std::shared_ptr<const CachedScene> scene(const SceneRequest& request) = 0;
  // Renders and encodes one image of `scene` into fb, on the calling thread (a scheduler task).
  // Throws RenderCancelled when the order's cancel flag is set or the scheduler stops.
  virtual RenderedImage render(const CachedScene& scene, const ImageOrder& order, Framebuffer& fb) = 0;
};

}  // namespace de
