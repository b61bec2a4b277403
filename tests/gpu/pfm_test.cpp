// The GPU bundle's PFM images (gpu/device/pfm.h): a film survives STEM.pfm + STEM.alpha.pfm
// bit for bit, rows run bottom-up in the file, big-endian files read too, and bad headers or
// short payloads are bad input naming the file. A committed conformance reference read as EXR
// and as its PFM pair gives the same RGBA (what prepare.sh ships to a node).
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "test_util.h"
#ifdef PEAKCAST_HAVE_PFM
#include "gpu/device/pfm.h"
#include "io/image_io.h"
#endif

namespace peakcast {
namespace {

#ifdef PEAKCAST_HAVE_PFM
TEST(Pfm, FilmRoundTripsBitForBit) {
  test::TempDir dir;
  Film film;
  film.resize(5, 3);
  for (std::size_t i = 0; i < film.rgba.size(); ++i) film.rgba[i] = double(float(0.1 * double(i) - 0.7));
  film.rgba[7] = double(std::numeric_limits<float>::infinity());
  const std::string stem = dir.file("img");
  ASSERT_TRUE(bundle::writeFilmPfm(film, stem));
  Expected<Film> back = bundle::readFilmPfm(stem);
  ASSERT_TRUE(back) << back.status().message();
  EXPECT_EQ(back->width, 5);
  EXPECT_EQ(back->height, 3);
  EXPECT_EQ(back->rgba, film.rgba);
}

TEST(Pfm, RowsRunBottomUpAndBothByteOrdersRead) {
  test::TempDir dir;
  const std::string path = dir.file("g.pfm");
  // A 1x2 one-channel map, big-endian (positive scale): file rows bottom (2.0) then top (1.0).
  const unsigned char two[] = {0x40, 0x00, 0x00, 0x00}, one[] = {0x3f, 0x80, 0x00, 0x00};
  test::writeText(path, std::string("Pf\n1 2\n1.0\n") + std::string(reinterpret_cast<const char*>(two), 4) +
                      std::string(reinterpret_cast<const char*>(one), 4));
  Expected<bundle::PfmImage> img = bundle::readPfm(path);
  ASSERT_TRUE(img) << img.status().message();
  ASSERT_EQ(img->channels, 1);
  ASSERT_EQ(img->pixels.size(), 2u);
  EXPECT_EQ(img->pixels[0], 1.0f);  // row 0 at the top
  EXPECT_EQ(img->pixels[1], 2.0f);
  // Written back little-endian, the same bottom-up order.
  ASSERT_TRUE(bundle::writePfm(path, *img));
  std::ifstream f(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  ASSERT_EQ(bytes.substr(0, 12), "Pf\n1 2\n-1.0\n");
  float first = 0.0f;
  std::memcpy(&first, bytes.data() + 12, 4);
  EXPECT_EQ(first, 2.0f);
}

TEST(Pfm, BadFilesAreBadInputNamingThePath) {
  test::TempDir dir;
  const std::string path = dir.file("bad.pfm");
  for (const std::string& bytes : {std::string("P6\n1 1\n255\n..."), std::string("PF\n0 4\n-1.0\n"),
                                   std::string("PF\n2 2\n0\n"), std::string("PF\n2 2\n-1.0\n0123456789")}) {
    test::writeText(path, bytes);
    Expected<bundle::PfmImage> img = bundle::readPfm(path);
    ASSERT_FALSE(img) << bytes;
    EXPECT_EQ(img.status().code(), ErrorCode::kBadInput);
    EXPECT_NE(img.status().message().find(path), std::string::npos) << img.status().message();
  }
  EXPECT_FALSE(bundle::readFilmPfm(dir.file("missing")));
}

TEST(Pfm, AConformanceReferenceReadsTheSameAsItsExr) {
  const std::string exr = std::string(PEAKCAST_SOURCE_DIR) + "/eval/conformance/reference/peak_chord_2d_lobes_corrected.exr";
  Expected<Film> ref = io::readExr(exr);
  ASSERT_TRUE(ref) << ref.status().message();
  test::TempDir dir;
  const std::string stem = dir.file("ref");
  ASSERT_TRUE(bundle::writeFilmPfm(*ref, stem));
  Expected<Film> back = bundle::readFilmPfm(stem);
  ASSERT_TRUE(back) << back.status().message();
  EXPECT_EQ(back->width, ref->width);
  EXPECT_EQ(back->rgba, ref->rgba);
}
#else
TEST(Pfm, Skipped) { GTEST_SKIP() << "built without gpu/ (the GLSL path's headers are missing)"; }
#endif

}  // namespace
}  // namespace peakcast
