// Fuzz target: scene JSON (src/io/scene_io.cpp) — parsing, validation, the volume and TF it
// names (generators, raw sidecars, TF images and ParaView presets of the scratch folder),
// then a 4×4 render of an accepted scene.
#include <cstddef>
#include <cstdint>

#include "data_gen/generator.h"
#include "fuzz_common.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  peakcast::fuzz::scratchDir();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace peakcast;
  const std::string text = fuzz::asText(data, size);
  io::Json doc;
  if (!fuzz::tryParse(text, doc) || !fuzz::sizeGuard(doc)) return -1;
  Expected<io::LoadedScene> s = io::loadSceneText(text, "fuzz.json", fuzz::scratchDir());
  if (s) fuzz::renderTiny(s.value());
  return 0;
}
