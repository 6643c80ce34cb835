# core: the geometry of compact DE approximations and their rendering, bottom to top: util,
# geometry, render, demo and export, then the command-line tools. Each folder's CMakeLists.txt says more.
add_subdirectory(util)
add_subdirectory(geometry)
add_subdirectory(render)
add_subdirectory(demo)
add_subdirectory(export)
add_subdirectory(tools)
