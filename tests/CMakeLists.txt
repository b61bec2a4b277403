# One peakcast_tests binary (STYLE.md "Tests"), registered with ctest test by test.
file(GLOB_RECURSE PEAKCAST_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(peakcast_tests ${PEAKCAST_TEST_SOURCES} test_util.cpp)
target_include_directories(peakcast_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(peakcast_tests PRIVATE peakcast_io peakcast_oracle peakcast_datagen peakcast_eval peakcast_conformance GTest::gtest GTest::gtest_main
  VTK::IOXML VTK::IOLegacy VTK::IOImage VTK::CommonDataModel VTK::CommonCore)
target_compile_definitions(peakcast_tests PRIVATE
  PEAKCAST_BIN="$<TARGET_FILE:peakcast>"
  PEAKCAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(peakcast_tests peakcast)
# tests/gpu: the GLSL path against the CPU reference (compiled to a skip without it).
if(TARGET peakcast_gpu)
  target_link_libraries(peakcast_tests PRIVATE peakcast_gpu)
  set_source_files_properties(gpu/gpu_test.cpp PROPERTIES COMPILE_DEFINITIONS PEAKCAST_HAVE_GPU=1)
endif()
include(GoogleTest)
gtest_discover_tests(peakcast_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
