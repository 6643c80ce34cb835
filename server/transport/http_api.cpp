#include "server/transport/http_api.h"

#include <httplib.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <fstream>
#include <functional>
#include <future>
#include <regex>

#include "core/render/pick.h"
#include "protocol/cpp/responses.h"
#include "server/domain/element_query.h"
#include "server/domain/frame_renderer.h"
#include "server/domain/server_render_service.h"
#include "server/transport/content_coding.h"
#include "server/transport/element_query_parameters.h"
#include "server/transport/error_answer.h"
#include "server/transport/mjpeg_stream.h"
#include "server/transport/url_values.h"

namespace de {

namespace {

using httplib::Request;
using httplib::Response;
using json = nlohmann::json;

constexpr const char* kApiVersion = "v1";

void send_json(Response& res, const json& body, int status = 200) {
  res.status = status;
  res.set_content(json_text(body), "application/json");
}

void send_error(Response& res, int status, const std::string& field, const std::string& message) {
  res.status = status;
  res.set_content(error_body(field, message), "application/json");
}

// The token from a "de_token" cookie (set when the page is opened with ?token=).
std::string cookie_token(const Request& req) {
  const std::string cookies = req.get_header_value("Cookie");
  static const std::regex kToken(R"((?:^|;\s*)de_token=([^;]*))");
  std::smatch m;
  return std::regex_search(cookies, m, kToken) ? m[1].str() : std::string();
}

QueryParameters query_parameters(const Request& req) {
  return QueryParameters([&req](const std::string& key) -> std::optional<std::string> {
    if (!req.has_param(key)) return std::nullopt;
    return req.get_param_value(key);
  });
}

// The path of a route as the regex cpp-httplib matches: each {param} one path segment.
std::string route_regex(const std::string& path) {
  return std::regex_replace(path, std::regex(R"(\{[a-z_]+\})"), "([^/]+)");
}

// The host a client reached us by (for the WebSocket URL it is told), from its Host header
// when that is a plain host name or address, else the address we listen on: the header is the
// client's to write, and a URL built from it must not carry anything else.
std::string host_of(const Request& req, const std::string& fallback) {
  const std::string host = req.get_header_value("Host");
  static const std::regex kHost(R"(^([A-Za-z0-9.-]{1,253}|\[[0-9A-Fa-f:.]{2,45}\])(:[0-9]{1,5})?$)");
  std::smatch m;
  return std::regex_match(host, m, kHost) ? m[1].str() : fallback;
}

}  // namespace

struct HttpApi::Impl {
  HttpOptions options;
  const AccessPolicy& access;
  ServerContext& ctx;
  ServerRenderService renders{ctx};
  SessionManager& sessions;
  JobManager& jobs;
  WebSocketServer& ws;
  GuardedHttpServer server{options.connections};
  int port = 0;
  std::atomic<int> mjpeg_streams{0};

  using Handler = void (Impl::*)(const Request&, Response&);
  struct Route {
    RouteInfo info;
    Handler handler;
  };
  static const std::vector<Route>& table();

  Impl(HttpOptions o, const AccessPolicy& a, ServerContext& c, SessionManager& s, JobManager& j, WebSocketServer& w)
      : options(std::move(o)), access(a), ctx(c), sessions(s), jobs(j), ws(w) {}

  // --- service ---
  void health(const Request&, Response& res) { send_json(res, health_json()); }
  void version(const Request&, Response& res) { send_json(res, version_json(DE_VERSION, kApiVersion)); }
  void config(const Request&, Response& res) {
    const ServerLimits& l = ctx.limits;
    send_json(res, config_json(ws.port(), access.required(),
                               {l.max_pixels, l.max_sessions, l.max_body_bytes, l.max_job_frames, l.max_jobs},
                               options.public_url));
  }
  void openapi(const Request&, Response& res) { res.set_content(kOpenApiYaml, "application/yaml"); }
  void metrics(const Request&, Response& res) {
    res.set_content(ctx.metrics.prometheus_text(), "text/plain; version=0.0.4; charset=utf-8");
  }

  // --- data ---
  void list_datasets(const Request&, Response& res) {
    ctx.catalog.rescan();
    std::vector<DatasetDescription> sets;
    for (const auto& d : ctx.catalog.list()) sets.push_back(d->description());
    send_json(res, dataset_list_json(sets));
  }
  void get_dataset(const Request& req, Response& res) {
    const auto d = find_dataset(ctx, req.matches[1]);
    send_json(res, dataset_detail_json(d->description(), d->reader().metadata(), d->centre_bounds()));
  }
  void list_elements(const Request& req, Response& res) {
    const auto d = find_dataset(ctx, req.matches[1]);
    const auto& stats = d->stats();
    const ElementQuery query = parse_element_query(query_parameters(req));
    const ElementPage page = answer_element_query(query, stats, query.filters.spatial() ? &d->centre_lines() : nullptr);
    send_json(res, element_page_json(d->name(), page.total, query.offset, query.limit, page.elements));
  }
  void element_statistics(const Request& req, Response& res) {
    const auto d = find_dataset(ctx, req.matches[1]);
    const ElementFilters filters = parse_element_filters(query_parameters(req));
    send_json(res, element_columns_json(d->name(), d->reader().cell_size(), metadata_taylor_scale_cells(d->reader().metadata()),
                                        filter_elements(filters, d->stats(), filters.spatial() ? &d->centre_lines() : nullptr)));
  }
  void get_element(const Request& req, Response& res) {
    const auto d = find_dataset(ctx, req.matches[1]);
    const auto id = std::uint64_t(url_integer(req.matches[2], "id", 0, INT64_MAX));
    const auto pos = d->reader().find(id);
    if (!pos) throw NotFound("id", "no element with id " + std::to_string(id) + " in data set '" + d->name() + "'");
    const Element e = d->reader().load(*pos);
    send_json(res, element_json(d->stats()[*pos], e));
  }

  // --- rendering ---
  std::uint64_t client_owner(const Request& req) const { return std::hash<std::string>{}(req.remote_addr); }

  // Runs work(cancel) on the render thread, as a task of this client at `priority` (clients take
  // turns within it), and waits for its result: REST renders, picks and the scenes they build
  // queue with sessions and jobs instead of running on the HTTP thread. A
  // client that goes away meanwhile sets `cancel` (a render polls it); that, and a server that
  // stops, answer 503. The wait lasts until the task is done or dropped, so `work` may refer to
  // the handler's locals.
  template <class Work>
  auto on_render_thread(const Request& req, Priority priority, Work work)
      -> decltype(work(std::declval<const std::atomic<bool>&>())) {
    using Result = decltype(work(std::declval<const std::atomic<bool>&>()));
    auto cancel = std::make_shared<std::atomic<bool>>(false);
    auto task = std::make_shared<std::packaged_task<Result()>>([work = std::move(work), cancel] { return work(*cancel); });
    auto result = task->get_future();
    // Only the queue holds the task: dropped by stop(), its future reports a broken promise.
    if (!ctx.scheduler.post(priority, client_owner(req), [task = std::move(task)] { (*task)(); }))
      throw Unavailable("", "the server is shutting down");
    while (result.wait_for(std::chrono::milliseconds(100)) != std::future_status::ready)
      if (GuardedHttpServer::client_gone()) cancel->store(true);
    try {
      return result.get();
    } catch (const RenderCancelled&) {
      throw Unavailable("", ctx.scheduler.stopping() ? "the server is shutting down" : "the client went away");
    } catch (const std::future_error&) {  // dropped from the queue by stop()
      throw Unavailable("", "the server is shutting down");
    }
  }

  void render(const Request& req, Response& res) {
    const RenderRequest r = parse_render_request(parse_json_body(req.body));
    renders.check_image_size(r.settings.width, r.settings.height);
    renders.check_work(r.settings, r.accumulate);
    const RenderedImage img = on_render_thread(req, Priority::request, [&](const std::atomic<bool>& cancel) {
      ImageOrder order = image_order(r, FrameKind::rest);
      order.cancel = &cancel;  // abandoned when the client goes away: nobody would read the image
      const auto scene = renders.scene(r.scene);
      Framebuffer fb(order.settings.width, order.settings.height);
      return renders.render(*scene, order, fb);
    });
    for (const auto& [name, value] : render_headers(img.camera, img.render_ms, img.encode_ms, img.accumulated, img.rays))
      res.set_header(name, value);
    if (img.color_range) res.set_header("X-Color-Range", json_text(color_json(r.settings.color_by, *img.color_range)));
    res.set_content(std::string(img.bytes.begin(), img.bytes.end()), format_info(r.format).mime);
  }

  void pick_pixel(const Request& req, Response& res) {
    const PickRequest p = parse_pick_request(parse_json_body(req.body));
    renders.check_image_size(p.width, p.height);
    // A click in a view is as urgent as its frames: it gets in between the parts of a long render.
    send_json(res, on_render_thread(req, Priority::interactive, [&](const std::atomic<bool>&) {
                const auto cached = renders.scene(p.scene);
                const RenderScene& scene = *cached->scene;
                const Camera camera = resolve_camera(p.camera, scene, p.width, p.height);
                return pick_json(pick(scene, camera, p.width, p.height, p.x, p.y, p.clip), camera);
              }));
  }

  // --- sessions ---
  json session_links(const Request& req, const std::string& id) const {
    return session_links_json(id, host_of(req, options.host), ws.port(),
                              options.public_websocket_url.empty() ? options.public_url : options.public_websocket_url);
  }
  std::shared_ptr<Session> session_of(const Request& req) const {
    auto s = sessions.find(req.matches[1]);
    if (!s) throw NotFound("id", "no session with id " + std::string(req.matches[1]));
    return s;
  }
  void create_session(const Request& req, Response& res) {
    std::optional<SceneRequest> scene;
    CameraChoice camera;
    SessionSettings settings;
    const json body = req.body.empty() ? json::object() : parse_json_body(req.body);
    JsonFields f(body, "");
    parse_session_fields(f, scene, camera, settings);
    f.finish();
    std::shared_ptr<Session> s;
    try {
      s = sessions.create(scene, camera, settings);
    } catch (const Busy& e) {  // how to make room is the REST API's to say
      throw Busy(e.field(), e.message() + "; close one (DELETE /api/v1/sessions/{id}) first");
    }
    send_json(res, session_links(req, s->id()), 201);
  }
  void list_sessions(const Request&, Response& res) {
    std::vector<SessionDescription> out;
    for (const auto& s : sessions.list()) out.push_back(s->describe());
    send_json(res, session_list_json(out));
  }
  void get_session(const Request& req, Response& res) {
    const SessionDescription d = session_of(req)->describe();
    json j = session_json(d);
    j.update(session_links(req, d.id));
    send_json(res, j);
  }
  void delete_session(const Request& req, Response& res) {
    if (!sessions.close(req.matches[1], "closed by DELETE")) throw NotFound("id", "no session with id " + std::string(req.matches[1]));
    res.status = 204;
  }
  void session_message(const Request& req, Response& res, bool camera_only) {
    const auto s = session_of(req);
    json body = parse_json_body(req.body);
    if (camera_only) {
      if (!body.is_object()) throw RequestError("", "expected a JSON object");
      if (body.contains("type") && body["type"] != "camera") throw RequestError("type", "this route takes camera messages");
      body["type"] = "camera";
    }
    const ClientMessage m = parse_client_message(body.dump(), s->settings());
    s->handle(m);
    if (m.kind == ClientMessage::Kind::close) sessions.close(s->id(), "closed by the client");
    send_json(res, accepted_json(), 202);
  }
  void session_camera(const Request& req, Response& res) { session_message(req, res, true); }
  void session_messages(const Request& req, Response& res) { session_message(req, res, false); }
  void session_mjpeg(const Request& req, Response& res) {
    const auto session = session_of(req);
    // A stream holds its worker thread as long as it runs: some must stay for everything else.
    if (mjpeg_streams.fetch_add(1) >= options.max_mjpeg_streams) {
      --mjpeg_streams;
      throw Busy("", "this server already sends its maximum of " + std::to_string(options.max_mjpeg_streams) +
                         " MJPEG streams; use the WebSocket (websocket_url)");
    }
    auto sink = std::make_shared<MjpegSink>();
    session->attach(sink);
    res.set_header("Cache-Control", "no-store");
    // A still view sends nothing; every few seconds the last frame is sent again so that a
    // client that went away is noticed (a failed write) and its thread freed.
    struct Last {
      std::string part;
      std::chrono::steady_clock::time_point at;
    };
    auto last = std::make_shared<Last>();
    res.set_chunked_content_provider(
        std::string("multipart/x-mixed-replace; boundary=") + kMjpegBoundary,
        [sink, last](std::size_t, httplib::DataSink& out) {
          std::function<void()> done;
          const auto frame = sink->next(std::chrono::milliseconds(500), done);
          if (!frame) {
            if (sink->closed()) {
              out.done();
              return true;
            }
            if (last->part.empty() || std::chrono::steady_clock::now() - last->at < std::chrono::seconds(5)) return true;
            last->at = std::chrono::steady_clock::now();
            return out.write(last->part.data(), last->part.size());
          }
          last->part = mjpeg_part(*frame);
          last->at = std::chrono::steady_clock::now();
          const bool ok = out.write(last->part.data(), last->part.size());
          if (done) done();
          return ok;  // false ends the stream (the client went away)
        },
        [this, sink, session](bool) {
          session->detach(sink.get());
          --mjpeg_streams;
        });
  }

  // --- jobs ---
  void submit_job(const Request& req, Response& res) {
    const JobRequest job = parse_job_request(parse_json_body(req.body));
    renders.check_work(job.frame.settings, job.frame.accumulate);  // each frame's
    const std::string id = jobs.submit(job);
    send_json(res, job_json(*jobs.describe(id)), 202);
    res.set_header("Location", job_url(id));
  }
  void list_jobs(const Request&, Response& res) { send_json(res, job_list_json(jobs.list())); }
  void get_job(const Request& req, Response& res) {
    const auto j = jobs.describe(req.matches[1]);
    if (!j) throw NotFound("id", "no job with id " + std::string(req.matches[1]));
    send_json(res, job_json(*j));
  }
  void delete_job(const Request& req, Response& res) {
    switch (jobs.cancel_or_delete(req.matches[1])) {
      case JobManager::Removal::cancelled: return send_json(res, job_json(*jobs.describe(req.matches[1])));
      case JobManager::Removal::deleted: res.status = 204; return;
      case JobManager::Removal::not_found: throw NotFound("id", "no job with id " + std::string(req.matches[1]));
    }
  }
  void send_file(Response& res, const std::filesystem::path& path, const std::string& type) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InternalFailure("", "cannot read " + path.filename().string());
    res.set_content(std::string(std::istreambuf_iterator<char>(in), {}), type);
  }
  void get_job_frame(const Request& req, Response& res) {
    const std::string id = req.matches[1], n = req.matches[2];
    if (!jobs.describe(id)) throw NotFound("id", "no job with id " + id);
    const auto frame = jobs.frame_file(id, int(url_integer(n, "n", 0, kMaxJobFrames)));
    if (!frame) throw NotFound("n", "job " + id + " has no finished frame " + n);
    send_file(res, frame->path, format_info(frame->format).mime);
  }
  void get_job_archive(const Request& req, Response& res) {
    const auto path = jobs.archive_file(req.matches[1]);
    if (!path) throw NotFound("id", "no job with id " + std::string(req.matches[1]));
    res.set_header("Content-Disposition", "attachment; filename=\"job-" + std::string(req.matches[1]) + ".tar\"");
    send_file(res, *path, "application/x-tar");
  }

  // Every handler's errors become JSON answers.
  void guarded(Handler h, const Request& req, Response& res) {
    try {
      (this->*h)(req, res);
    } catch (const std::exception& e) {
      const ErrorAnswer a = error_answer(e);
      send_error(res, a.status, a.field, a.message);
    }
  }

  void install();
};

const std::vector<HttpApi::Impl::Route>& HttpApi::Impl::table() {
  static const std::vector<Route> routes = {
      {{"GET", "/api/v1/health", true}, &Impl::health},
      {{"GET", "/api/v1/version", false}, &Impl::version},
      {{"GET", "/api/v1/config", false}, &Impl::config},
      {{"GET", "/api/v1/openapi.yaml", false}, &Impl::openapi},
      {{"GET", "/api/v1/metrics", false}, &Impl::metrics},
      {{"GET", "/api/v1/datasets", false}, &Impl::list_datasets},
      {{"GET", "/api/v1/datasets/{name}", false}, &Impl::get_dataset},
      {{"GET", "/api/v1/datasets/{name}/elements", false}, &Impl::list_elements},
      {{"GET", "/api/v1/datasets/{name}/elements/{id}", false}, &Impl::get_element},
      {{"GET", "/api/v1/datasets/{name}/element-statistics", false}, &Impl::element_statistics},
      {{"POST", "/api/v1/render", false}, &Impl::render},
      {{"POST", "/api/v1/pick", false}, &Impl::pick_pixel},
      {{"POST", "/api/v1/sessions", false}, &Impl::create_session},
      {{"GET", "/api/v1/sessions", false}, &Impl::list_sessions},
      {{"GET", "/api/v1/sessions/{id}", false}, &Impl::get_session},
      {{"DELETE", "/api/v1/sessions/{id}", false}, &Impl::delete_session},
      {{"POST", "/api/v1/sessions/{id}/camera", false}, &Impl::session_camera},
      {{"POST", "/api/v1/sessions/{id}/messages", false}, &Impl::session_messages},
      {{"GET", "/api/v1/sessions/{id}/mjpeg", false}, &Impl::session_mjpeg},
      {{"POST", "/api/v1/jobs", false}, &Impl::submit_job},
      {{"GET", "/api/v1/jobs", false}, &Impl::list_jobs},
      {{"GET", "/api/v1/jobs/{id}", false}, &Impl::get_job},
      {{"DELETE", "/api/v1/jobs/{id}", false}, &Impl::delete_job},
      {{"GET", "/api/v1/jobs/{id}/frames/{n}", false}, &Impl::get_job_frame},
      {{"GET", "/api/v1/jobs/{id}/archive", false}, &Impl::get_job_archive},
  };
  return routes;
}

// Whether a request carries a body, however it is framed.
bool has_body(const Request& req) {
  const std::string length = req.get_header_value("Content-Length");
  return req.has_header("Transfer-Encoding") || (!length.empty() && length != "0");
}

void HttpApi::Impl::install() {
  server.new_task_queue = [] { return new httplib::ThreadPool(64); };  // MJPEG streams hold a thread each
  server.set_payload_max_length(ctx.limits.max_body_bytes);
  server.set_tcp_nodelay(true);

  // Before routing, and so before any body is read: refusals of what no route takes, then the
  // token (the header, ?token= or the page's cookie). A refused request's body is never read, so
  // its connection is closed after the answer.
  std::vector<std::regex> body_routes;
  for (const Route& r : table())
    if (r.info.method == "POST") body_routes.emplace_back(route_regex(r.info.path));
  server.set_pre_routing_handler([this, body_routes](const Request& req, Response& res) {
    using R = httplib::Server::HandlerResponse;
    const bool body = has_body(req);
    const auto refuse = [&](int status, const std::string& field, const std::string& message) {
      send_error(res, status, field, message);
      if (body) GuardedHttpServer::close_after_response();
      return R::Handled;
    };
    // gzip or nothing, never cpp-httplib's slowest Brotli (content_coding.h); several
    // Accept-Encoding fields are one list.
    if (req.has_header("Accept-Encoding")) {
      std::string list;
      for (std::size_t i = 0; i < req.get_header_value_count("Accept-Encoding"); ++i)
        list += (i ? ", " : "") + req.get_header_value("Accept-Encoding", i);
      auto& headers = const_cast<Request&>(req).headers;  // the one request object, owned by cpp-httplib
      headers.erase("Accept-Encoding");
      headers.emplace("Accept-Encoding", served_content_coding(list));
    }
    // cpp-httplib would inflate a compressed body without bound.
    const std::string encoding = req.get_header_value("Content-Encoding");
    if (!encoding.empty() && encoding != "identity")
      return refuse(415, "Content-Encoding", "request bodies are taken uncompressed");
    if (body && (req.method != "POST" || std::none_of(body_routes.begin(), body_routes.end(), [&](const std::regex& r) {
                   return std::regex_match(req.path, r);
                 })))
      return refuse(400, "", req.method + " " + req.path + " takes no request body");
    if (!access.required()) return R::Unhandled;
    // The page's files are the same for everyone and hold no data; the page asks for the token
    // (from its URL) when it calls the API.
    if (req.path.rfind("/api/", 0) != 0) return R::Unhandled;
    for (const Route& r : table())
      if (r.info.public_route && req.path == r.info.path) return R::Unhandled;
    const std::string query = req.has_param("token") ? req.get_param_value("token") : "";
    if (access.check({req.get_header_value("Authorization"), query, cookie_token(req)}) == AccessPolicy::Verdict::allowed) {
      // Only the server's own token becomes the cookie: a request may carry the right token in
      // its header and anything at all in ?token=.
      if (!query.empty() && access.is_token(query))
        res.set_header("Set-Cookie", "de_token=" + access.token() + "; Path=/; HttpOnly; SameSite=Strict");
      return httplib::Server::HandlerResponse::Unhandled;
    }
    return refuse(401, "token", "missing or wrong access token (Authorization: Bearer TOKEN, or ?token=TOKEN)");
  });

  for (const Route& r : table()) {
    const std::string pattern = route_regex(r.info.path);
    auto handler = [this, h = r.handler](const Request& req, Response& res) { guarded(h, req, res); };
    if (r.info.method == "GET") server.Get(pattern, handler);
    else if (r.info.method == "DELETE") server.Delete(pattern, handler);
    else if (r.info.method == "POST") {
      // The body is read here, within the limit whatever its framing (cpp-httplib checks only
      // Content-Length), then handed on as cpp-httplib would have: in req.body.
      server.Post(pattern, [this, h = r.handler](const Request& req, Response& res, const httplib::ContentReader& read) {
        std::string body;
        bool over = false;
        if (has_body(req) && !read([&](const char* data, std::size_t n) {
              over = body.size() + n > ctx.limits.max_body_bytes;
              if (!over) body.append(data, n);
              return !over;
            })) {
          GuardedHttpServer::close_after_response();
          if (over || res.status == 413) return send_error(res, 413, "", "the request body is over this server's limit");
          return send_error(res, 400, "", "the request body could not be read");
        }
        const_cast<Request&>(req).body = std::move(body);  // the one request object, owned by cpp-httplib
        guarded(h, req, res);
      });
    }
  }
  if (!options.vendor_dir.empty() && std::filesystem::is_directory(options.vendor_dir))
    server.set_mount_point("/vendor/", options.vendor_dir.string());
  if (!options.web_dir.empty() && std::filesystem::is_directory(options.web_dir))
    server.set_mount_point("/", options.web_dir.string());

  // Answers cpp-httplib makes itself (no route, body too large) get a JSON body too.
  server.set_error_handler(httplib::Server::HandlerWithResponse([](const Request& req, Response& res) {
    if (!res.body.empty()) return httplib::Server::HandlerResponse::Unhandled;
    if (res.status == 404) send_error(res, 404, "", "no route " + req.method + " " + req.path);
    else if (res.status == 413) send_error(res, 413, "", "the request body is over this server's limit");
    else if (res.status == 405) send_error(res, 405, "", req.method + " is not allowed here");
    else send_error(res, res.status, "", "request failed (" + std::to_string(res.status) + ")");
    return httplib::Server::HandlerResponse::Handled;
  }));
  // An exception that escapes a handler (none should) answers 500 without its text: cpp-httplib
  // would otherwise copy what() into a response header.
  server.set_exception_handler([](const Request&, Response& res, std::exception_ptr) {
    send_error(res, 500, "", "internal error");
  });
  server.set_logger([this](const Request&, const Response& res) { ctx.metrics.request(res.status); });
}

HttpApi::HttpApi(HttpOptions options, const AccessPolicy& access, ServerContext& ctx, SessionManager& sessions, JobManager& jobs,
                 WebSocketServer& ws)
    : impl_(std::make_unique<Impl>(std::move(options), access, ctx, sessions, jobs, ws)) {
  impl_->install();
}

HttpApi::~HttpApi() = default;

int HttpApi::bind() {
  const auto& o = impl_->options;
  impl_->port = o.port == 0 ? impl_->server.bind_to_any_port(o.host) : (impl_->server.bind_to_port(o.host, o.port) ? o.port : -1);
  if (impl_->port <= 0) throw std::runtime_error("--listen: cannot listen on " + o.host + ":" + std::to_string(o.port));
  return impl_->port;
}

void HttpApi::listen() { impl_->server.listen_after_bind(); }
void HttpApi::stop() { impl_->server.stop(); }

std::vector<RouteInfo> HttpApi::routes() {
  std::vector<RouteInfo> out;
  for (const auto& r : Impl::table()) out.push_back(r.info);
  return out;
}

}  // namespace de
