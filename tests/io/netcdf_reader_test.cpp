// Tests of the classic NetCDF reader (src/io/netcdf_reader.cpp) on hand-made files
// (netcdf_test_writer.h): header, every numeric type, CDF-2 offsets, record variables
// (interleaved and alone), missing-value attributes and packing, and malformed files.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "io/netcdf_reader.h"
#include "io/netcdf_test_writer.h"
#include "test_util.h"

namespace peakcast::io::netcdf {
namespace {

namespace nc = peakcast::test::nc;
using peakcast::test::TempDir;

bool contains(const std::string& s, const std::string& needle) { return s.find(needle) != std::string::npos; }

std::vector<double> iota(std::size_t n, double start = 0.0, double step = 1.0) {
  std::vector<double> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = start + step * double(i);
  return v;
}

TEST(NetcdfReader, ReadsHeaderAndEveryType) {
  TempDir dir;
  const std::string path = dir.file("a.nc");
  const std::vector<nc::Dim> dims{{"z", 2}, {"y", 3}, {"x", 4}};
  std::vector<nc::Var> vars;
  int type = 1;
  for (const char* name : {"b", "s", "i", "f", "d"}) {
    const int t = type == 2 ? 3 : type;  // 1, 3, 4, 5, 6 (no char)
    vars.push_back({name, {0, 1, 2}, t, iota(24, -5.0), {{"units", 2, "K", {}}}});
    type = t + 1;
  }
  vars.push_back({"x", {2}, 6, iota(4, 0.5, 1.0), {{"units", 2, "degrees_east", {}}}});
  nc::write(path, nc::build(dims, vars, 0, 1, {{"history", 2, "made by a test", {}}}));
  Expected<File> f = readHeader(path);
  ASSERT_TRUE(f) << f.status().message();
  EXPECT_EQ(f->version, 1);
  ASSERT_EQ(f->dims.size(), 3u);
  EXPECT_EQ(f->dims[2].name, "x");
  EXPECT_EQ(f->dims[2].length, 4u);
  ASSERT_EQ(f->attributes.size(), 1u);
  EXPECT_EQ(f->attributes[0].text, "made by a test");
  ASSERT_EQ(f->variables.size(), 6u);
  EXPECT_EQ(f->variableList(), "b, s, i, f, d, x");
  for (const char* name : {"b", "s", "i", "f", "d"}) {
    const Variable* v = f->find(name);
    ASSERT_NE(v, nullptr) << name;
    EXPECT_EQ(f->shape(*v), (std::vector<std::uint64_t>{2, 3, 4}));
    ASSERT_NE(v->attribute("units"), nullptr);
    EXPECT_EQ(v->attribute("units")->text, "K");
    Expected<std::vector<double>> values = readValues(*f, *v);
    ASSERT_TRUE(values) << values.status().message();
    EXPECT_EQ(*values, iota(24, -5.0)) << name;
  }
  EXPECT_EQ(*readValues(*f, *f->find("x")), iota(4, 0.5));
}

TEST(NetcdfReader, Cdf2UsesSixtyFourBitOffsets) {
  TempDir dir;
  const std::string path = dir.file("b.nc");
  nc::write(path, nc::build({{"x", 3}, {"y", 2}}, {{"v", {1, 0}, 6, {1.5, -2.5, 3.5, 4.5, 5.5, 6.5}, {}}}, 0, 2));
  Expected<File> f = readHeader(path);
  ASSERT_TRUE(f) << f.status().message();
  EXPECT_EQ(f->version, 2);
  EXPECT_EQ(*readValues(*f, f->variables[0]), (std::vector<double>{1.5, -2.5, 3.5, 4.5, 5.5, 6.5}));
}

TEST(NetcdfReader, RecordVariablesInterleavedAndAlone) {
  TempDir dir;
  // Two record variables: records interleave, each slab padded to 4 bytes.
  const std::string two = dir.file("two.nc");
  nc::write(two, nc::build({{"time", 0}, {"x", 3}},
                           {{"a", {0, 1}, 3, iota(9, 1.0), {}}, {"c", {1}, 5, {7, 8, 9}, {}}, {"b", {0, 1}, 1, iota(9, -4.0), {}}},
                           3));
  Expected<File> f = readHeader(two);
  ASSERT_TRUE(f) << f.status().message();
  EXPECT_EQ(f->numRecords, 3u);
  EXPECT_TRUE(f->dims[0].isRecord);
  EXPECT_EQ(f->dims[0].length, 3u);
  EXPECT_EQ(*readValues(*f, *f->find("a")), iota(9, 1.0));
  EXPECT_EQ(*readValues(*f, *f->find("b")), iota(9, -4.0));
  EXPECT_EQ(*readValues(*f, *f->find("c")), (std::vector<double>{7, 8, 9}));
  // One record variable of bytes: records are not padded.
  const std::string one = dir.file("one.nc");
  nc::write(one, nc::build({{"time", 0}, {"x", 3}}, {{"b", {0, 1}, 1, iota(6, 10.0), {}}}, 2));
  Expected<File> g = readHeader(one);
  ASSERT_TRUE(g) << g.status().message();
  EXPECT_EQ(g->recordSize, 3u);
  EXPECT_EQ(*readValues(*g, g->variables[0]), iota(6, 10.0));
}

TEST(NetcdfReader, MissingValuesBecomeNanAndPackingIsApplied) {
  TempDir dir;
  const std::string path = dir.file("m.nc");
  std::vector<nc::Var> vars{
      {"t", {0}, 5, {1.0, -1e10, 3.0, 9e9, 5.0, -7.0}, {{"missing_value", 5, "", {-1e10}}, {"_FillValue", 6, "", {9e9}}}},
      {"p", {0}, 3, {0, 10, 20, -32767, 40, 50}, {{"_FillValue", 3, "", {-32767}}, {"scale_factor", 6, "", {0.5}},
                                                  {"add_offset", 6, "", {100.0}}}},
      {"r", {0}, 6, {-2, -1, 0, 1, 2, 3}, {{"valid_range", 6, "", {-1, 2}}}}};
  nc::write(path, nc::build({{"n", 6}}, vars));
  Expected<File> f = readHeader(path);
  ASSERT_TRUE(f) << f.status().message();
  std::uint64_t missing = 0;
  auto t = readPhysicalValues(*f, *f->find("t"), &missing);
  ASSERT_TRUE(t);
  EXPECT_EQ(missing, 2u);  // the double _FillValue 9e9 compares as the float it was stored as
  EXPECT_TRUE(std::isnan((*t)[1]) && std::isnan((*t)[3]));
  EXPECT_EQ((*t)[5], -7.0);
  auto p = readPhysicalValues(*f, *f->find("p"), &missing);
  EXPECT_EQ(missing, 1u);
  EXPECT_EQ((*p)[1], 105.0);
  EXPECT_TRUE(std::isnan((*p)[3]));
  auto r = readPhysicalValues(*f, *f->find("r"), &missing);
  EXPECT_EQ(missing, 2u);
  EXPECT_TRUE(std::isnan((*r)[0]) && std::isnan((*r)[5]));
  EXPECT_EQ((*r)[4], 2.0);
}

TEST(NetcdfReader, MalformedFilesAreBadInputNamingTheFile) {
  TempDir dir;
  auto fails = [&](const std::string& path, const std::string& needle) {
    Expected<File> f = readHeader(path);
    ASSERT_FALSE(f) << path;
    EXPECT_EQ(f.status().code(), ErrorCode::kBadInput);
    EXPECT_TRUE(contains(f.status().message(), path)) << f.status().message();
    EXPECT_TRUE(contains(f.status().message(), needle)) << f.status().message();
  };
  fails(dir.file("none.nc"), "no such file");
  peakcast::test::writeText(dir.file("text.nc"), "hello, world");
  fails(dir.file("text.nc"), "not a NetCDF file");
  peakcast::test::writeText(dir.file("h5.nc"), std::string("\x89HDF\r\n\x1a\n", 8));
  fails(dir.file("h5.nc"), "NetCDF-4 (HDF5)");
  peakcast::test::writeText(dir.file("cdf5.nc"), std::string("CDF\x05\0\0\0\0", 8));
  fails(dir.file("cdf5.nc"), "CDF-5");

  const auto good = nc::build({{"z", 2}, {"y", 3}, {"x", 4}}, {{"v", {0, 1, 2}, 5, iota(24), {{"units", 2, "K", {}}}}});
  // Truncated inside the data: the variable and both byte counts are named.
  nc::write(dir.file("short.nc"), std::vector<unsigned char>(good.begin(), good.end() - 5));
  fails(dir.file("short.nc"), "variable 'v' needs bytes up to");
  // Truncated inside the header.
  nc::write(dir.file("header.nc"), std::vector<unsigned char>(good.begin(), good.begin() + 30));
  fails(dir.file("header.nc"), "truncated?");
  // An absurd list length is refused before any allocation.
  auto huge = good;
  huge[8] = 0, huge[9] = 0, huge[10] = 0, huge[11] = 0x0A;  // dimension tag stays
  huge[12] = 0x7F;                                          // 2^30-ish dimensions
  nc::write(dir.file("huge.nc"), huge);
  fails(dir.file("huge.nc"), "not plausible");
}

}  // namespace
}  // namespace peakcast::io::netcdf
