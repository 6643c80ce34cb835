#include "server/domain/server_context.h"

#include <cstdio>

namespace de {

std::shared_ptr<const Dataset> find_dataset(const ServerContext& ctx, const std::string& name) {
  const auto d = ctx.catalog.find(name);
  if (!d) throw NotFound("dataset", "no data set named '" + name + "'");
  if (const auto bad = d->error()) throw InvalidField("dataset", "data set '" + name + "' cannot be read: " + *bad);
  return d;
}

std::shared_ptr<const CachedScene> scene_for(ServerContext& ctx, const SceneRequest& r) {
  const auto d = find_dataset(ctx, r.dataset);
  try {
    if (r.in_focus)
      for (const std::uint64_t id : *r.in_focus)
        if (!d->reader().find(id))
          throw NotFound("elements", "no element with id " + std::to_string(id) + " in data set '" + d->name() + "'");
    return ctx.scenes.get(d, r.elements, r.tubelets);
  } catch (const DeeError& e) {
    throw InvalidField("dataset", e.what());
  }
}

void check_image_size(const ServerLimits& limits, int width, int height) {
  if (std::int64_t(width) * height > limits.max_pixels) {
    throw TooLarge("width", std::to_string(width) + "x" + std::to_string(height) + " is over this server's limit of " +
                                std::to_string(limits.max_pixels) + " pixels an image");
  }
}

void check_work(const ServerLimits& limits, const RenderSettings& s, int frames) {
  const double rays = double(s.width) * s.height * max_rays_per_pixel(s) * frames;
  if (rays <= double(limits.max_work_rays)) return;
  char text[200];
  std::snprintf(text, sizeof text, "%dx%d pixels x %d rays a pixel x %d frame(s) is %.3g rays, over this server's limit of %.3g",
                s.width, s.height, max_rays_per_pixel(s), frames, rays, double(limits.max_work_rays));
  throw TooLarge(frames > 1 ? "accumulate" : "ao_samples", text);
}

}  // namespace de
