# The command-line tools of core: de-scene (make and inspect .dee files), de-render (images
# and the render benchmark) and de-export (VTK files for ParaView). cli_main.h is the exit-code convention every tool shares.
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
add_executable(de-scene de_scene_main.cpp)
target_link_libraries(de-scene PRIVATE de_demo de_geometry CLI11::CLI11)

add_executable(de-render de_render_main.cpp)
target_link_libraries(de-render PRIVATE de_render de_demo nlohmann_json::nlohmann_json CLI11::CLI11)

add_executable(de-export de_export_main.cpp)
target_link_libraries(de-export PRIVATE de_export CLI11::CLI11)
