// EXR/PNG writers, TF images and atomic outputs.
#include <cmath>
#include <filesystem>
#include <limits>

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include "io/atomic_file.h"
#include "io/image_io.h"
#include "test_util.h"

namespace peakcast {
namespace {

Film smallFilm() {
  Film f;
  f.resize(3, 2);
  for (std::size_t i = 0; i < f.pixelCount(); ++i) {
    for (int c = 0; c < 4; ++c) f.rgba[4 * i + c] = 0.1 * double(i) + 0.01 * c;
    f.depth[i] = i == 0 ? std::numeric_limits<double>::infinity() : 10.0 + double(i);
    f.samples[i] = std::uint32_t(7 * i);
  }
  return f;
}

TEST(ImageIo, ExrRoundTripKeepsChannelsAndMetadata) {
  test::TempDir dir;
  const Film f = smallFilm();
  ASSERT_TRUE(io::writeExr(f, dir.file("a.exr"), {{"scene_hash", "abc123"}, {"mode", "postclass"}}));
  std::map<std::string, std::string> meta;
  auto back = io::readExr(dir.file("a.exr"), &meta);
  ASSERT_TRUE(back) << back.status().message();
  for (std::size_t i = 0; i < f.rgba.size(); ++i) EXPECT_EQ(back->rgba[i], double(float(f.rgba[i])));
  EXPECT_TRUE(std::isinf(back->depth[0]));
  EXPECT_EQ(back->depth[3], 13.0);
  EXPECT_EQ(back->samples[5], 35u);
  EXPECT_EQ(meta["scene_hash"], "abc123");
  EXPECT_EQ(meta["mode"], "postclass");
}

TEST(ImageIo, ReadExrNeedsRgbAndReportsTheOptionalChannels) {
  test::TempDir dir;
  io::ExrChannels ch;
  ASSERT_TRUE(io::writeExr(smallFilm(), dir.file("a.exr"), {}));
  auto full = io::readExr(dir.file("a.exr"), nullptr, &ch);
  ASSERT_TRUE(full) << full.status().message();
  EXPECT_TRUE(ch.alpha && ch.depth && ch.samples);
  EXPECT_FALSE(ch.normal);
  // Another renderer's RGB-only EXR: A = 1, Z = +inf, samples 0.
  ASSERT_TRUE(io::writeExrChannels(dir.file("rgb.exr"), 2, 1, {"R", "G", "B"}, {0.5f, 0.25f, 0.125f, 1, 2, 3}, {}));
  auto rgb = io::readExr(dir.file("rgb.exr"), nullptr, &ch);
  ASSERT_TRUE(rgb) << rgb.status().message();
  EXPECT_FALSE(ch.alpha || ch.depth || ch.samples || ch.normal);
  EXPECT_EQ(rgb->rgba, (std::vector<double>{0.5, 0.25, 0.125, 1.0, 1, 2, 3, 1.0}));
  EXPECT_TRUE(std::isinf(rgb->depth[1]));
  // No G, or not an EXR: bad input naming the file.
  ASSERT_TRUE(io::writeExrChannels(dir.file("rb.exr"), 1, 1, {"R", "B", "A"}, {0, 0, 1}, {}));
  auto rb = io::readExr(dir.file("rb.exr"));
  ASSERT_FALSE(rb);
  EXPECT_EQ(rb.status().code(), ErrorCode::kBadInput);
  EXPECT_NE(rb.status().message().find("rb.exr: the EXR has no channel G"), std::string::npos) << rb.status().message();
  ASSERT_TRUE(io::writePng(smallFilm(), dir.file("p.png")));
  auto png = io::readExr(dir.file("p.png"));
  ASSERT_FALSE(png);
  EXPECT_NE(png.status().message().find("p.png: not an OpenEXR file"), std::string::npos) << png.status().message();
}

TEST(ImageIo, PngIsEightBitSrgb) {
  test::TempDir dir;
  Film f;
  f.resize(2, 1);
  f.rgba = {0.5, 0.0, 1.0, 1.0, 0.0031308, 2.0, -1.0, 1.0};
  ASSERT_TRUE(io::writePng(f, dir.file("p.png")));
  auto in = OIIO::ImageInput::open(dir.file("p.png"));
  ASSERT_TRUE(in);
  EXPECT_EQ(in->spec().nchannels, 3);
  unsigned char px[6];
  ASSERT_TRUE(in->read_image(0, 0, 0, 3, OIIO::TypeDesc::UINT8, px));
  EXPECT_EQ(px[0], 188);  // sRGB(0.5) = 0.7354 → 188
  EXPECT_EQ(px[1], 0);
  EXPECT_EQ(px[2], 255);
  EXPECT_EQ(px[3], 10);   // 12.92 · 0.0031308 · 255 = 10.3
  EXPECT_EQ(px[4], 255);  // clamped
  EXPECT_EQ(px[5], 0);
}

TEST(ImageIo, TfImageOrientationBottomRowIsTexelZero) {
  test::TempDir dir;
  // 2×2 RGBA EXR; row 0 (top) alpha 0.75/1.0, row 1 (bottom) alpha 0.25/0.5.
  const float pixels[16] = {1, 0, 0, 0.75f, 0, 1, 0, 1.0f, 0, 0, 1, 0.25f, 1, 1, 1, 0.5f};
  OIIO::ImageSpec spec(2, 2, 4, OIIO::TypeDesc::FLOAT);
  auto out = OIIO::ImageOutput::create(dir.file("tf.exr"));
  ASSERT_TRUE(out->open(dir.file("tf.exr"), spec));
  ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, pixels));
  out->close();
  auto tf = io::readTfImage(dir.file("tf.exr"), "scene.json: transfer_function.file");
  ASSERT_TRUE(tf) << tf.status().message();
  EXPECT_EQ(tf->dims, 2);
  EXPECT_EQ(tf->rgba[3], 0.25f);   // texel (0, 0): the bottom-left pixel
  EXPECT_EQ(tf->rgba[7], 0.5f);    // texel (1, 0)
  EXPECT_EQ(tf->rgba[11], 0.75f);  // texel (0, 1): the top-left pixel
  // A 3-channel image is refused, naming the field.
  OIIO::ImageSpec rgb(2, 1, 3, OIIO::TypeDesc::FLOAT);
  auto o2 = OIIO::ImageOutput::create(dir.file("rgb.exr"));
  ASSERT_TRUE(o2->open(dir.file("rgb.exr"), rgb));
  ASSERT_TRUE(o2->write_image(OIIO::TypeDesc::FLOAT, pixels));
  o2->close();
  auto bad = io::readTfImage(dir.file("rgb.exr"), "scene.json: transfer_function.file");
  EXPECT_EQ(bad.status().code(), ErrorCode::kBadInput);
  EXPECT_NE(bad.status().message().find("transfer_function.file"), std::string::npos);
}

TEST(ImageIo, PngTfImageColoursAreNotPremultipliedOnRead) {
  test::TempDir dir;
  const unsigned char px[8] = {200, 100, 50, 128, 10, 20, 30, 0};
  OIIO::ImageSpec spec(2, 1, 4, OIIO::TypeDesc::UINT8);
  spec.attribute("oiio:UnassociatedAlpha", 1);
  auto out = OIIO::ImageOutput::create(dir.file("tf.png"));
  ASSERT_TRUE(out->open(dir.file("tf.png"), spec));
  ASSERT_TRUE(out->write_image(OIIO::TypeDesc::UINT8, px));
  out->close();
  auto tf = io::readTfImage(dir.file("tf.png"), "scene.json: transfer_function.file");
  ASSERT_TRUE(tf) << tf.status().message();
  EXPECT_EQ(tf->dims, 1);
  EXPECT_NEAR(tf->rgba[0], 200.0 / 255.0, 1e-6);  // as stored, not × alpha
  EXPECT_NEAR(tf->rgba[3], 128.0 / 255.0, 1e-6);
  EXPECT_NEAR(tf->rgba[6], 30.0 / 255.0, 1e-6);   // colour kept even where alpha = 0
}

TEST(AtomicOutputs, NothingAppearsUntilCommitAndTempsAreRemoved) {
  test::TempDir dir;
  test::writeText(dir.file("keep.txt"), "old");
  {
    io::AtomicOutputs out;
    const std::string t = out.add(dir.file("keep.txt"));
    test::writeText(t, "new");
    EXPECT_EQ(test::readText(dir.file("keep.txt")), "old");
    EXPECT_EQ(test::countFiles(dir.path()), 2);
  }  // not committed: the temporary is removed, the old file untouched
  EXPECT_EQ(test::countFiles(dir.path()), 1);
  EXPECT_EQ(test::readText(dir.file("keep.txt")), "old");
  io::AtomicOutputs out;
  test::writeText(out.add(dir.file("keep.txt")), "new");
  ASSERT_TRUE(out.commit());
  EXPECT_EQ(test::readText(dir.file("keep.txt")), "new");
  EXPECT_EQ(test::countFiles(dir.path()), 1);
}

}  // namespace
}  // namespace peakcast
