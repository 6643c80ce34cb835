# server: de-server, the render service (REST on cpp-httplib, WebSocket on Boost.Beast).
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
find_package(Boost 1.74 REQUIRED)
find_package(LibArchive REQUIRED)
find_package(Threads REQUIRED)
find_package(CLI11 REQUIRED)

# The OpenAPI spec is compiled in, so the server serves exactly the file in protocol/.
set(openapi ${PROJECT_SOURCE_DIR}/protocol/openapi.yaml)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${openapi})
file(READ ${openapi} DE_OPENAPI_YAML)
configure_file(openapi_yaml.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/openapi_yaml.cpp @ONLY)

add_library(de_server
  access_token.cpp
  dataset_catalog.cpp
  scene_cache.cpp
  render_scheduler.cpp
  metrics.cpp
  frame_renderer.cpp
  server_context.cpp
  session.cpp
  session_manager.cpp
  mjpeg_stream.cpp
  websocket_server.cpp
  job_manager.cpp
  http_api.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/openapi_yaml.cpp
)
target_compile_definitions(de_server PRIVATE DE_VERSION="${PROJECT_VERSION}")
target_link_libraries(de_server PUBLIC de_protocol PRIVATE PkgConfig::HTTPLIB Boost::headers LibArchive::LibArchive Threads::Threads)

add_executable(de-server de_server_main.cpp)
target_link_libraries(de-server PRIVATE de_server CLI11::CLI11)
