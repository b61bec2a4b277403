# peakcast_gpu: the GLSL ray caster (compute shaders) and its host. Needs only headers at
# build time (GL/glcorearb.h, EGL/egl.h); libOSMesa and libEGL are opened at run time, so
# the binary runs, and explains, on machines without them. Built when the headers and at
# least one of the libraries are found (cmake/PeakcastDeps.cmake sets PEAKCAST_GPU).
set(PEAKCAST_GPU_SHADERS
  ${PROJECT_SOURCE_DIR}/src/glsl_shared/pc_shared.h
  ${CMAKE_CURRENT_SOURCE_DIR}/shaders/raycast.comp.glsl
  ${CMAKE_CURRENT_SOURCE_DIR}/shaders/sampling.glsl
  ${CMAKE_CURRENT_SOURCE_DIR}/shaders/tf.glsl
  ${CMAKE_CURRENT_SOURCE_DIR}/shaders/shading.glsl)
# One file per mode (src/integrators/<mode>.h: ModeT::kGlsl) and what they share; embedded by
# file name, so names are unique across the folders.
file(GLOB PEAKCAST_GPU_MODE_SHADERS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/shaders/modes/*.glsl)
list(APPEND PEAKCAST_GPU_SHADERS ${PEAKCAST_GPU_MODE_SHADERS})
set(_embedded ${CMAKE_CURRENT_BINARY_DIR}/shaders_embedded.cpp)
string(REPLACE ";" "|" _files "${PEAKCAST_GPU_SHADERS}")
add_custom_command(OUTPUT ${_embedded}
  COMMAND ${CMAKE_COMMAND} -DOUT=${_embedded} -DFILES=${_files}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_shaders.cmake
  VERBATIM
  DEPENDS ${PEAKCAST_GPU_SHADERS} ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_shaders.cmake
  COMMENT "Embedding the GLSL shaders")

add_library(peakcast_gpu STATIC
  host/gl_context.cpp
  host/shader_program.cpp
  host/tf_codegen.cpp
  host/gpu_renderer.cpp
  ${_embedded})
target_include_directories(peakcast_gpu PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(peakcast_gpu PUBLIC peakcast_core PRIVATE ${CMAKE_DL_LIBS})
# PEAKCAST_HAVE_GPU is set on the one source that calls the GLSL path, src/cli/backend.cpp (the
# commands choose their backend through it), so turning the path on or off rebuilds one file.
target_link_libraries(peakcast PRIVATE peakcast_gpu)
set_property(SOURCE ${PROJECT_SOURCE_DIR}/src/cli/backend.cpp
  DIRECTORY ${PROJECT_SOURCE_DIR}/src APPEND PROPERTY COMPILE_DEFINITIONS PEAKCAST_HAVE_GPU=1)

# gpu/device/: the conformance references as PFM for the GPU bundle, and its PFMs back to EXR
# (gpu/device/README.md; the bundle itself is a project of its own there).
add_library(peakcast_pfm STATIC device/pfm.cpp)
target_include_directories(peakcast_pfm PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(peakcast_pfm PUBLIC peakcast_core)
add_executable(peakcast_pfm_convert device/pfm_convert.cpp)
target_link_libraries(peakcast_pfm_convert PRIVATE peakcast_pfm peakcast_io)
