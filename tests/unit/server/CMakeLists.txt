# Tests of the server's libraries: de_server_domain, de_server_transport.
target_sources(de_unit_tests PRIVATE
  domain/dataset_catalog_test.cpp
  domain/element_query_test.cpp
  domain/job_manager_test.cpp
  domain/metrics_test.cpp
  domain/render_scheduler_test.cpp
  domain/scene_cache_test.cpp
  domain/moving_quality_test.cpp
  domain/session_test.cpp
  transport/access_policy_test.cpp
  transport/content_coding_test.cpp
  transport/error_answer_test.cpp
  transport/mjpeg_stream_test.cpp
  transport/request_gate_test.cpp
  transport/url_values_test.cpp
)
