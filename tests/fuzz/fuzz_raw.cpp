// Fuzz target: raw volumes with a JSON sidecar (src/io/raw_reader.cpp). The input is the
// sidecar text, a NUL byte, then the bytes of the data file "fuzz.raw" (an input without a
// NUL has an empty data file); both are written to the scratch folder, read through
// readVolume(), and an accepted volume is rendered at 4×4.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "fuzz_common.h"
#include "io/volume_io.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  peakcast::fuzz::scratchDir();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace peakcast;
  const std::string text = fuzz::asText(data, size);
  const std::size_t nul = text.find('\0');
  const std::string header = text.substr(0, nul);
  const std::string_view raw = nul == std::string::npos ? std::string_view() : std::string_view(text).substr(nul + 1);
  io::Json doc;
  if (!fuzz::tryParse(header, doc) || !fuzz::sizeGuard(doc)) return -1;
  const std::string path = fuzz::writeScratch("fuzz_vol.json", header);
  fuzz::writeScratch("fuzz.raw", raw);
  Expected<Volume> v = io::readVolume(path, {}, "fuzz");
  if (v && !v->channels.empty()) fuzz::renderVolumeFile("fuzz_vol.json", v->channels[0].name);
  return 0;
}
