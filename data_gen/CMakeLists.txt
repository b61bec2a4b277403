# peakcast_datagen: the synthetic scenario generators (data_gen/README.md): `peakcast gen` and
# the scene loader (src/io/scene_io.cpp) find them in one table (data_gen/generator.h). Below
# io: it depends on peakcast_core only; peakcast_io links it.
add_library(peakcast_datagen STATIC
  generator.cpp
  marschner_lobb.cpp
  vortex_jet.cpp
  ftle_pair.cpp
  cosmo_pair.cpp
  ct_phantom.cpp
  combustion4.cpp
)
target_include_directories(peakcast_datagen PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(peakcast_datagen PUBLIC peakcast_core)
