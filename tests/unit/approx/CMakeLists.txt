# Tests of approx's libraries: de_field, de_extract, de_fit.
target_sources(de_unit_tests PRIVATE
  field/field_io_test.cpp
  field/synthetic_fields_test.cpp
  field/dns_solver_test.cpp
  field/dns_run_test.cpp
  field/dns_field_statistics_test.cpp
  field/spectral_upsampling_test.cpp
  field/spectral_gradient_test.cpp
  extract/extraction_test.cpp
  extract/extraction_statistics_test.cpp
  extract/extremum_registry_test.cpp
  fit/approximation_test.cpp
  fit/approximation_metrics_test.cpp
  fit/approximation_batch_test.cpp
)
