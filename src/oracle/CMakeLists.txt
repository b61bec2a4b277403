# peakcast_oracle: the isosurface-mesh oracle (VTK contouring, Embree tracing). The only
# library that links Embree; peakcast_core links neither (DESIGN.md "Modules and folders").
add_library(peakcast_oracle STATIC
  isosurface_mesh.cpp
  mesh_tracer.cpp
  isosurface_oracle.cpp
  feature_oracle.cpp  # docs/algorithms.md §13.1: the feature truth (no VTK, no Embree)
)
target_link_libraries(peakcast_oracle PUBLIC peakcast_core peakcast_io
  PRIVATE embree VTK::FiltersCore VTK::CommonDataModel VTK::CommonCore)
