#include "server/domain/server_render_service.h"

namespace de {

void ServerRenderService::check_dataset(const std::string& name) { find_dataset(ctx_, name); }

void ServerRenderService::check_image_size(int width, int height) const { de::check_image_size(ctx_.limits, width, height); }

void ServerRenderService::check_work(const RenderSettings& settings, int frames) const {
  de::check_work(ctx_.limits, settings, frames);
}

bool ServerRenderService::schedule(Priority priority, std::uint64_t owner, std::function<void()> task) {
  return ctx_.scheduler.post(priority, owner, std::move(task));
}

std::shared_ptr<const CachedScene> ServerRenderService::scene(const SceneRequest& request) { return scene_for(ctx_, request); }

RenderedImage ServerRenderService::render(const CachedScene& cached, const ImageOrder& order, Framebuffer& fb) {
  const RenderScene& scene = *cached.scene;
  Camera camera = resolve_camera(order.camera, scene, order.view_width, order.view_height);
  if (order.orbit_angle) {
    camera = orbit(camera, *order.orbit_angle);
    if (const std::string bad = check_camera(camera); !bad.empty()) throw InvalidField("orbit", bad);
  }
  RenderControl control;
  // A render stops when its client no longer waits or the server stops; while it runs, frames
  // of more urgent queues get in between its parts (about 40 ms each on two cores).
  control.cancelled = [this, &order] {
    return (order.cancel && order.cancel->load(std::memory_order_relaxed)) || ctx_.scheduler.stopping();
  };
  if (order.priority != Priority::interactive) {
    control.between_parts = [this, &order] { ctx_.scheduler.run_waiting_above(order.priority); };
    control.part_rays = kRenderPartRays;
  }
  RenderedImage out;
  try {
    static_cast<EncodedImage&>(out) =
        render_and_encode(scene, camera, order.settings, order.accumulate, order.reset, fb, order.format, order.quality, control);
  } catch (const RenderCancelled&) {
    ctx_.metrics.frame_abandoned(order.kind);
    throw;
  }
  out.camera = camera;
  out.color_range = color_range(scene, order.settings.color_by);
  ctx_.metrics.frame_rendered(order.kind, out.render_ms, out.rays);
  return out;
}

}  // namespace de
