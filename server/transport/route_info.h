// One route of the REST API as the OpenAPI spec names it: what `de-server --list-routes` prints,
// what the request gate asks, and what a test compares with protocol/openapi.yaml.
#pragma once

#include <string>

namespace de {

struct RouteInfo {
  std::string method;  // GET, POST, DELETE
  std::string path;    // as the OpenAPI spec writes it: /api/v1/jobs/{id}
  bool public_route;   // served without the token
};

}  // namespace de
