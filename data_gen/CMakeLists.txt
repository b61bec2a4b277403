# peakcast_datagen: the synthetic scenario generators (`peakcast gen`), registered with the
# scene loader at start-up (data_gen/README.md). Depends on peakcast_io; VTK only for .vti output.
add_library(peakcast_datagen STATIC
  generator.cpp
  marschner_lobb.cpp
  vortex_jet.cpp
  ftle_pair.cpp
  cosmo_pair.cpp
  ct_phantom.cpp
  combustion4.cpp
  volume_writer.cpp
)
target_include_directories(peakcast_datagen PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(peakcast_datagen PUBLIC peakcast_io
  PRIVATE VTK::IOXML VTK::CommonDataModel VTK::CommonCore)
