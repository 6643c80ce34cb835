# server: de-server, the render service, bottom to top: domain (what the service does), transport
# (how it is reached: REST, WebSocket, MJPEG), then the program.
add_subdirectory(domain)
add_subdirectory(transport)
add_subdirectory(tools)
