// `peakcast info`: dims, channels, ranges and a histogram whose counts cover every node.
#include <cmath>
#include <regex>
#include <sstream>

#include <gtest/gtest.h>

#include "io/volume_io.h"
#include "test_util.h"

namespace peakcast {
namespace {

std::uint64_t histogramTotal(const std::string& out, int* bins) {
  std::uint64_t total = 0;
  *bins = 0;
  std::istringstream in(out);
  std::string line;
  const std::regex row(R"(^\s+\[\s*\S+,\s*\S+\)\s+(\d+))");
  std::smatch m;
  while (std::getline(in, line))
    if (std::regex_search(line, m, row)) {
      total += std::stoull(m[1]);
      ++*bins;
    }
  return total;
}

TEST(CliInfo, SceneVolumeHistogramCoversEveryNode) {
  const auto r = test::runCli(std::string("info ") + PEAKCAST_SOURCE_DIR + "/eval/scenes/ml_sampled_grid.json --bins 12");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(r.output.find("dims: 41 x 41 x 41"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("channel 'value': grid"), std::string::npos) << r.output;
  int bins = 0;
  EXPECT_EQ(histogramTotal(r.output, &bins), 41u * 41u * 41u);
  EXPECT_EQ(bins, 12);
}

TEST(CliInfo, RawVolumeReportsRangeAndSanitisedVoxels) {
  test::TempDir dir;
  Volume v;
  v.dims = {3, 2, 2};
  Channel c;
  c.name = "density";
  // writeRawVolume stores the data as given, NaN included; the reader sanitises and counts it.
  c.data = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, std::nanf("")};
  v.channels.push_back(c);
  ASSERT_TRUE(io::writeRawVolume(v, dir.file("vol.json")));
  const auto r = test::runCli("info " + dir.file("vol.json") + " --bins 4");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(r.output.find("dims: 3 x 2 x 2"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("range [0, 10]"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("sanitised 1 NaN"), std::string::npos) << r.output;
  int bins = 0;
  EXPECT_EQ(histogramTotal(r.output, &bins), 12u);
  EXPECT_EQ(bins, 4);
  EXPECT_EQ(test::runCli("info " + dir.file("missing.vti")).exitCode, 2);
}

}  // namespace
}  // namespace peakcast
