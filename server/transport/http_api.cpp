#include "server/transport/http_api.h"

#include <httplib.h>

#include <algorithm>
#include <fstream>
#include <functional>
#include <regex>

#include "core/geometry/dee_file.h"
#include "core/render/pick.h"
#include "server/domain/frame_renderer.h"
#include "server/transport/mjpeg_stream.h"

namespace de {

namespace {

using httplib::Request;
using httplib::Response;
using json = nlohmann::json;

constexpr const char* kApiVersion = "v1";

void send_json(Response& res, const json& body, int status = 200) {
  res.status = status;
  res.set_content(body.dump(), "application/json");
}

void send_error(Response& res, int status, const std::string& field, const std::string& message) {
  send_json(res, {{"error", {{"field", field}, {"message", message}}}}, status);
}

// The token from a "de_token" cookie (set when the page is opened with ?token=).
std::string cookie_token(const Request& req) {
  const std::string cookies = req.get_header_value("Cookie");
  static const std::regex kToken(R"((?:^|;\s*)de_token=([^;]*))");
  std::smatch m;
  return std::regex_search(cookies, m, kToken) ? m[1].str() : std::string();
}

// Text from a URL (a query parameter or a path segment) read as a JSON number, so that it is
// checked by the same rules as the fields of a request body.
json number_text(const std::string& text, const std::string& field) {
  try {
    const json v = json::parse(text);
    if (v.is_number()) return v;
  } catch (const json::exception&) {
  }
  throw RequestError(field, "expected a number, got '" + text + "'");
}

std::int64_t integer_text(const std::string& text, const std::string& field, std::int64_t lo, std::int64_t hi) {
  return json_integer(number_text(text, field), field, lo, hi);
}

// A query parameter in [lo, hi], or the fallback when absent.
double query_number(const Request& req, const std::string& key, double lo, double hi, double fallback) {
  return req.has_param(key) ? json_number(number_text(req.get_param_value(key), key), key, lo, hi) : fallback;
}

std::int64_t query_integer(const Request& req, const std::string& key, std::int64_t lo, std::int64_t hi, std::int64_t fallback) {
  return req.has_param(key) ? integer_text(req.get_param_value(key), key, lo, hi) : fallback;
}

std::string query_choice(const Request& req, const std::string& key, const std::vector<std::string>& words) {
  if (!req.has_param(key)) return words.front();
  const std::string s = req.get_param_value(key);
  if (std::find(words.begin(), words.end(), s) != words.end()) return s;
  std::string list;
  for (const auto& w : words) list += (list.empty() ? "" : ", ") + w;
  throw RequestError(key, "expected one of " + list + ", got '" + s + "'");
}

json vec_json(const Vec3d& v) { return {v.x, v.y, v.z}; }

json stats_json(const ElementStats& s) {
  return {{"id", s.id},
          {"samples", s.samples},
          {"phi_min", s.phi_min},
          {"phi_max", s.phi_max},
          {"scalar_difference", s.scalar_difference},
          {"linear_length", s.linear_length},
          {"centre_line_length", s.centre_line_length},
          {"grid_points", s.grid_points}};
}

json dataset_json(const Dataset& d) {
  json j{{"name", d.name()}, {"file_bytes", d.file_bytes()}};
  if (const auto bad = d.error()) {
    j["error"] = *bad;
    return j;
  }
  const DeeReader& r = d.reader();
  j["elements"] = r.index().size();
  j["samples"] = r.sample_count();
  j["cell_size"] = r.cell_size();
  j["error"] = nullptr;
  return j;
}

// The path of a route as the regex cpp-httplib matches: each {param} one path segment.
std::string route_regex(const std::string& path) {
  return std::regex_replace(path, std::regex(R"(\{[a-z_]+\})"), "([^/]+)");
}

std::string host_of(const Request& req, const std::string& fallback) {
  std::string host = req.get_header_value("Host");
  if (host.empty()) return fallback;
  if (host.front() == '[') return host.substr(0, host.find(']') + 1);  // IPv6 literal
  return host.substr(0, host.find(':'));
}

}  // namespace

struct HttpApi::Impl {
  HttpOptions options;
  ServerContext& ctx;
  SessionManager& sessions;
  JobManager& jobs;
  WebSocketServer& ws;
  httplib::Server server;
  int port = 0;

  using Handler = void (Impl::*)(const Request&, Response&);
  struct Route {
    RouteInfo info;
    Handler handler;
  };
  static const std::vector<Route>& table();

  Impl(HttpOptions o, ServerContext& c, SessionManager& s, JobManager& j, WebSocketServer& w)
      : options(std::move(o)), ctx(c), sessions(s), jobs(j), ws(w) {}

  // --- service ---
  void health(const Request&, Response& res) { send_json(res, {{"status", "ok"}}); }
  void version(const Request&, Response& res) {
    send_json(res, {{"name", "de-server"}, {"version", DE_VERSION}, {"api", kApiVersion}});
  }
  void config(const Request&, Response& res) {
    const ServerLimits& l = ctx.limits;
    send_json(res, {{"websocket_port", ws.port()},
                    {"websocket_path", "/api/v1/sessions/{id}/ws"},
                    {"auth", options.access.required},
                    {"limits",
                     {{"max_pixels", l.max_pixels},
                      {"max_image_side", kMaxImageSide},
                      {"max_sessions", l.max_sessions},
                      {"max_body_bytes", l.max_body_bytes},
                      {"max_job_frames", l.max_job_frames},
                      {"max_jobs", l.max_jobs}}}});
  }
  void openapi(const Request&, Response& res) { res.set_content(kOpenApiYaml, "application/yaml"); }
  void metrics(const Request&, Response& res) {
    res.set_content(ctx.metrics.prometheus_text(), "text/plain; version=0.0.4; charset=utf-8");
  }

  // --- data ---
  void list_datasets(const Request&, Response& res) {
    ctx.catalog.rescan();
    json out = json::array();
    for (const auto& d : ctx.catalog.list()) out.push_back(dataset_json(*d));
    send_json(res, {{"datasets", out}});
  }
  void get_dataset(const Request& req, Response& res) {
    const auto d = find_dataset(ctx, req.matches[1]);
    json j = dataset_json(*d);
    const std::string& meta = d->reader().metadata();
    j["metadata"] = json::accept(meta) ? json::parse(meta) : json(meta);
    send_json(res, j);
  }
  void list_elements(const Request& req, Response& res) {
    const auto d = find_dataset(ctx, req.matches[1]);
    const auto& all = d->stats();
    const std::int64_t offset = query_integer(req, "offset", 0, INT64_MAX, 0);
    const std::int64_t limit = query_integer(req, "limit", 1, 10000, 100);
    const std::string sort = query_choice(req, "sort", {"id", "linear_length", "scalar_difference", "samples", "centre_line_length"});
    const std::string order = query_choice(req, "order", {"asc", "desc"});
    const double min_len = query_number(req, "min_length", 0, 1e300, 0);
    const double max_len = query_number(req, "max_length", 0, 1e300, 1e300);
    const double min_ds = query_number(req, "min_scalar_difference", -1e300, 1e300, -1e300);
    const double max_ds = query_number(req, "max_scalar_difference", -1e300, 1e300, 1e300);
    std::vector<const ElementStats*> chosen;
    for (const ElementStats& s : all)
      if (s.linear_length >= min_len && s.linear_length <= max_len && s.scalar_difference >= min_ds && s.scalar_difference <= max_ds)
        chosen.push_back(&s);
    auto key = [&](const ElementStats* s) -> double {
      if (sort == "linear_length") return s->linear_length;
      if (sort == "scalar_difference") return s->scalar_difference;
      if (sort == "samples") return s->samples;
      if (sort == "centre_line_length") return s->centre_line_length;
      return double(s->id);
    };
    std::stable_sort(chosen.begin(), chosen.end(), [&](const ElementStats* a, const ElementStats* b) {
      const double ka = key(a), kb = key(b);
      if (ka != kb) return order == "asc" ? ka < kb : ka > kb;
      return a->id < b->id;  // ties in id order, so pages are stable
    });
    json page = json::array();
    for (std::int64_t i = offset; i < std::int64_t(chosen.size()) && i < offset + limit; ++i) page.push_back(stats_json(*chosen[std::size_t(i)]));
    send_json(res, {{"dataset", d->name()}, {"total", chosen.size()}, {"offset", offset}, {"limit", limit}, {"elements", page}});
  }
  void get_element(const Request& req, Response& res) {
    const auto d = find_dataset(ctx, req.matches[1]);
    const auto id = std::uint64_t(integer_text(req.matches[2], "id", 0, INT64_MAX));
    const auto pos = d->reader().find(id);
    if (!pos) throw ApiError(404, "id", "no element with id " + std::to_string(id) + " in data set '" + d->name() + "'");
    const Element e = d->reader().load(*pos);
    json samples = json::array();
    for (const Sample& s : e.samples)
      samples.push_back({{"c", vec_json(s.c)}, {"q1", vec_json(s.q1)}, {"q2", vec_json(s.q2)}, {"r1", s.r1}, {"r2", s.r2}, {"sigma", s.sigma}});
    json j = stats_json(d->stats()[*pos]);
    j["samples_data"] = samples;
    send_json(res, j);
  }

  // --- rendering ---
  std::uint64_t client_owner(const Request& req) const { return std::hash<std::string>{}(req.remote_addr); }

  void render(const Request& req, Response& res) {
    const RenderRequest r = parse_render_request(parse_json_body(req.body));
    check_image_size(ctx, r.settings.width, r.settings.height);
    const auto cached = scene_for(ctx, r.scene);
    const RenderScene& scene = *cached->scene;
    const Camera camera = resolve_camera(r.camera, scene, r.settings.width, r.settings.height);
    const EncodedImage img = ctx.scheduler.run(Priority::request, client_owner(req), [&] {
      Framebuffer fb(r.settings.width, r.settings.height);
      return render_and_encode(scene, camera, r.settings, r.accumulate, true, fb, r.format, r.quality);
    });
    ctx.metrics.frame_rendered(FrameKind::rest, img.render_ms, img.rays);
    res.set_header("X-Camera", camera_json(camera).dump());
    res.set_header("X-Render-Ms", std::to_string(img.render_ms));
    res.set_header("X-Encode-Ms", std::to_string(img.encode_ms));
    res.set_header("X-Accumulated", std::to_string(img.accumulated));
    res.set_header("X-Rays", json{{"primary", img.rays.primary}, {"shadow", img.rays.shadow}, {"ao", img.rays.ao}}.dump());
    res.set_content(std::string(img.bytes.begin(), img.bytes.end()), format_info(r.format).mime);
  }

  void pick_pixel(const Request& req, Response& res) {
    const PickRequest p = parse_pick_request(parse_json_body(req.body));
    check_image_size(ctx, p.width, p.height);
    const auto cached = scene_for(ctx, p.scene);
    const RenderScene& scene = *cached->scene;
    const Camera camera = resolve_camera(p.camera, scene, p.width, p.height);
    const auto hit = pick(scene, camera, p.width, p.height, p.x, p.y);
    if (!hit) return send_json(res, {{"hit", false}, {"camera", camera_json(camera)}});
    send_json(res, {{"hit", true},
                    {"element", hit->element_id},
                    {"sample", hit->segment},
                    {"point", {hit->point.x, hit->point.y, hit->point.z}},
                    {"depth", hit->depth},
                    {"camera", camera_json(camera)}});
  }

  // --- sessions ---
  json session_links(const Request& req, const std::string& id) const {
    const std::string base = "/api/v1/sessions/" + id;
    const std::string host = host_of(req, options.host);
    return {{"id", id},
            {"websocket_url", "ws://" + host + ":" + std::to_string(ws.port()) + base + "/ws"},
            {"websocket_path", base + "/ws"},
            {"mjpeg_url", base + "/mjpeg"},
            {"camera_url", base + "/camera"},
            {"messages_url", base + "/messages"}};
  }
  std::shared_ptr<Session> session_of(const Request& req) const {
    auto s = sessions.find(req.matches[1]);
    if (!s) throw ApiError(404, "id", "no session with id " + std::string(req.matches[1]));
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
    const auto s = sessions.create(scene, camera, settings);
    send_json(res, session_links(req, s->id()), 201);
  }
  void list_sessions(const Request&, Response& res) {
    json out = json::array();
    for (const auto& s : sessions.list()) out.push_back(s->describe());
    send_json(res, {{"sessions", out}});
  }
  void get_session(const Request& req, Response& res) {
    json j = session_of(req)->describe();
    j.update(session_links(req, j["id"]));
    send_json(res, j);
  }
  void delete_session(const Request& req, Response& res) {
    if (!sessions.close(req.matches[1], "closed by DELETE")) throw ApiError(404, "id", "no session with id " + std::string(req.matches[1]));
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
    send_json(res, {{"accepted", true}}, 202);
  }
  void session_camera(const Request& req, Response& res) { session_message(req, res, true); }
  void session_messages(const Request& req, Response& res) { session_message(req, res, false); }
  void session_mjpeg(const Request& req, Response& res) {
    const auto session = session_of(req);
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
        [sink, session](bool) { session->detach(sink.get()); });
  }

  // --- jobs ---
  void submit_job(const Request& req, Response& res) {
    const std::string id = jobs.submit(parse_job_request(parse_json_body(req.body)));
    send_json(res, *jobs.describe(id), 202);
    res.set_header("Location", "/api/v1/jobs/" + id);
  }
  void list_jobs(const Request&, Response& res) { send_json(res, {{"jobs", jobs.list()}}); }
  void get_job(const Request& req, Response& res) {
    const auto j = jobs.describe(req.matches[1]);
    if (!j) throw ApiError(404, "id", "no job with id " + std::string(req.matches[1]));
    send_json(res, *j);
  }
  void delete_job(const Request& req, Response& res) {
    switch (jobs.cancel_or_delete(req.matches[1])) {
      case JobManager::Removal::cancelled: return send_json(res, *jobs.describe(req.matches[1]));
      case JobManager::Removal::deleted: res.status = 204; return;
      case JobManager::Removal::not_found: throw ApiError(404, "id", "no job with id " + std::string(req.matches[1]));
    }
  }
  void send_file(Response& res, const std::filesystem::path& path, const std::string& type) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw ApiError(500, "", "cannot read " + path.filename().string());
    res.set_content(std::string(std::istreambuf_iterator<char>(in), {}), type);
  }
  void get_job_frame(const Request& req, Response& res) {
    const std::string id = req.matches[1], n = req.matches[2];
    if (!jobs.describe(id)) throw ApiError(404, "id", "no job with id " + id);
    const auto frame = jobs.frame_file(id, int(integer_text(n, "n", 0, kMaxJobFrames)));
    if (!frame) throw ApiError(404, "n", "job " + id + " has no finished frame " + n);
    send_file(res, frame->path, format_info(frame->format).mime);
  }
  void get_job_archive(const Request& req, Response& res) {
    const auto path = jobs.archive_file(req.matches[1]);
    if (!path) throw ApiError(404, "id", "no job with id " + std::string(req.matches[1]));
    res.set_header("Content-Disposition", "attachment; filename=\"job-" + std::string(req.matches[1]) + ".tar\"");
    send_file(res, *path, "application/x-tar");
  }

  // Every handler's errors become JSON answers.
  void guarded(Handler h, const Request& req, Response& res) {
    try {
      (this->*h)(req, res);
    } catch (const ApiError& e) {
      send_error(res, e.status(), e.field(), e.what());
    } catch (const RequestError& e) {
      send_error(res, 400, e.field(), e.what());
    } catch (const DeeError& e) {
      send_error(res, 422, "dataset", e.what());
    } catch (const std::exception& e) {
      send_error(res, 500, "", e.what());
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

void HttpApi::Impl::install() {
  server.new_task_queue = [] { return new httplib::ThreadPool(64); };  // MJPEG streams hold a thread each
  server.set_payload_max_length(ctx.limits.max_body_bytes);
  server.set_tcp_nodelay(true);

  // Authorisation before routing: the header, ?token= or the page's cookie.
  server.set_pre_routing_handler([this](const Request& req, Response& res) {
    if (!options.access.required) return httplib::Server::HandlerResponse::Unhandled;
    // The page's files are the same for everyone and hold no data; the page asks for the token
    // (from its URL) when it calls the API.
    if (req.path.rfind("/api/", 0) != 0) return httplib::Server::HandlerResponse::Unhandled;
    for (const Route& r : table())
      if (r.info.public_route && req.path == r.info.path) return httplib::Server::HandlerResponse::Unhandled;
    const std::string query = req.has_param("token") ? req.get_param_value("token") : "";
    if (options.access.allows(req.get_header_value("Authorization"), query) ||
        options.access.allows("", cookie_token(req))) {
      if (!query.empty()) res.set_header("Set-Cookie", "de_token=" + query + "; Path=/; HttpOnly; SameSite=Strict");
      return httplib::Server::HandlerResponse::Unhandled;
    }
    send_error(res, 401, "token", "missing or wrong access token (Authorization: Bearer TOKEN, or ?token=TOKEN)");
    return httplib::Server::HandlerResponse::Handled;
  });

  for (const Route& r : table()) {
    const std::string pattern = route_regex(r.info.path);
    auto handler = [this, h = r.handler](const Request& req, Response& res) { guarded(h, req, res); };
    if (r.info.method == "GET") server.Get(pattern, handler);
    else if (r.info.method == "POST") server.Post(pattern, handler);
    else if (r.info.method == "DELETE") server.Delete(pattern, handler);
  }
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
  server.set_logger([this](const Request&, const Response& res) { ctx.metrics.request(res.status); });
}

HttpApi::HttpApi(HttpOptions options, ServerContext& ctx, SessionManager& sessions, JobManager& jobs, WebSocketServer& ws)
    : impl_(std::make_unique<Impl>(std::move(options), ctx, sessions, jobs, ws)) {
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
