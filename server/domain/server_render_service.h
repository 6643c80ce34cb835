// The render service of a running server: the catalog and limits for the checks, the scheduler
// for the queues, the scene cache for the scenes, the renderer for the images, and the metrics
// counting each image rendered.
#pragma once

#include "server/domain/render_service.h"
#include "server/domain/server_context.h"

namespace de {

// Rays in one part of a long render, between which more urgent frames may run.
inline constexpr std::uint64_t kRenderPartRays = 2'000'000;

class ServerRenderService final : public RenderService {
 public:
  explicit ServerRenderService(ServerContext& ctx) : ctx_(ctx) {}

  void check_dataset(const std::string& name) override;
  void check_image_size(int width, int height) const override;
  void check_work(const RenderSettings& settings, int frames) const override;
  bool schedule(Priority priority, std::uint64_t owner, std::function<void()> task) override;
  std::shared_ptr<const CachedScene> scene(const SceneRequest& request) override;
  RenderedImage render(const CachedScene& scene, const ImageOrder& order, Framebuffer& fb) override;

 private:
  ServerContext& ctx_;
};

}  // namespace de
