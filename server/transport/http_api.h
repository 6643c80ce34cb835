// The REST API under /api/v1 (protocol/openapi.yaml), on cpp-httplib: data sets and elements,
// rendering and picking, sessions (with the MJPEG fallback), batch jobs, metrics, and the web
// page. Every route is one entry of routes(), which `de-server --list-routes` prints and a test
// compares with the OpenAPI spec. Every error is a 4xx/5xx with {"error": {"field", "message"}}
// (error_answer.h says which status).
#pragma once

#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "server/domain/job_manager.h"
#include "server/domain/server_context.h"
#include "server/domain/session_manager.h"
#include "server/transport/access_policy.h"
#include "server/transport/guarded_http_server.h"
#include "server/transport/route_info.h"
#include "server/transport/websocket_server.h"

namespace de {

struct HttpOptions {
  std::string host = "127.0.0.1";
  int port = 8080;                   // 0: any free port
  std::filesystem::path web_dir;     // served at / when it exists
  std::filesystem::path vendor_dir;  // the page's third-party modules, served at /vendor/ when it exists
  ConnectionLimits connections;
  int max_mjpeg_streams = 16;        // each holds a worker thread of the 64
  std::string public_url;            // where a proxy serves the page ("" : clients reach us directly)
  std::string public_websocket_url;  // where it serves the WebSocket port ("": under public_url)
};

class HttpApi {
 public:
  HttpApi(HttpOptions options, const AccessPolicy& access, ServerContext& ctx, SessionManager& sessions, JobManager& jobs,
          WebSocketServer& ws);
  ~HttpApi();

  // Binds (throws std::runtime_error naming the address); returns the port.
  int bind();
  // Serves until stop().
  void listen();
  void stop();

  static std::vector<RouteInfo> routes();

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

// The OpenAPI spec, compiled in from protocol/openapi.yaml.
extern const char* const kOpenApiYaml;

}  // namespace de
