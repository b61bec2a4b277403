# peakcast_peers: peakcast postclass beside VTK 9's FixedPoint and GPU ray-cast mappers
# (eval/peers/README.md). Optional: without VTK's rendering modules (Debian libvtk9-dev ships
# them) the project configures and builds without it.
find_package(VTK QUIET COMPONENTS RenderingVolumeOpenGL2 RenderingOpenGL2 RenderingVolume RenderingCore
  InteractionStyle CommonDataModel CommonCore)
if(NOT VTK_FOUND)
  message(STATUS "peakcast: VTK rendering modules not found; eval/peers (peakcast_peers) is not built "
                 "(apt-get install libvtk9-dev)")
  return()
endif()
# VTK's targets were imported at the top level (cmake/PeakcastDeps.cmake); the packages the
# rendering modules link (X11, GLEW, MPI) are found here, in this directory's scope, so make
# their imported targets global for those top-level VTK targets to see them.
foreach(tgt X11::X11 GLEW::GLEW MPI::MPI_C)
  if(TARGET ${tgt})
    set_target_properties(${tgt} PROPERTIES IMPORTED_GLOBAL TRUE)
  endif()
endforeach()

add_executable(peakcast_peers peers_main.cpp peer_cases.cpp vtk_peer.cpp vtk_model.cpp)
target_include_directories(peakcast_peers PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(peakcast_peers PRIVATE peakcast_io peakcast_datagen CLI11::CLI11
  VTK::RenderingVolumeOpenGL2 VTK::RenderingOpenGL2 VTK::RenderingVolume VTK::RenderingCore
  VTK::InteractionStyle VTK::CommonDataModel VTK::CommonCore)
set_property(SOURCE peers_main.cpp APPEND PROPERTY COMPILE_DEFINITIONS PEAKCAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The object factories of the OpenGL render window, the OpenGL GPU mapper and the ray-cast
# image display helper are registered only through VTK's module auto-initialisation.
vtk_module_autoinit(TARGETS peakcast_peers
  MODULES VTK::RenderingOpenGL2 VTK::RenderingVolumeOpenGL2 VTK::InteractionStyle)

# The quick preset under Xvfb, held to the stated tolerance (--check; README.md "Tolerance").
# Skipped (exit 77) only where xvfb-run is absent; CI installs xvfb (scripts/install-deps.sh).
if(PEAKCAST_BUILD_TESTS)
  enable_testing()  # this directory is added before the top level enables testing
  add_test(NAME peers.quick_within_tolerance
    COMMAND sh -c "command -v xvfb-run >/dev/null 2>&1 || { echo 'xvfb-run not found (apt-get install xvfb xauth): skipped'; exit 77; }; exec xvfb-run -a -s '-screen 0 1024x1024x24' \"$0\" --preset quick --repeats 1 --check -o \"$1\""
      $<TARGET_FILE:peakcast_peers> ${CMAKE_CURRENT_BINARY_DIR}/peers_quick)
  set_tests_properties(peers.quick_within_tolerance PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120)
endif()
