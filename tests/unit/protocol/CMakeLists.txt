# Tests of de_protocol: request parsing, session messages and the answers' JSON.
target_sources(de_unit_tests PRIVATE
  frame_depth_test.cpp
  request_parsing_test.cpp
  responses_test.cpp
)
