# Fuzz targets (libFuzzer, clang only; configure with -DDE_FUZZ=ON -DCMAKE_CXX_COMPILER=clang++):
# the .dee reader, the raw field reader, the REST request parsers, the session messages. Seed
# corpora are in corpus/<target>/; tests/fuzz/run.sh runs each for a bounded time.
foreach(target dee_reader field_reader requests client_messages)
  add_executable(${target}_fuzz ${target}_fuzz.cpp)
  target_link_options(${target}_fuzz PRIVATE -fsanitize=fuzzer)
endforeach()
target_link_libraries(dee_reader_fuzz PRIVATE de_geometry)
target_link_libraries(field_reader_fuzz PRIVATE de_field)
target_link_libraries(requests_fuzz PRIVATE de_protocol)
target_link_libraries(client_messages_fuzz PRIVATE de_protocol)
