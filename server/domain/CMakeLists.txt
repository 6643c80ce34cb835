# de_server_domain: data sets and element queries, scene cache, scheduler, sessions, jobs and
# metrics; typed errors, no HTTP. May depend on: de_protocol, de_render and below, libarchive,
# prometheus-cpp (core only: the registry and its text format; the HTTP side serves the page).
find_package(LibArchive REQUIRED)
find_package(Threads REQUIRED)
find_package(prometheus-cpp CONFIG REQUIRED)
de_library(de_server_domain
  SOURCES dataset_catalog.cpp element_query.cpp scene_cache.cpp render_scheduler.cpp metrics.cpp frame_renderer.cpp
          server_context.cpp server_render_service.cpp random_id.cpp moving_quality.cpp session.cpp session_manager.cpp
          job.cpp job_archive.cpp job_store.cpp job_manager.cpp
  USES de_protocol
  PUBLIC Threads::Threads
  PRIVATE LibArchive::LibArchive prometheus-cpp::core)
