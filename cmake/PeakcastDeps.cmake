# Finds every dependency from its Debian 12 package; a missing one stops configuration with
# the name of the package that provides it.
macro(peakcast_require pkg debian)
  find_package(${pkg} ${ARGN} QUIET)
  if(NOT ${pkg}_FOUND)
    message(FATAL_ERROR "peakcast: ${pkg} not found. Install the Debian package: "
                        "apt-get install ${debian}")
  endif()
endmacro()

peakcast_require(glm libglm-dev)
peakcast_require(TBB libtbb-dev)
# The packet lane (src/volume/sampler_packet.cpp): SIMD with runtime ISA dispatch.
peakcast_require(hwy libhwy-dev)
peakcast_require(nlohmann_json nlohmann-json3-dev)
peakcast_require(CLI11 libcli11-dev)
peakcast_require(OpenImageIO libopenimageio-dev)
peakcast_require(OpenEXR libopenexr-dev)
peakcast_require(embree libembree-dev 3)
# A gzip NRRD's payload length, checked before VTK reads it (src/io/vtk_reader.cpp).
peakcast_require(ZLIB zlib1g-dev)
peakcast_require(VTK libvtk9-dev COMPONENTS IOXML IOLegacy IOImage FiltersCore CommonDataModel CommonCore)
if(PEAKCAST_BUILD_TESTS)
  peakcast_require(GTest libgtest-dev)
endif()
if(PEAKCAST_BUILD_BENCH)
  peakcast_require(benchmark libbenchmark-dev)
endif()

# MPI (#22: sharded sweeps, distributed rendering) is optional: Debian's OpenMPI
# (openmpi-bin, libopenmpi-dev). Without it everything builds, `sweep --shard` still works
# (shards are processes you start), and `render --distributed` exits 2 naming the packages.
option(PEAKCAST_BUILD_MPI "Use MPI when it is found (src/dist)" ON)
set(PEAKCAST_MPI OFF)
if(PEAKCAST_BUILD_MPI)
  find_package(MPI COMPONENTS CXX QUIET)
  if(MPI_CXX_FOUND)
    set(PEAKCAST_MPI ON)
    message(STATUS "peakcast: MPI on (${MPI_CXX_LIBRARY_VERSION_STRING})")
  else()
    message(STATUS "peakcast: MPI off (apt-get install openmpi-bin libopenmpi-dev)")
  endif()
endif()

# The GLSL path (gpu/) is optional: it needs the GL and EGL headers to build and opens
# libOSMesa / libEGL at run time. Built when the headers and at least one library are found.
find_library(PEAKCAST_OSMESA_LIB OSMesa)
find_library(PEAKCAST_EGL_LIB EGL)
find_path(PEAKCAST_GLCOREARB_DIR GL/glcorearb.h)
find_path(PEAKCAST_EGL_INCLUDE_DIR EGL/egl.h)
set(PEAKCAST_GPU OFF)
option(PEAKCAST_BUILD_GPU "Build the GLSL path when its headers and libraries are found" ON)
if(NOT PEAKCAST_BUILD_GPU)
  message(STATUS "peakcast: GLSL path off (PEAKCAST_BUILD_GPU=OFF)")
elseif(PEAKCAST_GLCOREARB_DIR AND PEAKCAST_EGL_INCLUDE_DIR AND (PEAKCAST_OSMESA_LIB OR PEAKCAST_EGL_LIB))
  set(PEAKCAST_GPU ON)
  message(STATUS "peakcast: GLSL path on (OSMesa: ${PEAKCAST_OSMESA_LIB}; EGL: ${PEAKCAST_EGL_LIB})")
else()
  message(STATUS "peakcast: GLSL path off (apt-get install libosmesa6-dev libegl-dev libgl-dev)")
endif()

# Debian's OpenImageIO config lists /usr/include/opencv4 among its include directories
# although peakcast needs none of OpenCV; drop include directories that do not exist rather
# than install OpenCV's headers.
foreach(tgt OpenImageIO::OpenImageIO OpenImageIO::OpenImageIO_Util)
  if(TARGET ${tgt})
    get_target_property(_dirs ${tgt} INTERFACE_INCLUDE_DIRECTORIES)
    if(_dirs)
      set(_kept "")
      foreach(d IN LISTS _dirs)
        if(EXISTS "${d}" OR d MATCHES "^\\$<")
          list(APPEND _kept "${d}")
        endif()
      endforeach()
      set_target_properties(${tgt} PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_kept}")
    endif()
  endif()
endforeach()
