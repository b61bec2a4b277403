// Fuzz target: transfer-function JSON (the "transfer_function" object of a scene, every TF
// type) over a fixed 8³ volume of three channels. The first input byte picks how many
// tf_space axes (1 to 3) the TF must cover; the rest is the TF object.
#include <cstddef>
#include <cstdint>

#include "fuzz_common.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  peakcast::fuzz::scratchDir();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace peakcast;
  if (size < 1) return -1;
  const int M = 1 + data[0] % 3;
  io::Json tf;
  if (!fuzz::tryParse(fuzz::asText(data + 1, size - 1), tf)) return -1;
  io::Json doc = io::Json::parse(R"({"peakcast": 1,
    "volume": {"dims": [8, 8, 8], "sampled": true, "fields": [
      {"name": "a", "generator": "marschner-lobb"}, {"name": "b", "generator": "sphere"},
      {"name": "c", "generator": "ramp"}]},
    "camera": {"eye": [20, 15, 12], "size": [4, 4]}})");
  for (int m = 0; m < M; ++m) doc["tf_space"].push_back({{"channel", std::string(1, char('a' + m))}});
  doc["transfer_function"] = tf;
  if (!fuzz::sizeGuard(doc)) return -1;
  Expected<io::LoadedScene> s = io::loadSceneText(doc.dump(), "fuzz.json", fuzz::scratchDir());
  if (s) fuzz::renderTiny(s.value());
  return 0;
}
