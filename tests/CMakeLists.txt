# One peakcast_tests binary (STYLE.md "Tests"), registered with ctest suite by suite
# (cmake/PeakcastTestSuites.cmake says why).
file(GLOB_RECURSE PEAKCAST_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(peakcast_tests ${PEAKCAST_TEST_SOURCES} test_util.cpp)
target_include_directories(peakcast_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(peakcast_tests PRIVATE peakcast_io peakcast_dist peakcast_oracle peakcast_datagen peakcast_eval peakcast_conformance GTest::gtest GTest::gtest_main
  VTK::IOXML VTK::IOLegacy VTK::IOImage VTK::CommonDataModel VTK::CommonCore ZLIB::ZLIB)
# The two paths, in test_util.cpp only (tests/test_paths.h says why).
target_compile_options(peakcast_tests PRIVATE -include ${CMAKE_CURRENT_SOURCE_DIR}/test_paths.h)
set_property(SOURCE test_util.cpp APPEND PROPERTY COMPILE_DEFINITIONS
  PEAKCAST_BIN_PATH="$<TARGET_FILE:peakcast>" PEAKCAST_SOURCE_DIR_PATH="${PROJECT_SOURCE_DIR}")
set_source_files_properties(test_util.cpp PROPERTIES SKIP_PRECOMPILE_HEADERS ON)
add_dependencies(peakcast_tests peakcast)
# One precompiled header of the third-party and standard headers that nearly every test file
# parses (GoogleTest, nlohmann-json, GLM, the std containers; ~170k preprocessed lines a
# file). Measured with GCC 12 -O2: 7 % off the test files' compile time (the rest is code
# generation, which a PCH does not share); the same header serves the clang sanitizer tree.
target_precompile_headers(peakcast_tests PRIVATE
  <gtest/gtest.h> <nlohmann/json.hpp> <glm/glm.hpp>
  <algorithm> <array> <cmath> <cstdint> <cstring> <filesystem> <fstream> <functional>
  <limits> <map> <random> <set> <sstream> <string> <string_view> <vector>)
# tests/gpu: the GLSL path against the CPU reference (compiled to a skip without it).
if(TARGET peakcast_gpu)
  target_link_libraries(peakcast_tests PRIVATE peakcast_gpu)
  # Its own definition: compiled without the target's precompiled header, whose macros differ.
  set_property(SOURCE gpu/gpu_test.cpp APPEND PROPERTY COMPILE_DEFINITIONS PEAKCAST_HAVE_GPU=1)
  set_source_files_properties(gpu/gpu_test.cpp PROPERTIES SKIP_PRECOMPILE_HEADERS ON)
endif()
# PEAKCAST_TEST_EXCLUDE: single tests (Suite.Test;…) this tree leaves out (the asan preset's).
set(PEAKCAST_TEST_EXCLUDE "" CACHE STRING "GoogleTest tests (Suite.Test;...) that ctest leaves out")
include(PeakcastTestSuites)
peakcast_add_test_suites(peakcast_tests TIMEOUT 1500 EXCLUDE ${PEAKCAST_TEST_EXCLUDE})
# The repository's Markdown (scripts/check_docs.py): every relative link and anchor resolves,
# README.md ≤ 150 lines, docs/algorithms.md present.
add_test(NAME docs.links COMMAND python3 ${PROJECT_SOURCE_DIR}/scripts/check_docs.py --root ${PROJECT_SOURCE_DIR})
# The layers (scripts/check_layers.py): no #include reaches a folder above its own.
add_test(NAME layers.includes COMMAND python3 ${PROJECT_SOURCE_DIR}/scripts/check_layers.py --root ${PROJECT_SOURCE_DIR})
# tests/gpu/pfm_test.cpp: the GPU bundle's PFM images (gpu/device/pfm.h), where gpu/ is built.
if(TARGET peakcast_pfm)
  target_link_libraries(peakcast_tests PRIVATE peakcast_pfm)
  set_property(SOURCE gpu/pfm_test.cpp APPEND PROPERTY COMPILE_DEFINITIONS PEAKCAST_HAVE_PFM=1)
  set_source_files_properties(gpu/pfm_test.cpp PROPERTIES SKIP_PRECOMPILE_HEADERS ON)
endif()
# The GPU bundle end to end (gpu/device/README.md): prepare.sh --offline into the build tree,
# then run_on_node.sh --skip-timings builds peakcast_gpu_bundle as its own project and renders
# the conformance suite within its tolerances. Opt-in (-DPEAKCAST_TEST_BUNDLE=ON; label
# bundle): it compiles ~40 files again against the vendored headers, 6 min on 2 shared cores
# with a cold compiler cache (17 s warm).
option(PEAKCAST_TEST_BUNDLE "Register the gpu.bundle test (builds the GPU bundle; minutes)" OFF)
if(PEAKCAST_TEST_BUNDLE AND TARGET peakcast_pfm_convert)
  set(_bundle ${CMAKE_BINARY_DIR}/gpu_bundle)
  add_test(NAME gpu.bundle COMMAND bash -c
    "'${PROJECT_SOURCE_DIR}/gpu/device/prepare.sh' --offline --build '${CMAKE_BINARY_DIR}' --vendor '${_bundle}/vendor' && '${PROJECT_SOURCE_DIR}/gpu/device/run_on_node.sh' --skip-timings --vendor '${_bundle}/vendor' --build-dir '${_bundle}/build' --results '${_bundle}/results'")
  set_tests_properties(gpu.bundle PROPERTIES LABELS bundle TIMEOUT 900)
endif()
