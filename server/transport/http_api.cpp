#include "server/transport/http_api.h"

#include <httplib.h>

#include <filesystem>

#include "server/transport/api_routes.h"
#include "server/transport/content_coding.h"
#include "server/transport/request_gate.h"

namespace de {

namespace {

using httplib::Request;
using httplib::Response;

// Whether a request carries a body, however it is framed.
bool has_body(const Request& req) {
  const std::string length = req.get_header_value("Content-Length");
  return req.has_header("Transfer-Encoding") || (!length.empty() && length != "0");
}

// Every route, by resource, in the order --list-routes prints them.
const std::vector<ApiRoute>& route_table() {
  static const std::vector<ApiRoute> routes = [] {
    std::vector<ApiRoute> all;
    for (auto part : {service_routes, dataset_routes, render_routes, session_routes, job_routes})
      for (ApiRoute& r : part()) all.push_back(std::move(r));
    return all;
  }();
  return routes;
}

}  // namespace

struct HttpApi::Impl {
  ApiContext api;
  GuardedHttpServer server{api.options.connections};
  RequestGate gate{routes(), api.access};
  int port = 0;

  Impl(HttpOptions o, const AccessPolicy& a, ServerContext& c, SessionManager& s, JobManager& j, WebSocketServer& w)
      : api(std::move(o), a, c, s, j, w) {}

  // Every handler's errors become JSON answers.
  void guarded(ApiHandler h, const Request& req, Response& res) {
    try {
      h(api, req, res);
    } catch (const std::exception& e) {
      const ErrorAnswer a = error_answer(e);
      send_error(res, a.status, a.field, a.message);
    }
  }

  void install();
};

void HttpApi::Impl::install() {
  const HttpOptions& options = api.options;
  const std::size_t max_body_bytes = api.ctx.limits.max_body_bytes;
  server.new_task_queue = [] { return new httplib::ThreadPool(64); };  // MJPEG streams hold a thread each
  server.set_payload_max_length(max_body_bytes);
  server.set_tcp_nodelay(true);

  // Before routing, and so before any body is read (request_gate.h).
  server.set_pre_routing_handler([this](const Request& req, Response& res) {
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
    const GateVerdict v =
        gate.check({req.method,
                    req.path,
                    has_body(req),
                    req.get_header_value("Content-Encoding"),
                    {req.get_header_value("Authorization"), req.has_param("token") ? req.get_param_value("token") : "",
                     cookie_token(req.get_header_value("Cookie"))}});
    if (v.admitted) {
      if (!v.set_cookie.empty()) res.set_header("Set-Cookie", v.set_cookie);
      return httplib::Server::HandlerResponse::Unhandled;
    }
    send_error(res, v.status, v.field, v.message);
    if (has_body(req)) GuardedHttpServer::close_after_response();  // its body is never read
    return httplib::Server::HandlerResponse::Handled;
  });

  for (const ApiRoute& r : route_table()) {
    const std::string pattern = route_regex(r.info.path);
    auto handler = [this, h = r.handler](const Request& req, Response& res) { guarded(h, req, res); };
    if (r.info.method == "GET") server.Get(pattern, handler);
    else if (r.info.method == "DELETE") server.Delete(pattern, handler);
    else if (r.info.method == "POST") {
      // The body is read here, within the limit whatever its framing (cpp-httplib checks only
      // Content-Length), then handed on as cpp-httplib would have: in req.body.
      server.Post(pattern,
                  [this, max_body_bytes, h = r.handler](const Request& req, Response& res, const httplib::ContentReader& read) {
                    std::string body;
                    bool over = false;
                    if (has_body(req) && !read([&](const char* data, std::size_t n) {
                          over = body.size() + n > max_body_bytes;
                          if (!over) body.append(data, n);
                          return !over;
                        })) {
                      GuardedHttpServer::close_after_response();
                      if (over || res.status == 413)
                        return send_error(res, 413, "", "the request body is over this server's limit");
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
  server.set_exception_handler(
      [](const Request&, Response& res, std::exception_ptr) { send_error(res, 500, "", "internal error"); });
  server.set_logger([this](const Request&, const Response& res) { api.ctx.metrics.request(res.status); });
}

HttpApi::HttpApi(HttpOptions options, const AccessPolicy& access, ServerContext& ctx, SessionManager& sessions, JobManager& jobs,
                 WebSocketServer& ws)
    : impl_(std::make_unique<Impl>(std::move(options), access, ctx, sessions, jobs, ws)) {
  impl_->install();
}

HttpApi::~HttpApi() = default;

int HttpApi::bind() {
  const auto& o = impl_->api.options;
  impl_->port = o.port == 0 ? impl_->server.bind_to_any_port(o.host) : (impl_->server.bind_to_port(o.host, o.port) ? o.port : -1);
  if (impl_->port <= 0) throw std::runtime_error("--listen: cannot listen on " + o.host + ":" + std::to_string(o.port));
  return impl_->port;
}

void HttpApi::listen() { impl_->server.listen_after_bind(); }
void HttpApi::stop() { impl_->server.stop(); }

std::vector<RouteInfo> HttpApi::routes() {
  std::vector<RouteInfo> out;
  for (const ApiRoute& r : route_table()) out.push_back(r.info);
  return out;
}

}  // namespace de
