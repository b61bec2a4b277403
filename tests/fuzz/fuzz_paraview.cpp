// Fuzz target: ParaView colour-map preset JSON (src/io/paraview_preset.cpp), then the same
// file as a scene's {"type": "paraview"} TF (rescaling, the VTK colour-map texture) and a
// 4×4 render.
#include <cstddef>
#include <cstdint>
#include <optional>

#include "fuzz_common.h"
#include "io/paraview_preset.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  peakcast::fuzz::scratchDir();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace peakcast;
  const std::string path = fuzz::writeScratch("fuzz_preset.json", fuzz::asText(data, size));
  std::optional<std::string> name;
  try {
    (void)io::readParaViewPreset(path, std::nullopt, "fuzz");
  } catch (const InputError&) {
    // Several presets: pick the first by name (the other path of the reader).
    io::Json doc;
    if (!fuzz::tryParse(fuzz::asText(data, size), doc) || !doc.is_array() || doc.empty() ||
        !doc[0].is_object() || !doc[0].contains("Name") || !doc[0]["Name"].is_string())
      return 0;
    name = doc[0]["Name"].get<std::string>();
    try {
      (void)io::readParaViewPreset(path, name, "fuzz");
    } catch (const InputError&) {
      return 0;
    }
  }
  io::Json scene = io::Json::parse(R"({"peakcast": 1,
    "volume": {"generator": "marschner-lobb", "dims": [8, 8, 8]},
    "tf_space": [{"channel": "value", "range": [0, 1]}],
    "transfer_function": {"type": "paraview", "file": "fuzz_preset.json", "resolution": 64,
                          "opacity": [[0, 0], [1, 1]]},
    "camera": {"eye": [20, 15, 12], "size": [4, 4]}})");
  if (name) scene["transfer_function"]["name"] = *name;
  for (const bool sceneOpacity : {false, true}) {
    if (!sceneOpacity) scene["transfer_function"].erase("opacity");
    else scene["transfer_function"]["opacity"] = io::Json::parse("[[0, 0], [1, 1]]");
    Expected<io::LoadedScene> s = io::loadSceneText(scene.dump(), "fuzz.json", fuzz::scratchDir());
    if (s) fuzz::renderTiny(s.value());
  }
  return 0;
}
