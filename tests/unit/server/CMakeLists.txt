# Tests of the server's libraries: de_server_domain, de_server_transport.
target_sources(de_unit_tests PRIVATE
  domain/render_scheduler_test.cpp
  domain/scene_cache_test.cpp
  transport/access_token_test.cpp
)
