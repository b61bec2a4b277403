# The GLSL bundle for a bare GPU node (gpu/device/README.md): peakcast_gpu_bundle, the GLSL
# path with scene files, raw + JSON volumes, the data_gen generators and PFM images, built from
# peakcast's own sources with nothing but a C++20 compiler, CMake and header-only packages —
# no VTK, OpenImageIO, OpenEXR, Embree, TBB, Highway, zlib or CLI11. A project of its own, so
# it calls find_package for none of them:
#
#   cmake -S gpu/device -B build/bundle -G Ninja [-DPEAKCAST_BUNDLE_VENDOR=DIR]
#   cmake --build build/bundle
#
# Headers (glm, nlohmann-json, EGL/KHR, GL/glcorearb.h) come from PEAKCAST_BUNDLE_VENDOR's
# usr/include (what prepare.sh unpacks from the Debian packages; default gpu/device/vendor)
# when it exists, else from the system. TBB's parallel_for / parallel_reduce, which core
# sources call, come from tbb_lite/ (std::thread). libEGL and libOSMesa are opened at run time
# (gpu/host/gl_context.cpp), so the link line is libc, libstdc++, libm, libdl and pthreads.
cmake_minimum_required(VERSION 3.16)
project(peakcast_gpu_bundle VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

get_filename_component(PEAKCAST_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../.. ABSOLUTE)
set(PEAKCAST_BUNDLE_VENDOR ${CMAKE_CURRENT_SOURCE_DIR}/vendor CACHE PATH
    "Folder holding usr/include from the header-only Debian packages (prepare.sh); system headers when missing")

# The same compiler cache as the main build (CMakeLists.txt), when there is one.
option(PEAKCAST_CCACHE "Compile through ccache when it is installed" ON)
if(PEAKCAST_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  find_program(PEAKCAST_CCACHE_PROGRAM ccache)
  if(PEAKCAST_CCACHE_PROGRAM)
    set(CMAKE_CXX_COMPILER_LAUNCHER env CCACHE_BASEDIR=${PEAKCAST_ROOT} CCACHE_NOHASHDIR=1
        CCACHE_SLOPPINESS=time_macros,include_file_mtime,include_file_ctime ${PEAKCAST_CCACHE_PROGRAM})
  endif()
endif()

# Each header the bundle needs, from the vendor folder first; a missing one stops configuration
# with the package that provides it.
set(_vendor_include ${PEAKCAST_BUNDLE_VENDOR}/usr/include)
set(PEAKCAST_BUNDLE_INCLUDES "")
foreach(pair "glm/vec3.hpp|libglm-dev" "nlohmann/json.hpp|nlohmann-json3-dev" "EGL/egl.h|libegl-dev"
             "KHR/khrplatform.h|libgl-dev" "GL/glcorearb.h|libgl-dev")
  string(REPLACE "|" ";" pair "${pair}")
  list(GET pair 0 header)
  list(GET pair 1 package)
  if(EXISTS ${_vendor_include}/${header})
    list(APPEND PEAKCAST_BUNDLE_INCLUDES ${_vendor_include})
    continue()
  endif()
  string(MAKE_C_IDENTIFIER "PEAKCAST_BUNDLE_DIR_${header}" var)
  find_path(${var} ${header})
  if(NOT ${var})
    message(FATAL_ERROR "peakcast bundle: ${header} not found in ${_vendor_include} or the system. Run "
                        "gpu/device/prepare.sh (it unpacks ${package}), or apt-get install ${package}")
  endif()
  list(APPEND PEAKCAST_BUNDLE_INCLUDES ${${var}})
endforeach()
list(REMOVE_DUPLICATES PEAKCAST_BUNDLE_INCLUDES)
message(STATUS "peakcast bundle: headers from ${PEAKCAST_BUNDLE_INCLUDES}")

# docs/algorithms.md §1.5, as the main build.
add_compile_options(-ffp-contract=off -fno-fast-math -Wall -Wextra -Wno-unused-parameter)

set(THREADS_PREFER_PTHREAD_FLAG ON)
find_package(Threads REQUIRED)

# peakcast_core less the CPU renderer (render/renderer.cpp, skipping, work estimates) and the
# Highway packet lane (volume/sampler_packet.cpp, tf/classify_packet.cpp); the GLSL host uses
# the modes' tables, the scene checks, cameras, films and metrics.
set(_src ${PEAKCAST_ROOT}/src)
add_library(peakcast_bundle_core STATIC
  ${_src}/core/modes.cpp
  ${_src}/core/interrupt.cpp
  ${_src}/core/memory_budget.cpp
  ${_src}/core/json_reader.cpp
  ${_src}/volume/volume.cpp
  ${_src}/volume/gradient_magnitude.cpp
  ${_src}/tf/transfer_function.cpp
  ${_src}/tf/peak_table.cpp
  ${_src}/tf/preint_table.cpp
  ${_src}/tf/vtk_colormap.cpp
  ${_src}/tf/tf_bound.cpp
  ${_src}/scene/camera.cpp
  ${_src}/scene/options.cpp
  ${_src}/scene/isosurface_target.cpp
  ${_src}/render/film.cpp
  ${_src}/render/metrics.cpp
  ${_src}/render/probe_pixel.cpp
  # The scene loader and the raw + JSON reader (src/io), and the generators scenes name.
  ${_src}/io/scene_io.cpp
  ${_src}/io/scene_volume.cpp
  ${_src}/io/scene_tf.cpp
  ${_src}/io/scene_render.cpp
  ${_src}/io/paraview_preset.cpp
  ${_src}/io/raw_reader.cpp
  ${_src}/io/atomic_file.cpp
  ${PEAKCAST_ROOT}/data_gen/generator.cpp
  ${PEAKCAST_ROOT}/data_gen/marschner_lobb.cpp
  ${PEAKCAST_ROOT}/data_gen/vortex_jet.cpp
  ${PEAKCAST_ROOT}/data_gen/ftle_pair.cpp
  ${PEAKCAST_ROOT}/data_gen/cosmo_pair.cpp
  ${PEAKCAST_ROOT}/data_gen/ct_phantom.cpp
  ${PEAKCAST_ROOT}/data_gen/combustion4.cpp
  # What the bundle leaves out, as bad input naming the full build (VTK volumes, TF images).
  unavailable.cpp)
target_include_directories(peakcast_bundle_core PUBLIC
  ${CMAKE_CURRENT_SOURCE_DIR}/tbb_lite ${PEAKCAST_ROOT}/include ${_src} ${PEAKCAST_ROOT})
target_include_directories(peakcast_bundle_core SYSTEM PUBLIC ${PEAKCAST_BUNDLE_INCLUDES})
target_compile_definitions(peakcast_bundle_core PUBLIC PEAKCAST_VERSION="${PROJECT_VERSION}")
target_link_libraries(peakcast_bundle_core PUBLIC Threads::Threads)

# The GLSL path, as gpu/CMakeLists.txt builds it.
set(_gpu ${PEAKCAST_ROOT}/gpu)
set(_shaders
  ${_src}/glsl_shared/pc_shared.h
  ${_gpu}/shaders/raycast.comp.glsl
  ${_gpu}/shaders/sampling.glsl
  ${_gpu}/shaders/tf.glsl
  ${_gpu}/shaders/shading.glsl)
file(GLOB _mode_shaders CONFIGURE_DEPENDS ${_gpu}/shaders/modes/*.glsl)
list(APPEND _shaders ${_mode_shaders})
set(_embedded ${CMAKE_CURRENT_BINARY_DIR}/shaders_embedded.cpp)
string(REPLACE ";" "|" _files "${_shaders}")
add_custom_command(OUTPUT ${_embedded}
  COMMAND ${CMAKE_COMMAND} -DOUT=${_embedded} -DFILES=${_files} -P ${_gpu}/cmake/embed_shaders.cmake
  VERBATIM
  DEPENDS ${_shaders} ${_gpu}/cmake/embed_shaders.cmake
  COMMENT "Embedding the GLSL shaders")

add_executable(peakcast_gpu_bundle
  bundle_main.cpp
  pfm.cpp
  ${_gpu}/host/gl_context.cpp
  ${_gpu}/host/shader_program.cpp
  ${_gpu}/host/tf_codegen.cpp
  ${_gpu}/host/gpu_renderer.cpp
  ${_embedded})
target_link_libraries(peakcast_gpu_bundle PRIVATE peakcast_bundle_core ${CMAKE_DL_LIBS})
