// Fuzz target: NRRD files (src/io/vtk_reader.cpp: peakcast's own header checks — the
// vtkNrrdReader hang guard, nrrdHeaderProblem's refusal of what VTK would crash on or misread,
// and the axis/kind parsing that undoes VTK's component guess — around vtkNrrdReader). The input is written as "fuzz.nrrd" and read through readVolume();
// an accepted volume is rendered at 4×4.
//
// Fuzz-only guard (fuzz_common.h): a header whose "sizes" ask for more than kMaxVoxels, or
// whose "data file" names a path with "/", is skipped.
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

#include "fuzz_common.h"
#include "io/volume_io.h"

namespace {

bool nrrdGuard(const std::string& text) {
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) break;  // end of the header
    const auto colon = line.find(':');
    if (colon == std::string::npos) continue;
    std::string field = line.substr(0, colon);
    for (char& c : field) c = char(std::tolower(static_cast<unsigned char>(c)));
    const std::string value = line.substr(colon + 1);
    if (field.find("data") != std::string::npos && field.find("file") != std::string::npos &&
        value.find('/') != std::string::npos)
      return false;
    if (field == "sizes") {
      std::istringstream words(value);
      double p = 1.0, x;
      std::string w;
      while (words >> w) {
        try {
          x = std::stod(w);
        } catch (...) {
          continue;
        }
        if (x > 1.0) p *= x;
      }
      if (p > peakcast::fuzz::kMaxVoxels * 4) return false;  // vector components allowed
    }
  }
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  peakcast::fuzz::scratchDir();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace peakcast;
  const std::string text = fuzz::asText(data, size);
  if (!nrrdGuard(text)) return -1;
  const std::string path = fuzz::writeScratch("fuzz.nrrd", text);
  Expected<Volume> v = io::readVolume(path, {}, "fuzz");
  if (v && !v->channels.empty()) fuzz::renderVolumeFile("fuzz.nrrd", v->channels[0].name);
  return 0;
}
