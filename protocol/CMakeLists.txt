# protocol: the contracts of the service. The specs are the .md and .yaml files beside this one;
# de_protocol is their C++ side (request parsing and the frame format, with nlohmann-json).
find_package(nlohmann_json 3 REQUIRED)
add_library(de_protocol json_fields.cpp render_request.cpp session_messages.cpp)
target_link_libraries(de_protocol PUBLIC de_render nlohmann_json::nlohmann_json)
