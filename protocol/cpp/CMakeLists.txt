# de_protocol: request parsing, response JSON and the session messages of the contracts in
# protocol/. May depend on: de_render, de_geometry, de_util, nlohmann-json.
find_package(nlohmann_json 3 REQUIRED)
de_library(de_protocol
  SOURCES json_fields.cpp render_request.cpp session_messages.cpp responses.cpp frame_depth.cpp
  USES de_render
  PUBLIC nlohmann_json::nlohmann_json)
