// peakcast — image files through OpenImageIO: EXR (float RGBA + AOVs + metadata), PNG
// previews, and TF images.
#pragma once

#include <array>
#include <map>
#include <string>
#include <vector>

#include "peakcast/image.h"
#include "peakcast/status.h"

namespace peakcast::io {

/// Writes channels R, G, B, A (linear, RGB composited over the background), Z (depth of the
/// first contribution, +∞ where none), `samples` and, when the film has a normal AOV, N.X, N.Y,
/// N.Z as 32-bit float, with every entry of `metadata` as a string attribute "peakcast:<key>".
Status writeExr(const Film& film, const std::string& path,
                const std::map<std::string, std::string>& metadata);

/// 8-bit sRGB PNG of the RGB (already composited over the scene background), opaque.
Status writePng(const Film& film, const std::string& path);

/// Which optional channels readExr found.
struct ExrChannels {
  bool alpha = false, depth = false, samples = false, normal = false;
};

/// Reads an OpenEXR file: any EXR with at least channels R, G, B (so another renderer's output
/// reads too); A defaults to 1, Z to +∞, `samples` to 0, and the normal AOV is read when N.X,
/// N.Y, N.Z are all present. Fills `metadata` with the peakcast:* string attributes and
/// `channels` with what was present, when not null. A missing file, a file that is not an EXR
/// or lacks R, G or B is Status::badInput naming the path.
Expected<Film> readExr(const std::string& path, std::map<std::string, std::string>* metadata = nullptr,
                       ExrChannels* channels = nullptr);

/// Writes `path` as a width×height EXR of the named 32-bit float channels (`pixels`
/// interleaved, channel fastest, row 0 at the top; precondition: names.size() · width · height
/// values); a channel "A" is marked as alpha. Metadata as for writeExr.
Status writeExrChannels(const std::string& path, int width, int height, const std::vector<std::string>& names,
                        const std::vector<float>& pixels, const std::map<std::string, std::string>& metadata);

/// A TF image: width×height texels of RGBA as stored (no colour-space conversion; 8/16-bit
/// integers map to [0,1]). Column i ↔ texel i of axis 0; the bottom row ↔ texel 0 of axis 1
/// (so the picture reads like a plot with u1 upwards). Height 1 is a 1-D TF. An image without
/// alpha is refused.
struct TfImage {
  int dims = 1;
  std::array<int, 3> res{1, 1, 1};
  std::vector<float> rgba;  ///< axis 0 fastest, non-premultiplied
};
Expected<TfImage> readTfImage(const std::string& path, const std::string& where);

/// For a file that starts with the PNG signature: a bad-input Status (naming `where`, the file
/// and the chunk) unless its chunks run, length by length, to an IEND chunk inside the file.
/// readTfImage checks this before OpenImageIO opens the file: OpenImageIO 2.4's PNG reader
/// leaks a string each time libpng reads past the end of a file (its read callback passes
/// `geterror()`'s temporary to png_chunk_error, which longjmps over the destructor). Any
/// other file: ok.
Status checkPngComplete(const std::string& path, const std::string& where);

/// For a file that starts with the OpenEXR magic number: a bad-input Status (naming `where`,
/// the file and the attribute) unless every header attribute's declared size fits in the
/// bytes left in the file. OpenEXR 3.1 sizes a string attribute's buffer from that field
/// before reading it, so a 500-byte file could make it allocate and clear 2 GB. Any other
/// file: ok.
Status checkExrHeader(const std::string& path, const std::string& where);

/// What readTfImage checks before OpenImageIO opens a TF image: it is a PNG or an OpenEXR file
/// (by signature; OpenImageIO would try every format it knows), checkPngComplete and
/// checkExrHeader.
Status checkTfImageFile(const std::string& path, const std::string& where);

}  // namespace peakcast::io
