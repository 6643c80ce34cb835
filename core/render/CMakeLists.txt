# de_render: Embree device and geometries, render scenes, camera, renderer and shading, picking,
# images. May depend on: de_geometry, de_util, Embree 3, TBB, TurboJPEG, OpenImageIO.
find_package(embree 3 REQUIRED)
find_package(TBB REQUIRED)
# OpenImageIO through pkg-config: Debian's CMake export of it references tools and Python
# bindings that its -dev package does not install.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET GLOBAL OpenImageIO)
find_package(libjpeg-turbo REQUIRED)
de_library(de_render
  SOURCES embree_device.cpp tubelet_array.cpp tubelet_geometry.cpp round_curve_geometry.cpp render_scene.cpp image_format.cpp
          camera.cpp framebuffer.cpp element_colors.cpp renderer.cpp pick.cpp image_io.cpp
  USES de_geometry
  PUBLIC embree TBB::tbb
  PRIVATE PkgConfig::OIIO libjpeg-turbo::turbojpeg)
