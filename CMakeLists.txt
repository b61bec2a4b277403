cmake_minimum_required(VERSION 3.25)
project(peakcast VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(PEAKCAST_BUILD_TESTS "Build the GoogleTest suite" ON)
option(PEAKCAST_BUILD_BENCH "Build the Google Benchmark suite" ON)
option(PEAKCAST_BUILD_FUZZ "Build the libFuzzer targets (tests/fuzz; clang only, the fuzz preset)" OFF)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(PeakcastDeps)

# ALGORITHMS.md §1.5: the reference runs without fast-math and without FP contraction, so
# float results do not depend on vectorisation or on the compiler's FMA choices.
add_compile_options(-ffp-contract=off -fno-fast-math -Wall -Wextra -Wno-unused-parameter)

# Fuzzing (tests/fuzz/README.md): every library instrumented for libFuzzer's coverage and
# checked by ASan + UBSan (any UB aborts); the fuzz targets add -fsanitize=fuzzer.
if(PEAKCAST_BUILD_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "peakcast: PEAKCAST_BUILD_FUZZ needs clang (cmake --preset fuzz; apt-get install clang-14 libclang-rt-14-dev)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -gline-tables-only)
  add_link_options(-fsanitize=address,undefined)
endif()

add_subdirectory(src)
if(PEAKCAST_GPU)
  add_subdirectory(gpu)  # the GLSL path (gpu/README.md)
endif()
add_subdirectory(data_gen)
add_subdirectory(eval/sweep)
add_subdirectory(eval/conformance)
if(PEAKCAST_BUILD_BENCH)
  add_subdirectory(eval/bench)
endif()
# VTK 9 peers beside peakcast (eval/peers); left out when VTK's rendering modules are missing.
add_subdirectory(eval/peers)
if(PEAKCAST_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(PEAKCAST_BUILD_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
