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
option(PEAKCAST_BUILD_PYTHON "Build the Python package (python/) when pybind11 and the Python headers are found" ON)
option(PEAKCAST_BUILD_FUZZ "Build the libFuzzer targets (tests/fuzz; clang only, the fuzz preset)" OFF)

# A compiler cache between builds (Debian ccache; scripts/install-deps.sh): its directory is
# outside the tree (~/.cache/ccache), paths are taken relative to the source root, so a fresh
# clone elsewhere on the same machine (CI) reuses every unchanged translation unit. The
# sloppiness settings let precompiled headers (tests/) be cached. -DPEAKCAST_CCACHE=OFF: none.
option(PEAKCAST_CCACHE "Compile through ccache when it is installed" ON)
if(PEAKCAST_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  find_program(PEAKCAST_CCACHE_PROGRAM ccache)
  if(PEAKCAST_CCACHE_PROGRAM)
    set(_peakcast_launcher env CCACHE_BASEDIR=${CMAKE_SOURCE_DIR} CCACHE_NOHASHDIR=1
        CCACHE_SLOPPINESS=pch_defines,time_macros,include_file_mtime,include_file_ctime ${PEAKCAST_CCACHE_PROGRAM})
    set(CMAKE_C_COMPILER_LAUNCHER ${_peakcast_launcher})
    set(CMAKE_CXX_COMPILER_LAUNCHER ${_peakcast_launcher})
  endif()
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(PeakcastDeps)

# docs/algorithms.md §1.5: the reference runs without fast-math and without FP contraction, so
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
# The Python package (docs/python.md); left out, with a message, without pybind11. Not in the
# sanitizer tree: an extension module cannot carry ASan into an uninstrumented interpreter.
if(PEAKCAST_BUILD_PYTHON AND NOT PEAKCAST_BUILD_FUZZ)
  add_subdirectory(python)
endif()
