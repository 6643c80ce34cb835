# de-server: the render service's program (options, start, graceful stop).
find_package(CLI11 REQUIRED)
add_executable(de-server de_server_main.cpp)
target_link_libraries(de-server PRIVATE de_server_transport CLI11::CLI11)
