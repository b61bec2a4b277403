#include "eval/sweep/mosaic.h"

#include <algorithm>
#include <cstddef>

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include "io/atomic_file.h"

namespace peakcast::eval {

namespace {

constexpr int kFontSize = 13;
constexpr int kPad = 4;
constexpr const char* kFont = "DejaVuSans";

}  // namespace

Status writeMosaic(const std::vector<MosaicTile>& tiles, int columns, const std::string& path) {
  namespace IBA = OIIO::ImageBufAlgo;
  if (tiles.empty()) return Status::badInput(path + ": a mosaic needs at least one image");
  std::vector<OIIO::ImageBuf> images;
  for (const MosaicTile& t : tiles) {
    OIIO::ImageBuf b(t.image);
    if (!b.read(0, 0, true, OIIO::TypeDesc::FLOAT)) return Status::failure(t.image + ": cannot read: " + b.geterror());
    images.push_back(std::move(b));
  }
  const int w = images[0].spec().width, h = images[0].spec().height;
  for (std::size_t i = 0; i < images.size(); ++i)
    if (images[i].spec().width != w || images[i].spec().height != h)
      return Status::badInput(tiles[i].image + ": is " + std::to_string(images[i].spec().width) + "x" +
                              std::to_string(images[i].spec().height) + ", the mosaic's tiles are " +
                              std::to_string(w) + "x" + std::to_string(h));
  if (!IBA::text_size("Ag", kFontSize, kFont).defined())
    return Status::failure(std::string("mosaic labels: font ") + kFont +
                           " not found (Debian: fonts-dejavu-core; OIIO searches /usr/share/fonts)");
  // Small renders are enlarged by a whole factor (nearest texel, no smoothing) to ≥ 128 px.
  const int zoom = std::max(1, (127 + std::max(w, h)) / std::max(w, h));
  const int tw = w * zoom, th = h * zoom;
  int labelW = 0;
  for (const MosaicTile& t : tiles) labelW = std::max(labelW, IBA::text_size(t.label, kFontSize, kFont).width());
  const int cols = std::max(1, std::min<int>(columns, int(tiles.size())));
  const int rows = int((tiles.size() + std::size_t(cols) - 1) / std::size_t(cols));
  const int labelH = 2 * (kFontSize + 3) + kPad;
  const int cellW = std::max(tw, labelW) + 2 * kPad, cellH = th + labelH;
  OIIO::ImageSpec spec(cols * cellW + kPad, rows * cellH + kPad, 3, OIIO::TypeDesc::FLOAT);
  OIIO::ImageBuf canvas(spec);
  const float white[3] = {1.0f, 1.0f, 1.0f}, ink[3] = {0.05f, 0.05f, 0.05f};
  IBA::fill(canvas, white);
  for (std::size_t i = 0; i < tiles.size(); ++i) {
    const int x = kPad + int(i % std::size_t(cols)) * cellW, y = kPad + int(i / std::size_t(cols)) * cellH;
    OIIO::ImageBuf rgb = IBA::channels(images[i], 3, {0, 1, 2});
    if (zoom > 1) {
      OIIO::ImageSpec big(tw, th, 3, OIIO::TypeDesc::FLOAT);
      OIIO::ImageBuf enlarged(big);
      if (!IBA::resample(enlarged, rgb, false)) return Status::failure(path + ": " + enlarged.geterror());
      rgb = std::move(enlarged);
    }
    if (!IBA::paste(canvas, x, y, 0, 0, rgb)) return Status::failure(path + ": " + canvas.geterror());
    if (!IBA::render_text(canvas, x, y + th + kFontSize + 2, tiles[i].label, kFontSize, kFont, ink))
      return Status::failure(path + ": cannot draw a label: " + canvas.geterror());
  }
  io::AtomicOutputs out;
  const std::string temp = out.add(path);
  if (!canvas.write(temp, OIIO::TypeDesc::UINT8)) return Status::failure(path + ": cannot write: " + canvas.geterror());
  return out.commit();
}

}  // namespace peakcast::eval
