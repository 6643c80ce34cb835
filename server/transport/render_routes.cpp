// One image, and what lies under one pixel: REST renders and picks, queued on the render
// thread with sessions and jobs.
#include "server/transport/api_routes.h"

#include <chrono>
#include <future>

#include "core/render/pick.h"
#include "server/domain/frame_renderer.h"
#include "server/transport/guarded_http_server.h"

namespace de {

namespace {

using httplib::Request;
using httplib::Response;

std::uint64_t client_owner(const Request& req) { return std::hash<std::string>{}(req.remote_addr); }

// Runs work(cancel) on the render thread, as a task of this client at `priority` (clients take
// turns within it), and waits for its result: REST renders, picks and the scenes they build
// queue with sessions and jobs instead of running on the HTTP thread. A client that goes away
// meanwhile sets `cancel` (a render polls it); that, and a server that stops, answer 503. The
// wait lasts until the task is done or dropped, so `work` may refer to the handler's locals.
template <class Work>
auto on_render_thread(ApiContext& api, const Request& req, Priority priority, Work work)
    -> decltype(work(std::declval<const std::atomic<bool>&>())) {
  using Result = decltype(work(std::declval<const std::atomic<bool>&>()));
  auto cancel = std::make_shared<std::atomic<bool>>(false);
  auto task = std::make_shared<std::packaged_task<Result()>>([work = std::move(work), cancel] { return work(*cancel); });
  auto result = task->get_future();
  // Only the queue holds the task: dropped by stop(), its future reports a broken promise.
  if (!api.ctx.scheduler.post(priority, client_owner(req), [task = std::move(task)] { (*task)(); }))
    throw Unavailable("", "the server is shutting down");
  while (result.wait_for(std::chrono::milliseconds(100)) != std::future_status::ready)
    if (GuardedHttpServer::client_gone()) cancel->store(true);
  try {
    return result.get();
  } catch (const RenderCancelled&) {
    throw Unavailable("", api.ctx.scheduler.stopping() ? "the server is shutting down" : "the client went away");
  } catch (const std::future_error&) {  // dropped from the queue by stop()
    throw Unavailable("", "the server is shutting down");
  }
}

void render(ApiContext& api, const Request& req, Response& res) {
  const RenderRequest r = parse_render_request(parse_json_body(req.body));
  api.renders.check_image_size(r.settings.width, r.settings.height);
  api.renders.check_work(r.settings, r.accumulate);
  const RenderedImage img = on_render_thread(api, req, Priority::request, [&](const std::atomic<bool>& cancel) {
    ImageOrder order = image_order(r, FrameKind::rest);
    order.cancel = &cancel;  // abandoned when the client goes away: nobody would read the image
    const auto scene = api.renders.scene(r.scene);
    Framebuffer fb(order.settings.width, order.settings.height);
    return api.renders.render(*scene, order, fb);
  });
  for (const auto& [name, value] : render_headers(img.camera, img.render_ms, img.encode_ms, img.accumulated, img.rays))
    res.set_header(name, value);
  if (img.color_range) res.set_header("X-Color-Range", json_text(color_json(r.settings.color_by, *img.color_range)));
  res.set_content(std::string(img.bytes.begin(), img.bytes.end()), format_info(r.format).mime);
}

void pick_pixel(ApiContext& api, const Request& req, Response& res) {
  const PickRequest p = parse_pick_request(parse_json_body(req.body));
  api.renders.check_image_size(p.width, p.height);
  // A click in a view is as urgent as its frames: it gets in between the parts of a long render.
  send_json(res, on_render_thread(api, req, Priority::interactive, [&](const std::atomic<bool>&) {
              const auto cached = api.renders.scene(p.scene);
              const RenderScene& scene = *cached->scene;
              const Camera camera = resolve_camera(p.camera, scene, p.width, p.height);
              return pick_json(pick(scene, camera, p.width, p.height, p.x, p.y, p.clip), camera);
            }));
}

}  // namespace

std::vector<ApiRoute> render_routes() {
  return {
      {{"POST", "/api/v1/render", false}, render},
      {{"POST", "/api/v1/pick", false}, pick_pixel},
  };
}

}  // namespace de
