# tests: unit tests (GoogleTest, run by ctest), the stability harness they share with the
# benchmarks, and the benchmarks themselves (which report, never pass or fail on time).
find_package(GTest REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)

add_library(de_stability STATIC
  stability/reference_intersect.cpp
  stability/ray_families.cpp
  stability/stability_eval.cpp
)
target_link_libraries(de_stability PUBLIC de_geometry Threads::Threads)

add_executable(de-bench-stability bench/stability_bench.cpp)
target_link_libraries(de-bench-stability PRIVATE de_stability nlohmann_json::nlohmann_json)

# Watertightness at the joints: needs Embree scenes (de_render).
add_library(de_joint_rays STATIC stability/joint_rays.cpp)
target_link_libraries(de_joint_rays PUBLIC de_render)
add_executable(de-bench-joints bench/joint_quality.cpp)
target_link_libraries(de-bench-joints PRIVATE de_joint_rays nlohmann_json::nlohmann_json)

# The DNS solver against FFTW's own transforms.
add_executable(de-bench-dns bench/dns_step_bench.cpp)
target_link_libraries(de-bench-dns PRIVATE de_field nlohmann_json::nlohmann_json)
find_library(DE_FFTW_THREADS fftw3_threads REQUIRED)
target_link_libraries(de-bench-dns PRIVATE ${DE_FFTW_THREADS} fftw3)

add_subdirectory(unit)
add_subdirectory(mpi)
