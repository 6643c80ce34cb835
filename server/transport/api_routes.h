// What the REST API's handlers share, within de_server_transport: the server's parts they answer
// from, the form of a handler and of a route, and how an answer is written. Each resource's
// handlers and routes are in a file of their own (service_routes.cpp, dataset_routes.cpp,
// render_routes.cpp, session_routes.cpp, job_routes.cpp); http_api.cpp serves them all.
#pragma once

#include <httplib.h>

#include <atomic>
#include <optional>
#include <string>
#include <vector>

#include "protocol/cpp/json_fields.h"
#include "protocol/cpp/responses.h"
#include "server/domain/job_manager.h"
#include "server/domain/server_context.h"
#include "server/domain/server_render_service.h"
#include "server/domain/session_manager.h"
#include "server/transport/access_policy.h"
#include "server/transport/element_query_parameters.h"
#include "server/transport/error_answer.h"
#include "server/transport/http_api.h"
#include "server/transport/route_info.h"
#include "server/transport/websocket_server.h"

namespace de {

struct ApiContext {
  ApiContext(HttpOptions o, const AccessPolicy& a, ServerContext& c, SessionManager& s, JobManager& j, WebSocketServer& w)
      : options(std::move(o)), access(a), ctx(c), renders(c), sessions(s), jobs(j), ws(w) {}

  const HttpOptions options;
  const AccessPolicy& access;
  ServerContext& ctx;
  ServerRenderService renders;
  SessionManager& sessions;
  JobManager& jobs;
  WebSocketServer& ws;
  std::atomic<int> mjpeg_streams{0};
};

// A handler throws the errors of error_answer.h; http_api.cpp turns them into answers.
using ApiHandler = void (*)(ApiContext& api, const httplib::Request& req, httplib::Response& res);

struct ApiRoute {
  RouteInfo info;
  ApiHandler handler;
};

std::vector<ApiRoute> service_routes();
std::vector<ApiRoute> dataset_routes();
std::vector<ApiRoute> render_routes();
std::vector<ApiRoute> session_routes();
std::vector<ApiRoute> job_routes();

inline void send_json(httplib::Response& res, const nlohmann::json& body, int status = 200) {
  res.status = status;
  res.set_content(json_text(body), "application/json");
}

inline void send_error(httplib::Response& res, int status, const std::string& field, const std::string& message) {
  res.status = status;
  res.set_content(error_body(field, message), "application/json");
}

inline QueryParameters query_parameters(const httplib::Request& req) {
  return QueryParameters([&req](const std::string& key) -> std::optional<std::string> {
    if (!req.has_param(key)) return std::nullopt;
    return req.get_param_value(key);
  });
}

}  // namespace de
