// The service itself: health, version, configuration, the OpenAPI spec, metrics.
#include "server/transport/api_routes.h"

namespace de {

namespace {

using httplib::Request;
using httplib::Response;

constexpr const char* kApiVersion = "v1";

void health(ApiContext&, const Request&, Response& res) { send_json(res, health_json()); }

void version(ApiContext&, const Request&, Response& res) { send_json(res, version_json(DE_VERSION, kApiVersion)); }

void config(ApiContext& api, const Request&, Response& res) {
  const ServerLimits& l = api.ctx.limits;
  send_json(res,
            config_json(api.ws.port(), api.access.required(),
                        {l.max_pixels, l.max_sessions, l.max_body_bytes, l.max_job_frames, l.max_jobs}, api.options.public_url));
}

void openapi(ApiContext&, const Request&, Response& res) { res.set_content(kOpenApiYaml, "application/yaml"); }

void metrics(ApiContext& api, const Request&, Response& res) {
  res.set_content(api.ctx.metrics.prometheus_text(), "text/plain; version=0.0.4; charset=utf-8");
}

}  // namespace

std::vector<ApiRoute> service_routes() {
  return {
      {{"GET", "/api/v1/health", true}, health},    {{"GET", "/api/v1/version", false}, version},
      {{"GET", "/api/v1/config", false}, config},   {{"GET", "/api/v1/openapi.yaml", false}, openapi},
      {{"GET", "/api/v1/metrics", false}, metrics},
  };
}

}  // namespace de
