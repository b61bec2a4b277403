# libFuzzer targets, one per reader of untrusted input (tests/fuzz/README.md). Configured only
# with PEAKCAST_BUILD_FUZZ=ON and clang (the `fuzz` preset); the libraries are then compiled
# with -fsanitize=fuzzer-no-link,address,undefined (top-level CMakeLists.txt) and each target
# links libFuzzer's main with -fsanitize=fuzzer.
add_library(peakcast_fuzz_common STATIC fuzz_common.cpp)
target_include_directories(peakcast_fuzz_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(peakcast_fuzz_common PUBLIC peakcast_io)

set(PEAKCAST_FUZZ_TARGETS scene tf paraview raw nrrd tf_image sweep)
foreach(t IN LISTS PEAKCAST_FUZZ_TARGETS)
  add_executable(fuzz_${t} fuzz_${t}.cpp)
  target_link_libraries(fuzz_${t} PRIVATE peakcast_fuzz_common)
  target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
  list(APPEND _fuzz_exes fuzz_${t})
endforeach()
# The scene loader's registered generators (data_gen/) where a target can name them.
target_link_libraries(fuzz_scene PRIVATE peakcast_datagen)
target_link_libraries(fuzz_sweep PRIVATE peakcast_eval peakcast_datagen)
target_link_libraries(fuzz_tf_image PRIVATE OpenImageIO::OpenImageIO)

# `cmake --build --preset fuzz` builds this target only.
add_custom_target(fuzz_all DEPENDS ${_fuzz_exes})
