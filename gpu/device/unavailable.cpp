// peakcast GPU bundle (gpu/device/README.md) — the readers the bundle leaves out: VTK-backed
// volumes (src/io/vtk_reader.cpp, VTK) and TF images (src/io/image_io.cpp, OpenImageIO). The
// scene loader calls them by name; here each is bad input (exit 2) that says what to do
// instead, so a scene that needs them fails with a message rather than a link error.
#include "io/image_io.h"
#include "io/volume_io.h"

namespace peakcast::io {

Expected<Volume> readVtkVolume(const std::string& path, const std::vector<std::string>&, const std::string& where) {
  return Status::badInput(where + ": " + path +
                          ": the GPU bundle reads raw + JSON volumes only (no VTK); convert it with the full build: "
                          "peakcast convert " + path + " -o VOLUME.json");
}

Expected<TfImage> readTfImage(const std::string& path, const std::string& where) {
  return Status::badInput(where + ": " + path +
                          ": the GPU bundle has no image reader for TF images (no OpenImageIO); give the TF as "
                          "\"texture\" or export the scene with the full build");
}

}  // namespace peakcast::io
