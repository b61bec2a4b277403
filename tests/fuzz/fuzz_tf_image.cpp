// Fuzz target: TF images (src/io/image_io.cpp readTfImage through OpenImageIO, then the
// project's validation in makeTextureFromRgba, src/tf/transfer_function.cpp). The input is
// written as "fuzz_tf.png" (OpenImageIO falls back to the other formats it knows when the
// bytes are not PNG), read, and an accepted image is used as a scene's {"type": "image"} TF
// and rendered at 4×4.
//
// Fuzz-only guard (fuzz_common.h): an image whose header declares more than kMaxTexels
// pixels is skipped before readTfImage allocates for it; the guard opens the image only when
// io::checkPngComplete accepts it, as readTfImage does.
#include <algorithm>
#include <cstddef>
#include <cstdint>

#include <OpenImageIO/imageio.h>

#include "fuzz_common.h"
#include "io/image_io.h"
#include "peakcast/transfer_function.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  peakcast::fuzz::scratchDir();
  OIIO::attribute("threads", 1);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace peakcast;
  const std::string path = fuzz::writeScratch("fuzz_tf.png", fuzz::asText(data, size));
  // What readTfImage refuses before OpenImageIO opens a file (io::checkTfImageFile: not PNG
  // or EXR, a truncated PNG, whose read leaks in OIIO, an EXR attribute larger than the file,
  // which OpenEXR allocates) never reaches OpenImageIO in the size guard below either.
  if (!io::checkTfImageFile(path, "fuzz")) {
    if (io::readTfImage(path, "fuzz")) __builtin_trap();  // readTfImage must refuse it too
    return 0;
  }
  {
    auto in = OIIO::ImageInput::open(path);
    if (!in) return 0;
    const OIIO::ImageSpec& spec = in->spec();
    if (double(spec.width) * double(spec.height) * double(std::max(1, spec.depth)) > fuzz::kMaxTexels) return -1;
  }
  Expected<io::TfImage> img = io::readTfImage(path, "fuzz");
  if (!img) return 0;
  Expected<TextureTf> t = makeTextureFromRgba(img->dims, img->res, img->rgba, TfFilter::kLinear, AlphaMeaning::kOpacity,
                                              kDefaultTfMemoryBudget, "fuzz");
  if (!t) return 0;
  io::Json scene = io::Json::parse(R"({"peakcast": 1,
    "volume": {"dims": [8, 8, 8], "fields": [
      {"name": "a", "generator": "marschner-lobb"}, {"name": "b", "generator": "sphere"}]},
    "transfer_function": {"type": "image", "file": "fuzz_tf.png"},
    "camera": {"eye": [20, 15, 12], "size": [4, 4]}})");
  scene["tf_space"] = io::Json::array({{{"channel", "a"}}});
  if (img->dims == 2) scene["tf_space"].push_back({{"channel", "b"}});
  Expected<io::LoadedScene> s = io::loadSceneText(scene.dump(), "fuzz.json", fuzz::scratchDir());
  if (s) fuzz::renderTiny(s.value());
  return 0;
}
