// Tests of the converters (src/io/convert.h) and `peakcast convert` on small hand-made inputs:
// NetCDF (netcdf_test_writer.h), NIfTI-1 (header bytes written here), VTK unstructured grids
// (built with VTK): values, axes, NaN + mask, vorticity, flip-z, round trips through raw+JSON
// and .vti bit for bit, and malformed inputs (exit 2, the file and field named, nothing
// written).
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include <vtkCellType.h>
#include <vtkDoubleArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLUnstructuredGridWriter.h>

#include "io/convert.h"
#include "core/json_reader.h"
#include "io/netcdf_test_writer.h"
#include "io/sha256.h"
#include "io/volume_io.h"
#include "test_util.h"

namespace peakcast::io {
namespace {

namespace fs = std::filesystem;
namespace nc = peakcast::test::nc;
using peakcast::test::runCli;
using peakcast::test::TempDir;

bool contains(const std::string& s, const std::string& needle) { return s.find(needle) != std::string::npos; }

std::uint32_t bits(float f) { return std::bit_cast<std::uint32_t>(f); }

std::vector<float> readFloats(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<float> out(bytes.size() / 4);
  std::memcpy(out.data(), bytes.data(), out.size() * 4);
  return out;
}

constexpr float kMiss = -1e10f;

/// A 4 (x) × 3 (y) × 2 (z) NetCDF file with TEMP, SALT (land where x = 0 and y = 0) and a
/// 1-D coordinate per axis, z uneven.
std::string writeOcean(const TempDir& dir, const std::string& name = "ocean.cdf") {
  std::vector<double> t(24), s(24);
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 4; ++i) {
        const int at = i + 4 * (j + 3 * k);
        const bool land = i == 0 && j == 0;
        t[at] = land ? kMiss : 20.0 - 10.0 * k + 0.5 * i + 0.25 * j;
        s[at] = land ? kMiss : 34.0 + 0.1 * at;
      }
  const std::vector<nc::Att> miss{{"missing_value", 5, "", {kMiss}}, {"_FillValue", 5, "", {kMiss}},
                                  {"units", 2, "DEG C", {}}};
  const std::vector<nc::Var> vars{
      {"LON", {2}, 6, {20.5, 21.5, 22.5, 23.5}, {{"units", 2, "degrees_east", {}}}},
      {"LAT", {1}, 6, {-1.0, 0.0, 1.0}, {}},
      {"DEPTH", {0}, 6, {0.0, 10.0}, {{"positive", 2, "down", {}}}},
      {"TEMP", {0, 1, 2}, 5, t, miss},
      {"SALT", {0, 1, 2}, 5, s, miss},
      {"FLAT", {1, 2}, 5, std::vector<double>(12, 1.0), {}},
      {"ODD", {0, 2, 1}, 5, std::vector<double>(24, 2.0), {}}};
  const std::string path = dir.file(name);
  nc::write(path, nc::build({{"DEPTH", 2}, {"LAT", 3}, {"LON", 4}}, vars));
  return path;
}

TEST(ConvertNetcdf, ChannelsAxesNanAndMask) {
  TempDir dir;
  const std::string path = writeOcean(dir);
  ConvertOptions o;
  o.fields = {"TEMP", "SALT"};
  Expected<Converted> c = convertSource(path, o);
  ASSERT_TRUE(c) << c.status().message();
  const Volume& v = c->volume;
  EXPECT_EQ(v.dims, glm::ivec3(4, 3, 2));  // x = the last NetCDF dimension
  EXPECT_EQ(v.spacing, glm::dvec3(1.0));
  ASSERT_EQ(v.channels.size(), 3u);
  EXPECT_EQ(v.channels[2].name, "mask");
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 4; ++i) {
        const int at = i + 4 * (j + 3 * k);
        if (i == 0 && j == 0) {
          EXPECT_TRUE(std::isnan(v.channels[0].data[at]));
          EXPECT_TRUE(std::isnan(v.channels[1].data[at]));
          EXPECT_EQ(v.channels[2].data[at], 0.0f);
        } else {
          EXPECT_EQ(v.channels[0].data[at], float(20.0 - 10.0 * k + 0.5 * i + 0.25 * j));
          EXPECT_EQ(v.channels[2].data[at], 1.0f);
        }
      }
  EXPECT_EQ(v.channels[0].lo, 10.25);  // over the finite values only
  EXPECT_EQ(v.channels[0].hi, 22.0);
  const Json& p = c->provenance;
  EXPECT_EQ(p["mask"]["masked_nodes"], 2);
  EXPECT_EQ(p["fields"][0]["missing"], 2);
  EXPECT_EQ(p["fields"][0]["units"], "DEG C");
  EXPECT_EQ(p["axes"][0]["dimension"], "LON");
  EXPECT_EQ(p["axes"][0]["even"], true);
  EXPECT_EQ(p["axes"][0]["step"], 1.0);
  EXPECT_EQ(p["axes"][2]["positive"], "down");
  EXPECT_EQ(p["axes"][2]["last"], 10.0);

  // Default fields: every variable with three dimensions of length > 1, in file order; here
  // ODD's dims differ, which is an error, not a silent choice.
  Expected<Converted> all = convertSource(path, {});
  ASSERT_FALSE(all);
  EXPECT_TRUE(contains(all.status().message(), "variable 'ODD' has dims")) << all.status().message();
}

TEST(ConvertNetcdf, FlipZReversesSlices) {
  TempDir dir;
  ConvertOptions o;
  o.fields = {"TEMP"};
  Expected<Converted> a = convertSource(writeOcean(dir), o);
  o.flipZ = true;
  Expected<Converted> b = convertSource(writeOcean(dir), o);
  ASSERT_TRUE(a && b);
  for (int k = 0; k < 2; ++k)
    for (int n = 0; n < 12; ++n)
      EXPECT_EQ(bits(b->volume.channels[0].data[n + 12 * k]), bits(a->volume.channels[0].data[n + 12 * (1 - k)]));
  EXPECT_EQ(b->provenance["flip_z"], true);
}

TEST(ConvertNetcdf, BadFieldsAreNamed) {
  TempDir dir;
  const std::string path = writeOcean(dir);
  auto fails = [&](std::vector<std::string> fields, const std::string& needle) {
    ConvertOptions o;
    o.fields = std::move(fields);
    Expected<Converted> c = convertSource(path, o);
    ASSERT_FALSE(c);
    EXPECT_EQ(c.status().code(), ErrorCode::kBadInput);
    EXPECT_TRUE(contains(c.status().message(), path)) << c.status().message();
    EXPECT_TRUE(contains(c.status().message(), needle)) << c.status().message();
  };
  fails({"TEMP", "NOPE"}, "variable 'NOPE' not found; the file has: LON, LAT, DEPTH, TEMP, SALT, FLAT, ODD");
  fails({"FLAT"}, "variable 'FLAT' has dims (LAT 3, LON 4); a volume needs exactly three");
  fails({"TEMP", "ODD"}, "variable 'ODD' has dims (DEPTH 2, LON 4, LAT 3), but 'TEMP' has (DEPTH 2, LAT 3, LON 4)");
  ConvertOptions o;
  o.fields = {"TEMP"};
  o.expectDims = glm::ivec3(360, 180, 20);
  Expected<Converted> c = convertSource(path, o);
  ASSERT_FALSE(c);
  EXPECT_TRUE(contains(c.status().message(), "dims 4×3×2 do not match the expected 360×180×20")) << c.status().message();
}

// ---- NIfTI ----------------------------------------------------------------------------

template <class T>
void put(std::vector<unsigned char>& b, std::size_t at, T v) {
  std::memcpy(b.data() + at, &v, sizeof(T));
}

/// A little-endian single-file NIfTI-1 with dims d (dim[4] = t), given datatype and raw data.
std::vector<unsigned char> nifti(glm::ivec3 d, int t, short datatype, short bitpix, const std::vector<unsigned char>& data,
                                 float slope = 0.0f, float inter = 0.0f) {
  std::vector<unsigned char> b(352, 0);
  put<int>(b, 0, 348);
  put<short>(b, 40, short(t > 1 ? 4 : 3));
  put<short>(b, 42, short(d.x));
  put<short>(b, 44, short(d.y));
  put<short>(b, 46, short(d.z));
  put<short>(b, 48, short(t));
  put<short>(b, 50, 1);
  put<short>(b, 52, 1);
  put<short>(b, 54, 1);
  put<short>(b, 70, datatype);
  put<short>(b, 72, bitpix);
  put<float>(b, 76, 1.0f);
  put<float>(b, 80, 0.5f);
  put<float>(b, 84, 2.0f);
  put<float>(b, 88, 1.5f);
  put<float>(b, 108, 352.0f);
  put<float>(b, 112, slope);
  put<float>(b, 116, inter);
  std::memcpy(b.data() + 344, "n+1\0", 4);
  b.insert(b.end(), data.begin(), data.end());
  return b;
}

void writeBytes(const std::string& path, const std::vector<unsigned char>& b) {
  std::ofstream f(path, std::ios::binary);
  f.write(reinterpret_cast<const char*>(b.data()), std::streamsize(b.size()));
}

TEST(ConvertNifti, ValuesSpacingScalingAndNan) {
  TempDir dir;
  const glm::ivec3 d(3, 4, 5);
  std::vector<unsigned char> raw(60 * 2);
  for (int n = 0; n < 60; ++n) put<std::int16_t>(raw, std::size_t(2 * n), std::int16_t(n * 7 - 100));
  writeBytes(dir.file("s.nii"), nifti(d, 1, 4, 16, raw, 0.5f, 10.0f));
  Expected<Converted> c = convertSource(dir.file("s.nii"), {});
  ASSERT_TRUE(c) << c.status().message();
  EXPECT_EQ(c->volume.dims, d);
  EXPECT_EQ(c->volume.spacing, glm::dvec3(0.5, 2.0, 1.5));
  ASSERT_EQ(c->volume.channels.size(), 1u);
  for (int n = 0; n < 60; ++n) EXPECT_EQ(c->volume.channels[0].data[n], float((n * 7 - 100) * 0.5 + 10.0));
  EXPECT_EQ(c->provenance["fields"][0]["scaling_applied"], true);
  EXPECT_EQ(c->provenance["fields"][0]["nifti_datatype"], "int16");

  std::vector<unsigned char> f(60 * 4);
  for (int n = 0; n < 60; ++n) put<float>(f, std::size_t(4 * n), n == 7 ? std::numeric_limits<float>::quiet_NaN() : float(n));
  writeBytes(dir.file("f.nii"), nifti(d, 1, 16, 32, f));
  Expected<Converted> g = convertSource(dir.file("f.nii"), {});
  ASSERT_TRUE(g) << g.status().message();
  ASSERT_EQ(g->volume.channels.size(), 2u);  // value + mask
  EXPECT_TRUE(std::isnan(g->volume.channels[0].data[7]));
  EXPECT_EQ(g->volume.channels[1].data[7], 0.0f);
  EXPECT_EQ(g->volume.channels[1].data[8], 1.0f);
  EXPECT_EQ(g->volume.channels[0].hi, 59.0);
}

// qfac = −1 (pixdim[0]): VTK's reader reverses the slice order, so node z holds the file's
// slice N_k − 1 − z, and the provenance says so (it used to claim z = NIfTI k).
TEST(ConvertNifti, QfacMinusOneIsStatedInTheProvenance) {
  TempDir dir;
  const glm::ivec3 d(3, 4, 5);
  std::vector<unsigned char> f(60 * 4);
  for (int n = 0; n < 60; ++n) put<float>(f, std::size_t(4 * n), float(n));
  std::vector<unsigned char> bytes = nifti(d, 1, 16, 32, f);
  put<float>(bytes, 76, -1.0f);  // pixdim[0] = qfac
  put<short>(bytes, 252, 1);     // qform_code: scanner
  writeBytes(dir.file("q.nii"), bytes);
  Expected<Converted> c = convertSource(dir.file("q.nii"), {});
  ASSERT_TRUE(c) << c.status().message();
  EXPECT_EQ(c->provenance["qfac"], -1.0);
  const std::vector<float>& v = c->volume.channels[0].data;
  const bool reversed = v[0] == float(4 * 12);  // node (0, 0, 0) holds file slice k = 4
  EXPECT_TRUE(reversed) << "node (0,0,0) = " << v[0];
  const std::string axes = c->provenance["axes"].get<std::string>();
  EXPECT_NE(axes.find(reversed ? "N_k − 1 − k" : "NIfTI i, j, k"), std::string::npos) << axes;
  // qfac = 1: the file's order, said as such.
  put<float>(bytes, 76, 1.0f);
  writeBytes(dir.file("p.nii"), bytes);
  Expected<Converted> p = convertSource(dir.file("p.nii"), {});
  ASSERT_TRUE(p) << p.status().message();
  EXPECT_EQ(p->volume.channels[0].data[0], 0.0f);
  EXPECT_NE(p->provenance["axes"].get<std::string>().find("NIfTI i, j, k"), std::string::npos);
}

// The sform (else the qform) places the grid in scanner mm (#20 item 6). qfac −1 with an
// identity quaternion: NIfTI slice k sits at z = −k·dz, so the world box spans z ∈ [−4·1.5, 0]
// and node z = 0 holds slice 4. An sform whose first axis steps down world y and whose second
// steps along world x loads reordered and flipped: node (x, y, z) holds file voxel
// (i = N_i − 1 − y, j = x, k = z), in the box the sform gives. An oblique sform is refused.
TEST(ConvertNifti, SformAndQformPlaceTheGridWhereTheScannerPutIt) {
  TempDir dir;
  const glm::ivec3 d(3, 4, 5);
  std::vector<unsigned char> f(60 * 4);
  for (int n = 0; n < 60; ++n) put<float>(f, std::size_t(4 * n), float(n));  // voxel (i, j, k) = i + 3j + 12k
  std::vector<unsigned char> q = nifti(d, 1, 16, 32, f);
  put<float>(q, 76, -1.0f);  // qfac
  put<short>(q, 252, 1);     // qform_code: scanner
  writeBytes(dir.file("q.nii"), q);
  Expected<Converted> c = convertSource(dir.file("q.nii"), {});
  ASSERT_TRUE(c) << c.status().message();
  EXPECT_EQ(c->provenance["orientation_applied"], "qform");
  EXPECT_EQ(c->volume.dims, glm::ivec3(3, 4, 5));
  EXPECT_NEAR(c->volume.boxLo().z, -6.0, 1e-12);
  EXPECT_NEAR(c->volume.boxHi().z, 0.0, 1e-12);
  EXPECT_EQ(c->volume.channels[0].data[0], float(4 * 12));

  std::vector<unsigned char> s = nifti(d, 1, 16, 32, f);
  put<short>(s, 254, 2);  // sform_code: aligned
  const float srow[3][4] = {{0, 2.0f, 0, 10}, {-0.5f, 0, 0, 20}, {0, 0, 1.5f, 30}};
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 4; ++k) put<float>(s, std::size_t(280 + 16 * r + 4 * k), srow[r][k]);
  writeBytes(dir.file("s.nii"), s);
  Expected<Converted> p = convertSource(dir.file("s.nii"), {});
  ASSERT_TRUE(p) << p.status().message();
  const Volume& v = p->volume;
  EXPECT_EQ(p->provenance["orientation_applied"], "sform");
  EXPECT_EQ(v.dims, glm::ivec3(4, 3, 5));  // world x = file j (4), world y = file i (3)
  EXPECT_EQ(v.spacing, glm::dvec3(2.0, 0.5, 1.5));
  EXPECT_NEAR(v.boxLo().x, 10.0, 1e-12);
  EXPECT_NEAR(v.boxLo().y, 20.0 - 0.5 * 2, 1e-12);  // i runs down y from 20
  EXPECT_NEAR(v.boxLo().z, 30.0, 1e-12);
  for (int z = 0; z < 5; ++z)
    for (int y = 0; y < 3; ++y)
      for (int x = 0; x < 4; ++x) {
        const int i = 2 - y, j = x, k = z;
        ASSERT_EQ(v.channels[0].data[std::size_t(x + 4 * (y + 3 * z))], float(i + 3 * j + 12 * k)) << x << y << z;
      }
  EXPECT_NE(v.orientation.find("permute"), std::string::npos) << v.orientation;

  put<float>(s, 280, 0.3f);  // srow_x[0]: file axis i now also steps along world x
  writeBytes(dir.file("o.nii"), s);
  Expected<Converted> o = convertSource(dir.file("o.nii"), {});
  ASSERT_FALSE(o);
  EXPECT_EQ(o.status().code(), ErrorCode::kBadInput);
  EXPECT_NE(o.status().message().find("o.nii"), std::string::npos) << o.status().message();
  EXPECT_NE(o.status().message().find("sform"), std::string::npos) << o.status().message();
}

TEST(ConvertNifti, MalformedFilesAreBadInput) {
  TempDir dir;
  const glm::ivec3 d(3, 4, 5);
  const std::vector<unsigned char> data(60, 9);
  auto fails = [&](const std::string& name, const std::vector<unsigned char>& bytes, const std::string& needle) {
    writeBytes(dir.file(name), bytes);
    Expected<Converted> c = convertSource(dir.file(name), {});
    ASSERT_FALSE(c) << name;
    EXPECT_EQ(c.status().code(), ErrorCode::kBadInput);
    EXPECT_TRUE(contains(c.status().message(), dir.file(name))) << c.status().message();
    EXPECT_TRUE(contains(c.status().message(), needle)) << c.status().message();
  };
  auto full = nifti(d, 1, 2, 8, data);
  fails("short.nii", std::vector<unsigned char>(full.begin(), full.end() - 10), "truncated");
  fails("series.nii", nifti(d, 2, 2, 8, std::vector<unsigned char>(120, 1)), "dim[4] = 2: a series of volumes");
  auto bad = full;
  put<int>(bad, 0, 123);  // sizeof_hdr
  std::memcpy(bad.data() + 344, "xyz\0", 4);
  fails("bad.nii", bad, "not a NIfTI-1 file");
}

// ---- VTU ------------------------------------------------------------------------------

/// Hexahedra on the lattice x = 0, 0.25, …, 2 (9 nodes), y, z = 0, 0.25, …, 1 (5), without the
/// cells with 0.5 < x < 1 (a hole). t = 1 + x + 2y + 3z, uvw = (−y, x, 0) (curl = (0, 0, 2)),
/// ab = 2 components.
std::string writeGrid(const TempDir& dir) {
  const int nx = 9, ny = 5, nz = 5;
  vtkNew<vtkPoints> points;
  vtkNew<vtkDoubleArray> t, uvw, ab;
  t->SetName("t");
  uvw->SetName("uvw");
  uvw->SetNumberOfComponents(3);
  ab->SetName("ab");
  ab->SetNumberOfComponents(2);
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const double x = 0.25 * i, y = 0.25 * j, z = 0.25 * k;
        points->InsertNextPoint(x, y, z);
        t->InsertNextValue(1.0 + x + 2.0 * y + 3.0 * z);
        uvw->InsertNextTuple3(-y, x, 0.0);
        ab->InsertNextTuple2(x, y);
      }
  vtkNew<vtkUnstructuredGrid> grid;
  grid->SetPoints(points);
  auto id = [&](int i, int j, int k) { return vtkIdType(i + nx * (j + ny * k)); };
  for (int k = 0; k + 1 < nz; ++k)
    for (int j = 0; j + 1 < ny; ++j)
      for (int i = 0; i + 1 < nx; ++i) {
        if (i == 2 || i == 3) continue;  // the hole
        vtkIdType c[8] = {id(i, j, k),         id(i + 1, j, k),         id(i + 1, j + 1, k),     id(i, j + 1, k),
                          id(i, j, k + 1),     id(i + 1, j, k + 1),     id(i + 1, j + 1, k + 1), id(i, j + 1, k + 1)};
        grid->InsertNextCell(VTK_HEXAHEDRON, 8, c);
      }
  grid->GetPointData()->AddArray(t);
  grid->GetPointData()->AddArray(uvw);
  grid->GetPointData()->AddArray(ab);
  vtkNew<vtkXMLUnstructuredGridWriter> w;
  const std::string path = dir.file("grid.vtu");
  w->SetFileName(path.c_str());
  w->SetInputData(grid);
  w->Write();
  return path;
}

TEST(ConvertVtu, ResamplesKeepsTheMaskAndDerivesVorticity) {
  TempDir dir;
  ConvertOptions o;
  o.fields = {"t"};
  o.vorticityOf = "uvw";
  o.resampleDims = glm::ivec3(17, 5, 5);
  Expected<Converted> c = convertSource(writeGrid(dir), o);
  ASSERT_TRUE(c) << c.status().message();
  const Volume& v = c->volume;
  EXPECT_EQ(v.dims, glm::ivec3(17, 5, 5));
  ASSERT_EQ(v.channels.size(), 3u);
  EXPECT_EQ(v.channels[0].name, "t");
  EXPECT_EQ(v.channels[1].name, "vorticity");
  EXPECT_EQ(v.channels[2].name, "mask");
  int invalid = 0;
  for (int k = 0; k < 5; ++k)
    for (int j = 0; j < 5; ++j)
      for (int i = 0; i < 17; ++i) {
        const int at = i + 17 * (j + 5 * k);
        const glm::dvec3 p = v.origin + glm::dvec3(i, j, k) * v.spacing;
        // Inside the hole no cell holds the node; on its two faces VTK's point location may go
        // either way (the bounds are shrunk by a relative 1e-6); elsewhere a cell holds it.
        const bool inHole = p.x > 0.51 && p.x < 0.99;
        const bool onFace = std::abs(p.x - 0.5) < 0.01 || std::abs(p.x - 1.0) < 0.01;
        if (!onFace) EXPECT_EQ(v.channels[2].data[at], inHole ? 0.0f : 1.0f) << i << " " << j << " " << k;
        if (v.channels[2].data[at] == 0.0f) {
          ++invalid;
          EXPECT_TRUE(std::isnan(v.channels[0].data[at]));
          EXPECT_TRUE(std::isnan(v.channels[1].data[at]));
        } else {
          EXPECT_NEAR(v.channels[0].data[at], 1.0 + p.x + 2.0 * p.y + 3.0 * p.z, 1e-5);
          EXPECT_NEAR(v.channels[1].data[at], 2.0, 1e-4);  // one-sided beside the hole: still exact
        }
      }
  EXPECT_GE(invalid, 3 * 25);
  EXPECT_LE(invalid, 5 * 25);
  EXPECT_EQ(c->provenance["mask"]["masked_nodes"], invalid);
}

TEST(ConvertVtu, BadArraysAreNamed) {
  TempDir dir;
  const std::string path = writeGrid(dir);
  auto fails = [&](ConvertOptions o, const std::string& needle) {
    Expected<Converted> c = convertSource(path, o);
    ASSERT_FALSE(c);
    EXPECT_EQ(c.status().code(), ErrorCode::kBadInput);
    EXPECT_TRUE(contains(c.status().message(), path)) << c.status().message();
    EXPECT_TRUE(contains(c.status().message(), needle)) << c.status().message();
  };
  ConvertOptions o;
  o.fields = {"temperature"};
  fails(o, "point array 'temperature' not found; point arrays: t (1), uvw (3), ab (2)");
  o.fields = {"uvw"};
  fails(o, "point array 'uvw' has 3 components");
  o.fields = {"t"};
  o.vorticityOf = "ab";
  fails(o, "point array 'ab' (--vorticity-of) has 2 components, a velocity needs 3");
  o.vorticityOf.clear();
  o.resampleDims = glm::ivec3(1, 5, 5);
  fails(o, "resample dims[0] = 1");
  // A truncated file.
  const std::string text = peakcast::test::readText(path);
  peakcast::test::writeText(dir.file("cut.vtu"), text.substr(0, text.size() / 2));
  Expected<Converted> c = convertSource(dir.file("cut.vtu"), {});
  ASSERT_FALSE(c);
  EXPECT_EQ(c.status().code(), ErrorCode::kBadInput);
  EXPECT_TRUE(contains(c.status().message(), dir.file("cut.vtu"))) << c.status().message();
}

// ---- peakcast convert -------------------------------------------------------------------

TEST(ConvertCli, RawRoundTripIsBitExactWithChecksums) {
  TempDir dir;
  const std::string src = writeOcean(dir);
  fs::create_directory(dir.path() / "out");
  const std::string out = dir.file("out/ocean.json");
  auto r = runCli("convert " + src + " -o " + out +
                  " --fields TEMP,SALT --package ferret-datasets --package-version 7.6.0-5 --licence 'Ferret License'");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  ConvertOptions o;
  o.fields = {"TEMP", "SALT"};
  Expected<Converted> c = convertSource(src, o);
  ASSERT_TRUE(c);
  const Json side = parseJsonFile(out);
  const Json& p = side["provenance"];
  EXPECT_EQ(p["source"]["package"], "ferret-datasets");
  EXPECT_EQ(p["source"]["package_version"], "7.6.0-5");
  EXPECT_EQ(p["source"]["licence"], "Ferret License");
  EXPECT_EQ(p["source"]["sha256"], *sha256File(src));
  EXPECT_EQ(p["channels"], Json({"TEMP", "SALT", "mask"}));
  EXPECT_EQ(p["spacing"], Json({1.0, 1.0, 1.0}));
  ASSERT_EQ(p["outputs"].size(), 3u);
  for (const Json& o : p["outputs"])
    EXPECT_EQ(o["sha256"], *sha256File(dir.file("out/" + o["file"].get<std::string>()))) << o;
  // The files hold the converted values bit for bit, NaN included ...
  for (std::size_t ch = 0; ch < 3; ++ch) {
    const std::vector<float> f = readFloats(dir.file("out/ocean." + c->volume.channels[ch].name + ".raw"));
    ASSERT_EQ(f.size(), 24u);
    for (std::size_t n = 0; n < 24; ++n) EXPECT_EQ(bits(f[n]), bits(c->volume.channels[ch].data[n]));
  }
  // ... and read back through the renderer's loader, NaN becomes lo (§1.2), counted.
  Expected<Volume> back = readVolume(out, {}, "test");
  ASSERT_TRUE(back) << back.status().message();
  EXPECT_EQ(back->channels[0].sanitized.nan, 2u);
  EXPECT_EQ(back->channels[2].sanitized.total(), 0u);
  for (std::size_t n = 0; n < 24; ++n) {
    const float want = c->volume.channels[0].data[n];
    EXPECT_EQ(bits(back->channels[0].data[n]), bits(std::isnan(want) ? float(back->channels[0].lo) : want));
  }
}

TEST(ConvertCli, VtiRoundTripIsBitExact) {
  TempDir dir;
  const std::string src = writeOcean(dir);
  const std::string out = dir.file("ocean.vti");
  auto r = runCli("convert " + src + " -o " + out + " --fields TEMP,SALT -q");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_TRUE(r.output.empty()) << r.output;
  const Json p = parseJsonFile(dir.file("ocean.provenance.json"));
  EXPECT_EQ(p["outputs"][0]["sha256"], *sha256File(out));
  ConvertOptions o;
  o.fields = {"TEMP", "SALT"};
  Expected<Converted> c = convertSource(src, o);
  Expected<Volume> back = readVolume(out, {}, "test");
  ASSERT_TRUE(back) << back.status().message();
  ASSERT_EQ(back->channels.size(), 3u);
  EXPECT_EQ(back->dims, c->volume.dims);
  for (std::size_t ch = 0; ch < 3; ++ch) {
    const Channel& a = c->volume.channels[ch];
    const Channel& b = back->channels[std::size_t(back->findChannel(a.name))];
    for (std::size_t n = 0; n < 24; ++n)
      EXPECT_EQ(bits(b.data[n]), bits(std::isnan(a.data[n]) ? float(b.lo) : a.data[n])) << a.name << " " << n;
  }
}

TEST(ConvertCli, MalformedInputsExitTwoAndWriteNothing) {
  TempDir dir;
  const std::string src = writeOcean(dir, "ocean.cdf");
  const std::string text = peakcast::test::readText(src);
  peakcast::test::writeText(dir.file("cut.cdf"), text.substr(0, text.size() - 40));
  const fs::path out = dir.path() / "out";
  fs::create_directory(out);
  auto expectFail = [&](const std::string& args, const std::vector<std::string>& needles) {
    auto r = runCli("convert " + args);
    EXPECT_EQ(r.exitCode, 2) << args << "\n" << r.output;
    for (const auto& n : needles) EXPECT_TRUE(contains(r.output, n)) << args << "\n" << r.output;
    EXPECT_EQ(peakcast::test::countFiles(out), 0) << args;
  };
  const std::string o = " -o " + (out / "x.json").string();
  // (Each run starts the binary; the library-level cases are in the tests above.)
  expectFail(dir.file("cut.cdf") + o, {dir.file("cut.cdf"), "variable 'ODD' needs bytes up to", "truncated?"});
  expectFail(src + o + " --fields TEMP,PRESSURE", {src, "variable 'PRESSURE' not found"});
  expectFail(src + o + " --fields TEMP,SALT --expect-dims 4,3,3", {src, "do not match the expected 4×3×3"});
  expectFail(src + o + " --expect-dims 4,3", {"--expect-dims '4,3'"});
  expectFail(src + " -o " + (out / "x.raw").string(), {"must be a .json"});
  peakcast::test::writeText(dir.file("data.txt"), "x");
  Expected<Converted> unknown = convertSource(dir.file("data.txt"), {});
  ASSERT_FALSE(unknown);
  EXPECT_TRUE(contains(unknown.status().message(), "unknown source format")) << unknown.status().message();
  EXPECT_TRUE(contains(convertSource(dir.file("nothing.cdf"), {}).status().message(), "no such file"));
}

}  // namespace
}  // namespace peakcast::io
