cmake_minimum_required(VERSION 3.22)
project(dissipation_element_geometry VERSION 0.1.0 LANGUAGES CXX)

# Build settings: C++20, Release unless told otherwise, warnings on.
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
# Every program lands in BUILD_DIR/bin (the scripts and tests look for them there).
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

option(DE_SANITIZE "Build with address and undefined-behaviour sanitizers" OFF)
# Fuzz build (clang): the libraries with libFuzzer's coverage, ASan and UBSan, and the fuzz
# targets of tests/fuzz only.
option(DE_FUZZ "Build the libFuzzer targets (needs clang)" OFF)
option(DE_WERROR "Treat warnings as errors" OFF)
# The kernels run where they are built (deploy/ builds on the machine that runs them); native
# code gives them hardware FMA, which the robust solvers use in every step.
option(DE_NATIVE_ARCH "Optimise for the build machine's CPU (-march=native)" ON)

# ccache (deploy/setup.sh installs it) makes every build after the first cheap: the release,
# sanitizer and fuzz builds of deploy/test.sh, and a fresh build folder on a warm cache.
find_program(DE_CCACHE ccache)
if(DE_CCACHE)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${DE_CCACHE})
endif()

add_compile_options(-Wall -Wextra -Wpedantic -Wshadow -Wfloat-conversion)
# Nothing reads errno after a math call; without this every sqrt carries a branch for it.
add_compile_options(-fno-math-errno)
# GCC 12 reports a false -Wrestrict inside std::string concatenation (GCC bug 105329).
add_compile_options(-Wno-restrict)
if(DE_NATIVE_ARCH)
  add_compile_options(-march=native)
endif()
if(DE_WERROR)
  add_compile_options(-Werror)
endif()
if(DE_SANITIZE OR DE_FUZZ)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(DE_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

enable_testing()

# de_library(): how every library of the project is declared, with the libraries it may use;
# it checks the layering (ARCHITECTURE.md, "Libraries and layers") at configure time.
include(cmake/de_library.cmake)

# Bottom to top: a library may use only libraries declared before it.
add_subdirectory(core)
add_subdirectory(approx)
add_subdirectory(protocol)
if(DE_FUZZ)
  add_subdirectory(tests/fuzz)
else()
  add_subdirectory(server)
  add_subdirectory(tests)
endif()

de_check_layers()
