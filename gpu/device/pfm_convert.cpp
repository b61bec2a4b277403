// peakcast_pfm_convert — EXR ↔ PFM for the GPU bundle (gpu/device/README.md), built with the
// full build (it reads and writes EXR through src/io/image_io): prepare.sh turns the
// conformance references into the PFM pairs the bundle reads, and a node's PFM images turn
// back into EXRs that `peakcast conformance check` judges with its probe traces.
//
//   peakcast_pfm_convert to-pfm OUT_DIR IN.exr...     OUT_DIR/NAME.pfm + NAME.alpha.pfm each
//   peakcast_pfm_convert to-exr OUT_DIR IN.pfm...     OUT_DIR/NAME.exr (IN.alpha.pfm beside IN.pfm)
//
// Exit codes: 0 done, 1 a write failed, 2 bad input (usage, unreadable image).
#include <filesystem>
#include <iostream>
#include <string>

#include "gpu/device/pfm.h"
#include "io/image_io.h"

namespace fs = std::filesystem;
using namespace peakcast;

int main(int argc, char** argv) {
  const std::string usage = "usage: peakcast_pfm_convert to-pfm|to-exr OUT_DIR FILE...\n";
  if (argc < 4 || (std::string(argv[1]) != "to-pfm" && std::string(argv[1]) != "to-exr")) {
    std::cerr << usage;
    return 2;
  }
  const bool toPfm = std::string(argv[1]) == "to-pfm";
  const fs::path out = argv[2];
  std::error_code ec;
  fs::create_directories(out, ec);
  for (int i = 3; i < argc; ++i) {
    const fs::path in = argv[i];
    const std::string name = in.stem().string();
    Status written;
    if (toPfm) {
      Expected<Film> film = io::readExr(in.string());
      if (!film) {
        std::cerr << "peakcast_pfm_convert: " << film.status().message() << "\n";
        return 2;
      }
      written = bundle::writeFilmPfm(*film, (out / name).string());
    } else {
      Expected<Film> film = bundle::readFilmPfm((in.parent_path() / name).string());
      if (!film) {
        std::cerr << "peakcast_pfm_convert: " << film.status().message() << "\n";
        return 2;
      }
      written = io::writeExr(*film, (out / (name + ".exr")).string(), {{"source", in.string()}});
    }
    if (!written) {
      std::cerr << "peakcast_pfm_convert: " << written.message() << "\n";
      return written.exitCode();
    }
  }
  return 0;
}
