# peakcast_core: the renderer. Links neither VTK nor Embree (DESIGN.md): those stay in io and
# oracle.
add_library(peakcast_core STATIC
  core/modes.cpp
  core/interrupt.cpp
  core/memory_budget.cpp
  core/json_reader.cpp
  volume/volume.cpp
  volume/gradient_magnitude.cpp
  volume/macrocells.cpp
  volume/sampler_packet.cpp
  tf/classify_packet.cpp
  tf/transfer_function.cpp
  tf/peak_table.cpp
  tf/preint_table.cpp
  tf/vtk_colormap.cpp
  tf/tf_bound.cpp
  scene/camera.cpp
  scene/options.cpp
  scene/isosurface_target.cpp
  render/film.cpp
  render/metrics.cpp
  render/skipping.cpp
  render/work_estimate.cpp
  render/renderer.cpp
  render/probe_pixel.cpp
)
target_include_directories(peakcast_core PUBLIC ${PROJECT_SOURCE_DIR}/include ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(peakcast_core PUBLIC glm::glm TBB::tbb nlohmann_json::nlohmann_json PRIVATE hwy::hwy)
target_compile_definitions(peakcast_core PUBLIC PEAKCAST_VERSION="${PROJECT_VERSION}")

# peakcast_io: scene/volume/image files (nlohmann-json, OIIO, OpenEXR, VTK).
add_library(peakcast_io STATIC
  io/scene_io.cpp
  io/scene_volume.cpp
  io/scene_tf.cpp
  io/scene_render.cpp
  io/paraview_preset.cpp
  io/raw_reader.cpp
  io/vtk_reader.cpp
  io/axis_alignment.cpp
  io/image_io.cpp
  io/atomic_file.cpp
  io/histogram.cpp
  io/image_metrics.cpp
  io/probe_json.cpp
  io/render_overrides.cpp
  io/render_stats_json.cpp
  io/volume_writer.cpp
  # peakcast convert (data_gen/real/): NIfTI and .vtu through VTK, classic NetCDF our own.
  io/convert.cpp
  io/netcdf_convert.cpp
  io/netcdf_reader.cpp
  io/nifti_convert.cpp
  io/sha256.cpp
  io/vtk_capture.cpp
  io/vtu_resample.cpp
)
target_link_libraries(peakcast_io PUBLIC peakcast_core peakcast_datagen nlohmann_json::nlohmann_json
  OpenImageIO::OpenImageIO OpenEXR::OpenEXR
  PRIVATE VTK::IOXML VTK::IOLegacy VTK::IOImage VTK::FiltersCore VTK::CommonDataModel VTK::CommonCore ZLIB::ZLIB)

# peakcast_dist (src/dist, #22): the MPI communicator, rank 0 of 1 without MPI.
add_library(peakcast_dist STATIC dist/comm.cpp dist/distributed.cpp)
target_link_libraries(peakcast_dist PUBLIC peakcast_core)
if(PEAKCAST_MPI)
  target_compile_definitions(peakcast_dist PRIVATE PEAKCAST_HAVE_MPI=1)
  target_link_libraries(peakcast_dist PRIVATE MPI::MPI_CXX)
endif()

# peakcast_oracle (src/oracle): VTK + Embree.
add_subdirectory(oracle)

add_executable(peakcast cli/main.cpp cli/backend.cpp cli/commands.cpp cli/histogram_command.cpp cli/probe_command.cpp
  cli/convert_command.cpp)
target_link_libraries(peakcast PRIVATE peakcast_io peakcast_dist CLI11::CLI11)
# The isosurface-mesh oracle in `peakcast render` (mode isosurface-mesh, --compare-oracle).
target_sources(peakcast PRIVATE cli/oracle_report.cpp)
target_link_libraries(peakcast PRIVATE peakcast_oracle)
# `peakcast gen` and the data_gen generators that scenes name (data_gen/).
target_sources(peakcast PRIVATE cli/gen_command.cpp)
target_link_libraries(peakcast PRIVATE peakcast_datagen)
# `peakcast sweep` (eval/sweep).
target_sources(peakcast PRIVATE cli/sweep_command.cpp)
# `peakcast figure` (eval/sweep/figure.h).
target_sources(peakcast PRIVATE cli/figure_command.cpp)
# `peakcast demo` (the reference, postclass and peak-chord side by side; eval/sweep/mosaic.h).
target_sources(peakcast PRIVATE cli/demo_command.cpp)
# `peakcast tune` (eval/sweep/tune.h).
target_sources(peakcast PRIVATE cli/tune_command.cpp)
target_link_libraries(peakcast PRIVATE peakcast_eval)
# `peakcast compare` (image-quality metrics, heat map).
target_sources(peakcast PRIVATE cli/compare_command.cpp)
target_sources(peakcast PRIVATE cli/conformance_command.cpp)
target_link_libraries(peakcast PRIVATE peakcast_conformance)
# The one file that needs the path (a compiler cache reuses the others across clones).
set_property(SOURCE cli/conformance_command.cpp APPEND PROPERTY COMPILE_DEFINITIONS
  PEAKCAST_CONFORMANCE_DIR="${PROJECT_SOURCE_DIR}/eval/conformance")
