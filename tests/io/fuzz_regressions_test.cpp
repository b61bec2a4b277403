// Inputs that once crashed or misled a reader (tests/fuzz/regressions/<target>/): each must
// now be a clean bad-input error (exit 2 from the CLI), with nothing allocated for it.
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "core/memory_budget.h"
#include "eval/sweep/sweep.h"
#include "io/image_io.h"
#include "io/volume_io.h"
#include "test_util.h"

namespace peakcast {
namespace {

const std::string kRegressions = std::string(PEAKCAST_SOURCE_DIR) + "/tests/fuzz/regressions";

// An 8×8 PNG whose IHDR (with a valid CRC) claims 60000×60000 pixels: readTfImage used to
// allocate 60000²·4 floats (57.6 GB) before reading, so the CLI said "out of memory" (exit 1).
TEST(FuzzRegressions, HugePngHeaderIsRefusedBeforeAllocating) {
  const std::string png = kRegressions + "/tf_image/png_ihdr_60000x60000.png";
  Expected<io::TfImage> img = io::readTfImage(png, "scene.json: transfer_function.file");
  ASSERT_FALSE(img);
  EXPECT_EQ(img.status().code(), ErrorCode::kBadInput);
  EXPECT_NE(img.status().message().find("60000×60000 TF image exceeds the TF memory budget"), std::string::npos)
      << img.status().message();

  test::TempDir dir;
  std::filesystem::copy_file(png, dir.file("huge.png"));
  test::writeText(dir.file("s.json"), R"({"peakcast": 1, "volume": {"generator": "marschner-lobb", "dims": [8, 8, 8]},
    "tf_space": [{"channel": "value", "range": [0, 1]}, {"channel": "value", "range": [0, 1]}],
    "transfer_function": {"type": "image", "file": "huge.png"},
    "camera": {"eye": [20, 15, 12], "size": [4, 4]}})");
  const test::CliResult r = test::runCli("render " + dir.file("s.json") + " -o " + dir.file("o.exr") + " -q");
  EXPECT_EQ(r.exitCode, 2) << r.output;
  EXPECT_NE(r.output.find("transfer_function.file"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir.file("o.exr")));
}

// A plain 2-D NRRD (dimension 2, sizes 8 8, raw): vtkNrrdReader 9.1 takes the first axis of
// 8 samples for vector components, is left with one dimension and reads through a stream it
// never opened (SIGSEGV, `peakcast info` exit 139). Refused from the header now, naming the
// file and the field.
TEST(FuzzRegressions, TwoDimensionalNrrdIsRefusedBeforeVtkReadsIt) {
  const std::string nrrd = kRegressions + "/nrrd/dimension_2_sizes_8x8.nrrd";
  Expected<Volume> v = io::readVolume(nrrd, {}, "scene.json: volume.file");
  ASSERT_FALSE(v);
  EXPECT_EQ(v.status().code(), ErrorCode::kBadInput);
  EXPECT_NE(v.status().message().find(nrrd), std::string::npos) << v.status().message();
  EXPECT_NE(v.status().message().find("field 'dimension' is '2'"), std::string::npos) << v.status().message();

  const test::CliResult r = test::runCli("info " + nrrd);
  EXPECT_EQ(r.exitCode, 2) << r.output;
  EXPECT_NE(r.output.find("dimension"), std::string::npos) << r.output;
}

// Other NRRD headers vtkNrrdReader 9.1 crashes on (SIGSEGV: a wrong axis count, an empty
// data file name, its printf-format file pattern, two data file fields: fuzz_nrrd's second
// find), throws on (a negative size) or reads as
// garbage (ASCII data): each a bad-input error naming the file and the field.
TEST(FuzzRegressions, NrrdHeadersVtkMisreadsAreRefused) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"sizes_before_dimension.nrrd", "field 'sizes'"},
      {"dimension_5.nrrd", "field 'dimension' is '5'"},
      {"space_dimension_2_before_sizes.nrrd", "'space dimension'"},
      {"sizes_negative.nrrd", "field 'sizes': '-3'"},
      {"data_file_empty.nrrd", "field 'data file' is empty"},
      {"data_file_twice.nrrd", "field 'data file' appears 2 times"},
      {"data_file_format_pattern.nrrd", "field 'data file'"},
      {"ascii_attached.nrrd", "field 'encoding' is 'ascii'"},
  };
  for (const auto& [name, field] : cases) {
    SCOPED_TRACE(name);
    const std::string nrrd = kRegressions + "/nrrd/" + name;
    Expected<Volume> v = io::readVolume(nrrd, {}, "vol");
    ASSERT_FALSE(v);
    EXPECT_EQ(v.status().code(), ErrorCode::kBadInput);
    EXPECT_NE(v.status().message().find(nrrd + ": NRRD header"), std::string::npos) << v.status().message();
    EXPECT_NE(v.status().message().find(field), std::string::npos) << v.status().message();
    const test::CliResult r = test::runCli("info " + nrrd);
    EXPECT_EQ(r.exitCode, 2) << r.output;
  }
}

// A PNG cut off inside a chunk: libpng reads past the end of the file, and OpenImageIO 2.4's
// read callback passes geterror()'s temporary string to png_chunk_error, which longjmps over
// its destructor (LeakSanitizer: 31 bytes per read). readTfImage refuses such a file from its
// chunk lengths before OpenImageIO opens it.
TEST(FuzzRegressions, TruncatedPngIsRefusedBeforeOpenImageIO) {
  const std::string png = kRegressions + "/tf_image/truncated_rgb_8x1.png";
  Expected<io::TfImage> img = io::readTfImage(png, "scene.json: transfer_function.file");
  ASSERT_FALSE(img);
  EXPECT_EQ(img.status().code(), ErrorCode::kBadInput);
  EXPECT_NE(img.status().message().find("truncated PNG (chunk 'tEXt' at byte 54"), std::string::npos)
      << img.status().message();
  EXPECT_TRUE(io::checkPngComplete(kRegressions + "/tf_image/png_ihdr_60000x60000.png", "tf"));

  test::TempDir dir;
  std::filesystem::copy_file(png, dir.file("cut.png"));
  test::writeText(dir.file("s.json"), R"({"peakcast": 1, "volume": {"generator": "marschner-lobb", "dims": [8, 8, 8]},
    "tf_space": [{"channel": "value", "range": [0, 1]}],
    "transfer_function": {"type": "image", "file": "cut.png"},
    "camera": {"eye": [20, 15, 12], "size": [4, 4]}})");
  const test::CliResult r = test::runCli("render " + dir.file("s.json") + " -o " + dir.file("o.exr") + " -q");
  EXPECT_EQ(r.exitCode, 2) << r.output;
  EXPECT_NE(r.output.find("truncated PNG"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir.file("o.exr")));
}

// The truncated PNG renamed .exr: `compare` and `conformance check` read EXRs through the
// same OpenImageIO open, which took any format it knows and so reached the PNG reader's leak.
// readExr now checks the EXR magic number first; and an EXR's declared size is held to the
// memory budget before its pixels are allocated.
TEST(FuzzRegressions, ExrReaderRefusesOtherFormatsAndHugeImages) {
  test::TempDir dir;
  std::filesystem::copy_file(kRegressions + "/tf_image/truncated_rgb_8x1.png", dir.file("cut.exr"));
  Expected<Film> notExr = io::readExr(dir.file("cut.exr"));
  ASSERT_FALSE(notExr);
  EXPECT_EQ(notExr.status().code(), ErrorCode::kBadInput);
  EXPECT_NE(notExr.status().message().find("not an OpenEXR file"), std::string::npos) << notExr.status().message();
  const test::CliResult r = test::runCli("compare " + dir.file("cut.exr") + " " + dir.file("cut.exr") + " -q");
  EXPECT_EQ(r.exitCode, 2) << r.output;
  EXPECT_NE(r.output.find("cut.exr: not an OpenEXR file"), std::string::npos) << r.output;

  Film film;
  film.resize(64, 32);
  ASSERT_TRUE(io::writeExr(film, dir.file("f.exr"), {}));
  ASSERT_TRUE(io::readExr(dir.file("f.exr")));
  const std::uint64_t budget = memory::budget();
  memory::setBudget(64 * 32 * 8);  // below the 64×32 image's floats and film
  Expected<Film> tooBig = io::readExr(dir.file("f.exr"));
  memory::setBudget(budget);
  ASSERT_FALSE(tooBig);
  EXPECT_EQ(tooBig.status().code(), ErrorCode::kBadInput);
  EXPECT_NE(tooBig.status().message().find("64x32"), std::string::npos) << tooBig.status().message();
  EXPECT_NE(tooBig.status().message().find("memory budget"), std::string::npos) << tooBig.status().message();
}

// fuzz_tf_image (timeout, 2.3 GB peak RSS): a 493-byte EXR whose string attribute
// 'Exif:ImageHistory' declares 1 886 220 131 bytes. OpenEXR 3.1 resizes the string to that
// size before reading it, so one TF image took 29 s under ASan and 1.9 GB. Every attribute
// size is now checked against the file before OpenImageIO opens it, for TF images and EXR
// reads alike; and a TF image must be a PNG or an EXR (OIIO would try every format it knows).
TEST(FuzzRegressions, ExrAttributeLargerThanTheFileIsRefused) {
  const std::string exr = kRegressions + "/tf_image/exr_string_attribute_1_9gb.exr";
  Expected<io::TfImage> img = io::readTfImage(exr, "scene.json: transfer_function.file");
  ASSERT_FALSE(img);
  EXPECT_EQ(img.status().code(), ErrorCode::kBadInput);
  EXPECT_NE(img.status().message().find("attribute 'Exif:ImageHistory' (string) declares 1886220131 bytes"),
            std::string::npos)
      << img.status().message();
  Expected<Film> film = io::readExr(exr);
  ASSERT_FALSE(film);
  EXPECT_NE(film.status().message().find("corrupt OpenEXR header"), std::string::npos) << film.status().message();

  // A real EXR and a real PNG pass the checks; a TIFF-like file is refused by signature.
  test::TempDir dir;
  Film f;
  f.resize(4, 2);
  ASSERT_TRUE(io::writeExr(f, dir.file("ok.exr"), {{"note", std::string(300, 'x')}}));
  EXPECT_TRUE(io::checkExrHeader(dir.file("ok.exr"), "tf"));
  EXPECT_TRUE(io::checkTfImageFile(kRegressions + "/tf_image/png_ihdr_60000x60000.png", "tf"));
  test::writeText(dir.file("t.tif"), std::string("II*\0", 4) + std::string(64, '\0'));
  const Status tif = io::checkTfImageFile(dir.file("t.tif"), "tf");
  EXPECT_FALSE(tif);
  EXPECT_NE(tif.message().find("must be a PNG or OpenEXR file"), std::string::npos) << tif.message();

  std::filesystem::copy_file(exr, dir.file("big.exr"));
  test::writeText(dir.file("s.json"), R"({"peakcast": 1, "volume": {"generator": "marschner-lobb", "dims": [8, 8, 8]},
    "tf_space": [{"channel": "value", "range": [0, 1]}],
    "transfer_function": {"type": "image", "file": "big.exr"},
    "camera": {"eye": [20, 15, 12], "size": [4, 4]}})");
  const test::CliResult r = test::runCli("render " + dir.file("s.json") + " -o " + dir.file("o.exr") + " -q");
  EXPECT_EQ(r.exitCode, 2) << r.output;
  EXPECT_NE(r.output.find("corrupt OpenEXR header"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir.file("o.exr")));
}

// A sweep spec naming a scene whose file name is longer than the system allows (NAME_MAX):
// std::filesystem::exists threw ("File name too long") and the sweep loader terminated. Now the
// scene simply does not exist: bad input naming `scenes`, the CLI's exit 2.
TEST(FuzzRegressions, SceneNameTooLongIsBadInput) {
  const std::string spec = kRegressions + "/sweep/scene_name_too_long.json";
  Expected<eval::SweepSpec> s = eval::loadSweepSpec(spec);
  ASSERT_FALSE(s);
  EXPECT_EQ(s.status().code(), ErrorCode::kBadInput);
  EXPECT_NE(s.status().message().find("scenes"), std::string::npos) << s.status().message();
  EXPECT_NE(s.status().message().find("does not exist"), std::string::npos) << s.status().message();
  test::TempDir dir;
  const test::CliResult r = test::runCli("sweep " + spec + " -o " + dir.file("out") + " -q");
  EXPECT_EQ(r.exitCode, 2) << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir.file("out")));
}

}  // namespace
}  // namespace peakcast
