# peakcast_add_test_suites(<target> [TIMEOUT s] [EXCLUDE Suite.Test ...])
#
# Registers one ctest test per GoogleTest suite of <target> (`Suite` runs
# `<target> --gtest_filter=Suite.*`), discovered after each build from `--gtest_list_tests`.
#
# Why suites and not tests: every process that links Debian's OpenImageIO 2.4 loads ~260
# shared libraries (OpenCV, FFmpeg, DCMTK, GStreamer…) and spends ~0.6 s in the dynamic loader
# before main(); with one process per test that was more than half of the suite's CPU time
# (869 tests). A suite shares one process; its tests still each report in the output, and
# `ctest -R` selects suites by name. EXCLUDE names single tests left out of this tree (the
# sanitizer tree's EGL tests): they go into the negative part of their suite's filter.
set(_PEAKCAST_SUITES_SCRIPT "${CMAKE_CURRENT_LIST_DIR}/peakcast_list_suites.cmake")

function(peakcast_add_test_suites target)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "TIMEOUT" "EXCLUDE")
  if(NOT arg_TIMEOUT)
    set(arg_TIMEOUT 1500)
  endif()
  set(out "${CMAKE_CURRENT_BINARY_DIR}/${target}_suites.cmake")
  string(REPLACE ";" "," exclude "${arg_EXCLUDE}")
  add_custom_command(TARGET ${target} POST_BUILD
    COMMAND "${CMAKE_COMMAND}" -D "TEST_EXE=$<TARGET_FILE:${target}>" -D "OUT_FILE=${out}"
            -D "TIMEOUT=${arg_TIMEOUT}" -D "EXCLUDE=${exclude}"
            -D "WORKING_DIR=${CMAKE_CURRENT_BINARY_DIR}" -P "${_PEAKCAST_SUITES_SCRIPT}"
    BYPRODUCTS "${out}"
    COMMENT "Listing the test suites of ${target}"
    VERBATIM)
  # ctest reads the list when it runs; before the first build there is nothing to include.
  set(include "${CMAKE_CURRENT_BINARY_DIR}/${target}_suites_include.cmake")
  file(WRITE "${include}"
    "if(EXISTS \"${out}\")\n  include(\"${out}\")\nelse()\n"
    "  add_test(${target}_NOT_BUILT ${target}_NOT_BUILT)\nendif()\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES "${include}")
endfunction()
