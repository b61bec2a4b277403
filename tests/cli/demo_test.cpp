// `peakcast demo` (#23 item 3): the reference, postclass and peak-chord side by side, and the
// numbers; `--single` the earlier one image.
#include <string>

#include <gtest/gtest.h>

#include "core/json_reader.h"
#include "io/image_io.h"
#include "test_util.h"

namespace peakcast {
namespace {

TEST(Demo, ThreePanelsSideBySideWithTheirNumbersAndTheMiddleIsTheSingleImage) {
  test::TempDir dir;
  const test::CliResult r = test::runCli("demo --size 40x32 -o " + dir.file("d.exr"));
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(r.output.find("judged by"), std::string::npos) << r.output;
  Expected<Film> f = io::readExr(dir.file("d.exr"));
  ASSERT_TRUE(f);
  EXPECT_EQ(f->width, 3 * 40);
  EXPECT_EQ(f->height, 32);
  EXPECT_TRUE(std::filesystem::exists(dir.file("d.png")));
  const io::Json rec = io::parseJsonFile(dir.file("d.json"));
  const io::Json& panels = rec.at("panels");
  ASSERT_EQ(panels.size(), 3u);
  EXPECT_EQ(panels[0].at("panel"), "reference");
  EXPECT_EQ(panels[1].at("mode"), "postclass");
  EXPECT_EQ(panels[2].at("mode"), "peak-chord");
  // The reference's certificate meets its bound; the others' errors are measured against it.
  EXPECT_LE(panels[0].at("achieved_bound").get<double>(), panels[0].at("adaptive_bound").get<double>());
  EXPECT_EQ(panels[1].at("dt"), panels[2].at("dt"));
  for (int k = 1; k <= 2; ++k) {
    EXPECT_GT(panels[std::size_t(k)].at("vs_reference").at("rmse").get<double>(), 0.0);
    const double f1 = panels[std::size_t(k)].at("vs_feature_truth").at("f1").get<double>();
    EXPECT_GE(f1, 0.0);
    EXPECT_LE(f1, 1.0);
  }
  // The middle panel is the embedded scene rendered as it is (`--single`), value for value.
  const test::CliResult s = test::runCli("demo --single -q --size 40x32 -o " + dir.file("s.exr"));
  ASSERT_EQ(s.exitCode, 0) << s.output;
  Expected<Film> single = io::readExr(dir.file("s.exr"));
  ASSERT_TRUE(single);
  ASSERT_EQ(single->width, 40);
  int differ = 0;
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 40; ++x)
      for (int c = 0; c < 4; ++c)
        differ += f->rgba[4 * (std::size_t(y) * 120 + 40 + std::size_t(x)) + std::size_t(c)] !=
                          single->rgba[4 * (std::size_t(y) * 40 + std::size_t(x)) + std::size_t(c)]
                      ? 1
                      : 0;
  EXPECT_EQ(differ, 0);
}

TEST(Demo, ABadBoundIsBadInputAndWritesNothing) {
  test::TempDir dir;
  const test::CliResult r = test::runCli("demo --size 8x8 --reference-bound 0 -o " + dir.file("d.exr"));
  EXPECT_EQ(r.exitCode, 2) << r.output;
  EXPECT_NE(r.output.find("--reference-bound"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir.file("d.exr")));
}

}  // namespace
}  // namespace peakcast
