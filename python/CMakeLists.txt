# The Python package `peakcast` (docs/python.md): the pybind11 extension _peakcast over the
# libraries, and the pure-Python package python/peakcast/ that wraps it. Optional: without
# pybind11 or the interpreter's headers everything else builds and a message names the
# Debian packages. The built package lies in build/<preset>/python/peakcast/, so
# `PYTHONPATH=build/release/python python3 -c "import peakcast"` imports it from the build tree;
# `pip install .` (pyproject.toml, scikit-build-core) installs the same files.

# The interpreter: Debian's own when none is named (-DPython_EXECUTABLE=..., or the one
# scikit-build-core passes), since python3-numpy and python3-pytest (scripts/install-deps.sh)
# are installed for it; another python3 may come first on PATH.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python interpreter of the peakcast package")
endif()
find_package(Python 3.8 COMPONENTS Interpreter Development.Module QUIET)
if(Python_FOUND)
  find_package(pybind11 2.6 CONFIG QUIET)
endif()
if(NOT Python_FOUND OR NOT pybind11_FOUND)
  message(STATUS "peakcast: Python package off (apt-get install pybind11-dev python3-dev)")
  return()
endif()
message(STATUS "peakcast: Python package on (${Python_EXECUTABLE}, Python ${Python_VERSION}, pybind11 ${pybind11_VERSION})")

# A shared module links the static libraries, so they are compiled position-independent;
# -fno-semantic-interposition keeps their calls direct and inlinable as in an executable
# (the module exports none of their symbols: --exclude-libs below).
set(_peakcast_python_libs peakcast_core peakcast_io peakcast_datagen peakcast_conformance)
set_target_properties(${_peakcast_python_libs} PROPERTIES POSITION_INDEPENDENT_CODE ON)
foreach(lib IN LISTS _peakcast_python_libs)
  target_compile_options(${lib} PRIVATE -fno-semantic-interposition)
endforeach()

# NO_EXTRAS: no LTO (one translation unit; GCC would warn about its serial LTRANS jobs) and no strip.
pybind11_add_module(_peakcast MODULE NO_EXTRAS src/module.cpp)
target_link_libraries(_peakcast PRIVATE peakcast_io peakcast_datagen peakcast_conformance)
target_link_options(_peakcast PRIVATE -Wl,--exclude-libs,ALL)
# The suite conformance_check() judges against by default (as `peakcast conformance check`).
target_compile_definitions(_peakcast PRIVATE PEAKCAST_CONFORMANCE_DIR="${PROJECT_SOURCE_DIR}/eval/conformance")
set(_peakcast_package_dir ${CMAKE_CURRENT_BINARY_DIR}/peakcast)
set_target_properties(_peakcast PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${_peakcast_package_dir})

# The pure-Python files beside the extension, copied whenever they change.
set(_peakcast_py_files __init__.py)
set(_peakcast_py_outputs "")
foreach(f IN LISTS _peakcast_py_files)
  add_custom_command(OUTPUT ${_peakcast_package_dir}/${f}
    COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/peakcast/${f} ${_peakcast_package_dir}/${f}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/peakcast/${f}
    COMMENT "Copying python/peakcast/${f}")
  list(APPEND _peakcast_py_outputs ${_peakcast_package_dir}/${f})
endforeach()
add_custom_target(peakcast_python_files ALL DEPENDS ${_peakcast_py_outputs})
add_dependencies(_peakcast peakcast_python_files)

# pip install . (scikit-build-core sets SKBUILD): the extension beside the package's .py
# files, which pyproject.toml's wheel.packages puts into the wheel.
if(DEFINED SKBUILD)
  install(TARGETS _peakcast LIBRARY DESTINATION peakcast)
endif()

# tests/python under pytest, with the package from this build tree and the CLI beside it
# (parity checks). Needs numpy and pytest for this interpreter.
if(PEAKCAST_BUILD_TESTS)
  execute_process(COMMAND ${Python_EXECUTABLE} -c "import numpy, pytest" RESULT_VARIABLE _peakcast_py_test_deps
                  OUTPUT_QUIET ERROR_QUIET)
  if(_peakcast_py_test_deps EQUAL 0)
    add_test(NAME python.pytest
      COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/tests/python
      WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
    set_tests_properties(python.pytest PROPERTIES TIMEOUT 600
      ENVIRONMENT "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR};PEAKCAST_BIN=$<TARGET_FILE:peakcast>;PYTHONDONTWRITEBYTECODE=1")
  else()
    message(STATUS "peakcast: Python tests off (apt-get install python3-numpy python3-pytest)")
  endif()
endif()
