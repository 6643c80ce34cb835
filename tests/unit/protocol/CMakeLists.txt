# Tests of de_protocol: request parsing and session messages.
target_sources(de_unit_tests PRIVATE
  request_parsing_test.cpp
)
