# de_server_domain: data sets and element queries, scene cache, scheduler, sessions, jobs and
# metrics; typed errors, no HTTP. May depend on: de_protocol, de_render and below, libarchive.
find_package(LibArchive REQUIRED)
find_package(Threads REQUIRED)
de_library(de_server_domain
  SOURCES dataset_catalog.cpp scene_cache.cpp render_scheduler.cpp metrics.cpp frame_renderer.cpp
          server_context.cpp session.cpp session_manager.cpp job_manager.cpp
  USES de_protocol
  PUBLIC Threads::Threads
  PRIVATE LibArchive::LibArchive)
