# de_server_transport: REST routes on cpp-httplib, WebSocket on Boost.Beast, MJPEG, the access
# policy; maps domain errors to HTTP once. May depend on: de_server_domain and below.
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET GLOBAL cpp-httplib)
find_package(Boost 1.74 REQUIRED)

# The OpenAPI spec is compiled in, so the server serves exactly the file in protocol/.
set(openapi ${PROJECT_SOURCE_DIR}/protocol/openapi.yaml)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${openapi})
file(READ ${openapi} DE_OPENAPI_YAML)
configure_file(openapi_yaml.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/openapi_yaml.cpp @ONLY)

de_library(de_server_transport
  SOURCES access_policy.cpp content_coding.cpp error_answer.cpp url_values.cpp element_query_parameters.cpp mjpeg_stream.cpp
          websocket_server.cpp guarded_http_server.cpp request_gate.cpp
          service_routes.cpp dataset_routes.cpp render_routes.cpp session_routes.cpp job_routes.cpp http_api.cpp
          ${CMAKE_CURRENT_BINARY_DIR}/openapi_yaml.cpp
  USES de_server_domain
  PUBLIC PkgConfig::HTTPLIB Boost::headers)
target_compile_definitions(de_server_transport PRIVATE DE_VERSION="${PROJECT_VERSION}")

# Boost.Beast's templates under the sanitizers are the sanitizer build's longest compile (about
# 250 s at -O1 on 2 cores, a third less at -O0); the WebSocket code runs only briefly in tests.
if(DE_SANITIZE)
  set_source_files_properties(websocket_server.cpp PROPERTIES COMPILE_OPTIONS -O0)
endif()
