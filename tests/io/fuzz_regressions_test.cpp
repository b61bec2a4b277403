// Inputs that once crashed or misled a reader (tests/fuzz/regressions/<target>/): each must
// now be a clean bad-input error (exit 2 from the CLI), with nothing allocated for it.
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "io/image_io.h"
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

}  // namespace
}  // namespace peakcast
