// Tests of the VTK-backed volume reader (src/io/vtk_reader.cpp): round trips through VTK's
// own writers (.vti, legacy .vtk, .mha) and hand-written NRRD files, channel naming and
// selection, sanitising, and the failure cases (all kBadInput, never a crash).

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <vtkDoubleArray.h>
#include <vtkFloatArray.h>
#include <vtkImageData.h>
#include <vtkMetaImageWriter.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkPolyDataWriter.h>
#include <vtkPoints.h>
#include <vtkShortArray.h>
#include <vtkSmartPointer.h>
#include <vtkStructuredPointsWriter.h>
#include <vtkUnsignedCharArray.h>
#include <vtkXMLImageDataWriter.h>

#include "core/memory_budget.h"
#include "io/volume_io.h"
#include "peakcast/status.h"
#include "peakcast/volume.h"
#include "render/scene_builders.h"
#include "test_util.h"

namespace peakcast::io {
namespace {

using peakcast::test::TempDir;

constexpr int kNx = 5, kNy = 4, kNz = 3;
const glm::dvec3 kSpacing{0.5, 1.25, 2.0};
const glm::dvec3 kOrigin{-1.0, 2.0, 3.5};

/// The test pattern: distinct at every node, 0..234, so it fits uint8.
double pattern(int i, int j, int k) { return i + 10.0 * j + 100.0 * k; }

vtkSmartPointer<vtkImageData> makeImage(int nx = kNx, int ny = kNy, int nz = kNz) {
  auto image = vtkSmartPointer<vtkImageData>::New();
  image->SetDimensions(nx, ny, nz);
  image->SetSpacing(kSpacing.x, kSpacing.y, kSpacing.z);
  image->SetOrigin(kOrigin.x, kOrigin.y, kOrigin.z);
  return image;
}

/// Adds a point-data array of type ArrayT: component c of node (i,j,k) is f(i,j,k,c).
template <class ArrayT>
ArrayT* addArray(vtkImageData* image, const char* name, int components,
                 const std::function<double(int, int, int, int)>& f) {
  int dims[3];
  image->GetDimensions(dims);
  vtkNew<ArrayT> array;
  if (name != nullptr) array->SetName(name);
  array->SetNumberOfComponents(components);
  array->SetNumberOfTuples(vtkIdType(dims[0]) * dims[1] * dims[2]);
  vtkIdType t = 0;
  for (int k = 0; k < dims[2]; ++k)
    for (int j = 0; j < dims[1]; ++j)
      for (int i = 0; i < dims[0]; ++i, ++t)
        for (int c = 0; c < components; ++c) array->SetComponent(t, c, f(i, j, k, c));
  image->GetPointData()->AddArray(array);
  return array.GetPointer();
}

void addPatternArrays(vtkImageData* image) {
  addArray<vtkUnsignedCharArray>(image, "u8", 1,
                                 [](int i, int j, int k, int) { return pattern(i, j, k); });
  addArray<vtkShortArray>(image, "i16", 1,
                          [](int i, int j, int k, int) { return -3.0 * pattern(i, j, k); });
  addArray<vtkFloatArray>(image, "f32", 1,
                          [](int i, int j, int k, int) { return 0.25 * pattern(i, j, k) + 0.5; });
}

const Channel& channel(const Volume& v, const std::string& name) {
  int idx = v.findChannel(name);
  EXPECT_GE(idx, 0) << "no channel " << name;
  if (idx < 0) {
    static Channel empty;
    return empty;
  }
  return v.channels[std::size_t(idx)];
}

void expectGeometry(const Volume& v, glm::ivec3 dims, glm::dvec3 spacing, glm::dvec3 origin) {
  EXPECT_EQ(v.dims.x, dims.x);
  EXPECT_EQ(v.dims.y, dims.y);
  EXPECT_EQ(v.dims.z, dims.z);
  for (int a = 0; a < 3; ++a) {
    EXPECT_DOUBLE_EQ(v.spacing[a], spacing[a]) << "axis " << a;
    EXPECT_DOUBLE_EQ(v.origin[a], origin[a]) << "axis " << a;
  }
}

/// Every value of `ch` equals f(i,j,k), x fastest; lo/hi are the extremes.
void expectValues(const Channel& ch, glm::ivec3 dims, const std::function<double(int, int, int)>& f,
                  double lo, double hi) {
  ASSERT_EQ(ch.data.size(), std::size_t(dims.x) * dims.y * dims.z) << ch.name;
  EXPECT_EQ(ch.kind, FieldKind::kGrid);
  std::size_t t = 0;
  int mismatches = 0;
  for (int k = 0; k < dims.z; ++k)
    for (int j = 0; j < dims.y; ++j)
      for (int i = 0; i < dims.x; ++i, ++t) {
        const float want = static_cast<float>(f(i, j, k));
        if (ch.data[t] != want && ++mismatches <= 5) {
          ADD_FAILURE() << ch.name << " at (" << i << "," << j << "," << k << "): got "
                        << ch.data[t] << ", want " << want;
        }
      }
  EXPECT_EQ(mismatches, 0) << ch.name;
  EXPECT_DOUBLE_EQ(ch.lo, lo) << ch.name;
  EXPECT_DOUBLE_EQ(ch.hi, hi) << ch.name;
  EXPECT_EQ(ch.sanitized.total(), 0u) << ch.name;
}

void expectPatternChannels(const Volume& v) {
  const glm::ivec3 d(kNx, kNy, kNz);
  const double top = pattern(kNx - 1, kNy - 1, kNz - 1);  // 234
  expectValues(channel(v, "u8"), d, [](int i, int j, int k) { return pattern(i, j, k); }, 0.0,
               top);
  expectValues(channel(v, "i16"), d, [](int i, int j, int k) { return -3.0 * pattern(i, j, k); },
               -3.0 * top, 0.0);
  expectValues(channel(v, "f32"), d,
               [](int i, int j, int k) { return 0.25 * pattern(i, j, k) + 0.5; }, 0.5,
               0.25 * top + 0.5);
}

void writeVti(vtkImageData* image, const std::string& path, int mode = -1, bool encode = true) {
  vtkNew<vtkXMLImageDataWriter> w;
  w->SetFileName(path.c_str());
  w->SetInputData(image);
  if (mode >= 0) w->SetDataMode(mode);
  w->SetEncodeAppendedData(encode ? 1 : 0);
  ASSERT_EQ(w->Write(), 1) << path;
}

void writeBytes(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(bytes.data(), std::streamsize(bytes.size()));
  ASSERT_TRUE(out.good()) << path;
}

template <class T>
std::string rawBytes(const std::vector<T>& values) {
  // The test machines are little-endian, as the "endian: little" headers below say.
  return std::string(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(T));
}

std::vector<float> patternFloats(float scale, float offset) {
  std::vector<float> values;
  for (int k = 0; k < kNz; ++k)
    for (int j = 0; j < kNy; ++j)
      for (int i = 0; i < kNx; ++i) values.push_back(scale * float(pattern(i, j, k)) + offset);
  return values;
}

// --- round trips ---------------------------------------------------------------------------

TEST(VtkReader, RoundTripVtiAllModes) {
  TempDir dir;
  auto image = makeImage();
  addPatternArrays(image);
  struct Mode {
    const char* name;
    int mode;
    bool encode;
  };
  const Mode modes[] = {{"appended_base64", vtkXMLWriter::Appended, true},
                        {"appended_raw", vtkXMLWriter::Appended, false},
                        {"binary", vtkXMLWriter::Binary, true},
                        {"ascii", vtkXMLWriter::Ascii, true}};
  for (const Mode& m : modes) {
    SCOPED_TRACE(m.name);
    const std::string path = dir.file(std::string("pattern_") + m.name + ".vti");
    writeVti(image, path, m.mode, m.encode);
    auto v = readVtkVolume(path, {}, "scene.json: volume");
    ASSERT_TRUE(v) << v.status().message();
    EXPECT_EQ(v->source, path);
    expectGeometry(*v, {kNx, kNy, kNz}, kSpacing, kOrigin);
    ASSERT_EQ(v->channels.size(), 3u);
    // Channels come in the file's array order.
    EXPECT_EQ(v->channels[0].name, "u8");
    EXPECT_EQ(v->channels[1].name, "i16");
    EXPECT_EQ(v->channels[2].name, "f32");
    expectPatternChannels(*v);
  }
}

TEST(VtkReader, VtiExtentNotAtZeroShiftsOrigin) {
  TempDir dir;
  auto image = vtkSmartPointer<vtkImageData>::New();
  image->SetExtent(2, 6, -1, 2, 3, 5);  // 5×4×3 nodes
  image->SetSpacing(kSpacing.x, kSpacing.y, kSpacing.z);
  image->SetOrigin(kOrigin.x, kOrigin.y, kOrigin.z);
  addArray<vtkFloatArray>(image, "f", 1, [](int i, int j, int k, int) { return pattern(i, j, k); });
  const std::string path = dir.file("shifted.vti");
  writeVti(image, path);
  auto v = readVtkVolume(path, {}, "");
  ASSERT_TRUE(v) << v.status().message();
  const glm::dvec3 first = kOrigin + glm::dvec3(2, -1, 3) * kSpacing;
  expectGeometry(*v, {kNx, kNy, kNz}, kSpacing, first);
  EXPECT_DOUBLE_EQ(v->origin.x, 0.0);
  EXPECT_DOUBLE_EQ(v->origin.y, 0.75);
  EXPECT_DOUBLE_EQ(v->origin.z, 9.5);
  expectValues(channel(*v, "f"), v->dims, [](int i, int j, int k) { return pattern(i, j, k); },
               0.0, 234.0);
}

TEST(VtkReader, RoundTripLegacyBinaryAndAscii) {
  TempDir dir;
  auto image = makeImage();
  addPatternArrays(image);
  image->GetPointData()->SetActiveScalars("i16");
  for (bool binary : {true, false}) {
    SCOPED_TRACE(binary ? "binary" : "ascii");
    const std::string path = dir.file(binary ? "pattern_bin.vtk" : "pattern_ascii.vtk");
    vtkNew<vtkStructuredPointsWriter> w;
    w->SetFileName(path.c_str());
    w->SetInputData(image);
    if (binary) {
      w->SetFileTypeToBinary();
    } else {
      w->SetFileTypeToASCII();
    }
    ASSERT_EQ(w->Write(), 1);
    auto v = readVtkVolume(path, {}, "vol");
    ASSERT_TRUE(v) << v.status().message();
    expectGeometry(*v, {kNx, kNy, kNz}, kSpacing, kOrigin);
    EXPECT_EQ(v->channels.size(), 3u);
    expectPatternChannels(*v);
  }
}

TEST(VtkReader, RoundTripMetaImage) {
  TempDir dir;
  auto image = makeImage();
  addArray<vtkShortArray>(image, "ignored_name", 1,
                          [](int i, int j, int k, int) { return pattern(i, j, k) - 100.0; });
  image->GetPointData()->SetActiveScalars("ignored_name");
  for (bool compress : {false, true}) {
    SCOPED_TRACE(compress ? "compressed" : "raw");
    const std::string path = dir.file(compress ? "pattern_z.mha" : "pattern.mha");
    vtkNew<vtkMetaImageWriter> w;
    w->SetFileName(path.c_str());
    w->SetCompression(compress);
    w->SetInputData(image);
    w->Write();
    ASSERT_TRUE(std::filesystem::exists(path));
    auto v = readVtkVolume(path, {}, "vol");
    ASSERT_TRUE(v) << v.status().message();
    expectGeometry(*v, {kNx, kNy, kNz}, kSpacing, kOrigin);
    ASSERT_EQ(v->channels.size(), 1u);
    // MetaImage stores no array names: the single channel is "value".
    EXPECT_EQ(v->channels[0].name, "value");
    expectValues(v->channels[0], v->dims,
                 [](int i, int j, int k) { return pattern(i, j, k) - 100.0; }, -100.0, 134.0);
  }
}

TEST(VtkReader, RoundTripNrrdHandWritten) {
  TempDir dir;
  const std::string path = dir.file("pattern.nrrd");
  const std::string header = "NRRD0004\ntype: float\ndimension: 3\nsizes: 5 4 3\n"
                             "spacings: 0.5 1.25 2\nencoding: raw\nendian: little\n\n";
  writeBytes(path, header + rawBytes(patternFloats(0.5f, -7.0f)));
  auto v = readVtkVolume(path, {}, "vol");
  ASSERT_TRUE(v) << v.status().message();
  expectGeometry(*v, {kNx, kNy, kNz}, kSpacing, glm::dvec3(0.0));
  ASSERT_EQ(v->channels.size(), 1u);
  EXPECT_EQ(v->channels[0].name, "value");
  expectValues(v->channels[0], v->dims,
               [](int i, int j, int k) { return 0.5 * pattern(i, j, k) - 7.0; }, -7.0, 110.0);
}

TEST(VtkReader, RoundTripNrrdUint8WithSpaceOrigin) {
  TempDir dir;
  const std::string path = dir.file("pattern_u8.NRRD");  // the extension is case-insensitive
  const std::string header =
      "NRRD0004\ntype: uchar\ndimension: 3\nspace dimension: 3\nsizes: 5 4 3\n"
      "space directions: (0.5,0,0) (0,1.25,0) (0,0,2)\nspace origin: (-1,2,3.5)\n"
      "encoding: raw\n\n";
  std::vector<std::uint8_t> bytes;
  for (int k = 0; k < kNz; ++k)
    for (int j = 0; j < kNy; ++j)
      for (int i = 0; i < kNx; ++i) bytes.push_back(std::uint8_t(pattern(i, j, k)));
  writeBytes(path, header + rawBytes(bytes));
  auto v = readVtkVolume(path, {}, "vol");
  ASSERT_TRUE(v) << v.status().message();
  expectGeometry(*v, {kNx, kNy, kNz}, kSpacing, kOrigin);
  ASSERT_EQ(v->channels.size(), 1u);
  expectValues(v->channels[0], v->dims, [](int i, int j, int k) { return pattern(i, j, k); },
               0.0, 234.0);
}

TEST(VtkReader, DetachedNrrdHeader) {
  TempDir dir;
  const std::string path = dir.file("detached.nhdr");
  peakcast::test::writeText(path,
                            "NRRD0004\ntype: short\ndimension: 3\nsizes: 5 4 3\n"
                            "spacings: 0.5 1.25 2\nencoding: raw\nendian: little\n"
                            "data file: detached.raw\n");
  std::vector<std::int16_t> values;
  for (int k = 0; k < kNz; ++k)
    for (int j = 0; j < kNy; ++j)
      for (int i = 0; i < kNx; ++i) values.push_back(std::int16_t(-pattern(i, j, k)));
  writeBytes(dir.file("detached.raw"), rawBytes(values));
  auto v = readVtkVolume(path, {"value"}, "vol");
  ASSERT_TRUE(v) << v.status().message();
  expectGeometry(*v, {kNx, kNy, kNz}, kSpacing, glm::dvec3(0.0));
  ASSERT_EQ(v->channels.size(), 1u);
  expectValues(v->channels[0], v->dims, [](int i, int j, int k) { return -pattern(i, j, k); },
               -234.0, 0.0);
}

TEST(VtkReader, NrrdWideFirstAxisAndVectorAxis) {
  TempDir dir;
  // A first axis of more than 9 samples is never taken for components by vtkNrrdReader.
  {
    const std::string path = dir.file("wide.nrrd");
    std::vector<float> values;
    for (int k = 0; k < 2; ++k)
      for (int j = 0; j < 3; ++j)
        for (int i = 0; i < 11; ++i) values.push_back(float(pattern(i, j, k)));
    writeBytes(path,
               "NRRD0004\ntype: float\ndimension: 3\nsizes: 11 3 2\nspacings: 0.5 1.25 2\n"
               "encoding: raw\nendian: little\n\n" +
                   rawBytes(values));
    auto v = readVtkVolume(path, {}, "vol");
    ASSERT_TRUE(v) << v.status().message();
    expectGeometry(*v, {11, 3, 2}, kSpacing, glm::dvec3(0.0));
    ASSERT_EQ(v->channels.size(), 1u);
    expectValues(v->channels[0], v->dims, [](int i, int j, int k) { return pattern(i, j, k); },
                 0.0, 130.0);
  }
  // A 4-D NRRD whose first axis is a 2-vector: channels value[0], value[1].
  {
    const std::string path = dir.file("vector.nrrd");
    std::vector<float> values;
    for (int k = 0; k < kNz; ++k)
      for (int j = 0; j < kNy; ++j)
        for (int i = 0; i < kNx; ++i)
          for (int c = 0; c < 2; ++c) values.push_back(float(pattern(i, j, k) + 1000.0 * c));
    writeBytes(path,
               "NRRD0004\ntype: float\ndimension: 4\nsizes: 2 5 4 3\nkinds: vector domain "
               "domain domain\nspacings: nan 0.5 1.25 2\nencoding: raw\nendian: little\n\n" +
                   rawBytes(values));
    auto v = readVtkVolume(path, {}, "vol");
    ASSERT_TRUE(v) << v.status().message();
    expectGeometry(*v, {kNx, kNy, kNz}, kSpacing, glm::dvec3(0.0));
    ASSERT_EQ(v->channels.size(), 2u);
    EXPECT_EQ(v->channels[0].name, "value[0]");
    EXPECT_EQ(v->channels[1].name, "value[1]");
    expectValues(v->channels[1], v->dims,
                 [](int i, int j, int k) { return pattern(i, j, k) + 1000.0; }, 1000.0, 1234.0);
  }
}

// The memory budget counts every component of a vector NRRD (and VTK's array beside
// peakcast's float channels), not the nodes alone: a 3-vector of 40³ floats needs
// 40³·3·(4 + 4) = 1.5 MB, refused under a 1 MiB budget that 40³·4 bytes of nodes would pass.
TEST(VtkReader, MemoryBudgetCountsVectorComponents) {
  TempDir dir;
  const std::string path = dir.file("vec3.nrrd");
  writeBytes(path, "NRRD0004\ntype: float\ndimension: 4\nsizes: 3 40 40 40\nkinds: vector domain domain domain\n"
                   "encoding: raw\nendian: little\n\n" + std::string(std::size_t(3) * 40 * 40 * 40 * 4, '\0'));
  const std::uint64_t budget = memory::budget();
  memory::setBudget(std::uint64_t(1) << 20);
  auto refused = readVtkVolume(path, {}, "vol");
  memory::setBudget(budget);
  ASSERT_FALSE(refused);
  EXPECT_EQ(refused.status().code(), ErrorCode::kBadInput);
  EXPECT_NE(refused.status().message().find("× 3 components"), std::string::npos) << refused.status().message();
  EXPECT_NE(refused.status().message().find("memory budget"), std::string::npos) << refused.status().message();
  auto ok = readVtkVolume(path, {}, "vol");
  ASSERT_TRUE(ok) << ok.status().message();
  EXPECT_EQ(ok->channels.size(), 3u);
}

TEST(VtkReader, MetaImageWithSeparateRawFile) {
  TempDir dir;
  const std::string path = dir.file("split.mhd");
  peakcast::test::writeText(path,
                            "ObjectType = Image\nNDims = 3\nDimSize = 5 4 3\n"
                            "ElementSpacing = 0.5 1.25 2\nOffset = -1 2 3.5\n"
                            "ElementType = MET_UCHAR\nElementDataFile = split.raw\n");
  std::vector<std::uint8_t> values;
  for (int k = 0; k < kNz; ++k)
    for (int j = 0; j < kNy; ++j)
      for (int i = 0; i < kNx; ++i) values.push_back(std::uint8_t(pattern(i, j, k)));
  writeBytes(dir.file("split.raw"), rawBytes(values));
  auto v = readVtkVolume(path, {}, "vol");
  ASSERT_TRUE(v) << v.status().message();
  expectGeometry(*v, {kNx, kNy, kNz}, kSpacing, kOrigin);
  ASSERT_EQ(v->channels.size(), 1u);
  expectValues(v->channels[0], v->dims, [](int i, int j, int k) { return pattern(i, j, k); },
               0.0, 234.0);
}

// Axis directions (NRRD `space directions`, MetaImage `TransformMatrix`): a file whose y axis
// steps down world y (stored top to bottom, origin at the top node) loads as its unmirrored
// twin — the same box, the same node values — and renders the same image; `orientation` says
// what was done. A rotated direction is refused naming the file.
TEST(VtkReader, MirroredAxesLoadAsTheScannerPlacedThem) {
  TempDir dir;
  std::vector<float> plain, mirrored;
  for (int k = 0; k < kNz; ++k)
    for (int j = 0; j < kNy; ++j)
      for (int i = 0; i < kNx; ++i) {
        plain.push_back(float(pattern(i, j, k)));
        mirrored.push_back(float(pattern(i, kNy - 1 - j, k)));
      }
  // Plain: origin (−1, 2, 3.5), steps (0.5, 1.25, 2); the mirrored file's first stored row is
  // the plain file's last, at y = 2 + 3·1.25 = 5.75, and its y step is −1.25.
  const std::string nrrdHead = "NRRD0004\ntype: float\ndimension: 3\nspace dimension: 3\nsizes: 5 4 3\n";
  writeBytes(dir.file("plain.nrrd"), nrrdHead + "space directions: (0.5,0,0) (0,1.25,0) (0,0,2)\n"
                                     "space origin: (-1,2,3.5)\nencoding: raw\nendian: little\n\n" + rawBytes(plain));
  writeBytes(dir.file("mirror.nrrd"), nrrdHead + "space directions: (0.5,0,0) (0,-1.25,0) (0,0,2)\n"
                                      "space origin: (-1,5.75,3.5)\nencoding: raw\nendian: little\n\n" + rawBytes(mirrored));
  peakcast::test::writeText(dir.file("mirror.mhd"),
                            "ObjectType = Image\nNDims = 3\nDimSize = 5 4 3\nTransformMatrix = 1 0 0 0 -1 0 0 0 1\n"
                            "ElementSpacing = 0.5 1.25 2\nOffset = -1 5.75 3.5\nElementType = MET_FLOAT\n"
                            "ElementDataFile = mirror.raw\n");
  writeBytes(dir.file("mirror.raw"), rawBytes(mirrored));
  auto ref = readVtkVolume(dir.file("plain.nrrd"), {}, "vol");
  ASSERT_TRUE(ref) << ref.status().message();
  EXPECT_EQ(ref->orientation, "the header's axis directions are +x, +y, +z");
  for (const char* name : {"mirror.nrrd", "mirror.mhd"}) {
    SCOPED_TRACE(name);
    auto v = readVtkVolume(dir.file(name), {}, "vol");
    ASSERT_TRUE(v) << v.status().message();
    expectGeometry(*v, {kNx, kNy, kNz}, kSpacing, kOrigin);
    EXPECT_EQ(v->boxLo(), ref->boxLo());
    EXPECT_EQ(v->boxHi(), ref->boxHi());
    ASSERT_EQ(v->channels.size(), 1u);
    EXPECT_EQ(v->channels[0].data, ref->channels[0].data);  // node (i, j, k) holds the same value
    EXPECT_NE(v->orientation.find("axis y"), std::string::npos) << v->orientation;
  }
  // The same image: a scene over each file.
  auto scene = [&](const std::string& file) {
    return peakcast::test::sceneFromJson(R"({"peakcast": 1, "volume": {"file": ")" + dir.file(file) + R"("},
      "tf_space": [{"channel": "value", "range": [0, 234]}],
      "transfer_function": {"type": "gaussian", "lobes": [{"mean": [0.3], "sigma": [0.1], "height": 2, "color": [1, 0.5, 0.2]}]},
      "camera": {"eye": [8, -9, 12], "target": [0, 3.875, 5.5], "up": [0, 0, 1], "size": [12, 10]},
      "render": {"mode": "postclass", "dt": 0.25}})");
  };
  const Film a = peakcast::test::renderOrDie(scene("plain.nrrd")), b = peakcast::test::renderOrDie(scene("mirror.nrrd"));
  EXPECT_EQ(a.rgba, b.rgba);
  double alpha = 0.0;
  for (std::size_t p = 0; p < a.pixelCount(); ++p) alpha += a.rgba[4 * p + 3];
  EXPECT_GT(alpha, 0.5);  // the image shows the volume
  // A rotated axis is not applied: refused, naming the file.
  writeBytes(dir.file("rotated.nrrd"), nrrdHead + "space directions: (0.5,0.5,0) (0,1.25,0) (0,0,2)\n"
                                       "encoding: raw\nendian: little\n\n" + rawBytes(plain));
  auto bad = readVtkVolume(dir.file("rotated.nrrd"), {}, "vol");
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.status().code(), ErrorCode::kBadInput);
  EXPECT_NE(bad.status().message().find("rotated.nrrd"), std::string::npos) << bad.status().message();
  EXPECT_NE(bad.status().message().find("axis-aligned"), std::string::npos) << bad.status().message();
}

// A permuted NRRD (file axis 0 steps along world y, axis 1 along world x) and a .vti whose
// Direction mirrors y load as the plain twin node for node (#20 item 6): the axes are
// reordered and flipped on reading and `orientation` says so. Two axes along one world axis
// are refused.
TEST(VtkReader, PermutedAndDirectionAxesLoadAsTheScannerPlacedThem) {
  TempDir dir;
  std::vector<float> plain, permuted, mirrored;
  for (int k = 0; k < kNz; ++k)
    for (int j = 0; j < kNy; ++j)
      for (int i = 0; i < kNx; ++i) {
        plain.push_back(float(pattern(i, j, k)));
        mirrored.push_back(float(pattern(i, kNy - 1 - j, k)));
      }
  for (int k = 0; k < kNz; ++k)      // file axis 2: world z
    for (int b = 0; b < kNx; ++b)    // file axis 1: world x
      for (int a = 0; a < kNy; ++a)  // file axis 0 (fastest): world y
        permuted.push_back(float(pattern(b, a, k)));
  writeBytes(dir.file("plain.nrrd"), "NRRD0004\ntype: float\ndimension: 3\nspace dimension: 3\nsizes: 5 4 3\n"
                                     "space directions: (0.5,0,0) (0,1.25,0) (0,0,2)\nspace origin: (-1,2,3.5)\n"
                                     "encoding: raw\nendian: little\n\n" + rawBytes(plain));
  writeBytes(dir.file("perm.nrrd"), "NRRD0004\ntype: float\ndimension: 3\nspace dimension: 3\nsizes: 4 5 3\n"
                                    "space directions: (0,1.25,0) (0.5,0,0) (0,0,2)\nspace origin: (-1,2,3.5)\n"
                                    "encoding: raw\nendian: little\n\n" + rawBytes(permuted));
  std::string ascii;
  for (float x : mirrored) ascii += std::to_string(x) + " ";
  peakcast::test::writeText(dir.file("mirror.vti"),
                            "<?xml version=\"1.0\"?>\n<VTKFile type=\"ImageData\" version=\"1.0\" byte_order=\"LittleEndian\">\n"
                            "<ImageData WholeExtent=\"0 4 0 3 0 2\" Origin=\"-1 5.75 3.5\" Spacing=\"0.5 1.25 2\" "
                            "Direction=\"1 0 0 0 -1 0 0 0 1\">\n<Piece Extent=\"0 4 0 3 0 2\">\n<PointData Scalars=\"value\">\n"
                            "<DataArray type=\"Float32\" Name=\"value\" format=\"ascii\">" + ascii +
                            "</DataArray>\n</PointData>\n</Piece>\n</ImageData>\n</VTKFile>\n");
  auto ref = readVtkVolume(dir.file("plain.nrrd"), {}, "vol");
  ASSERT_TRUE(ref) << ref.status().message();
  for (const char* name : {"perm.nrrd", "mirror.vti"}) {
    SCOPED_TRACE(name);
    auto v = readVtkVolume(dir.file(name), {}, "vol");
    ASSERT_TRUE(v) << v.status().message();
    expectGeometry(*v, {kNx, kNy, kNz}, kSpacing, kOrigin);
    ASSERT_EQ(v->channels.size(), 1u);
    EXPECT_EQ(v->channels[0].data, ref->channels[0].data);
  }
  auto p = readVtkVolume(dir.file("perm.nrrd"), {}, "vol");
  ASSERT_TRUE(p);
  EXPECT_NE(p->orientation.find("file axis 0 → world +y"), std::string::npos) << p->orientation;
  auto m = readVtkVolume(dir.file("mirror.vti"), {}, "vol");
  ASSERT_TRUE(m);
  EXPECT_NE(m->orientation.find("axis y"), std::string::npos) << m->orientation;
  writeBytes(dir.file("twice.nrrd"), "NRRD0004\ntype: float\ndimension: 3\nspace dimension: 3\nsizes: 5 4 3\n"
                                     "space directions: (0.5,0,0) (1.25,0,0) (0,0,2)\n"
                                     "encoding: raw\nendian: little\n\n" + rawBytes(plain));
  auto bad = readVtkVolume(dir.file("twice.nrrd"), {}, "vol");
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.status().message().find("twice.nrrd"), std::string::npos) << bad.status().message();
  EXPECT_NE(bad.status().message().find("world x"), std::string::npos) << bad.status().message();
}

TEST(VtkReader, LegacyVectorsAndUnnamedScalars) {
  TempDir dir;
  auto image = makeImage();
  auto* vec = addArray<vtkFloatArray>(image, "vel", 3, [](int i, int j, int k, int c) {
    return c == 0 ? i : c == 1 ? j : k;
  });
  image->GetPointData()->SetVectors(vec);
  const std::string path = dir.file("vectors.vtk");
  vtkNew<vtkStructuredPointsWriter> w;
  w->SetFileName(path.c_str());
  w->SetInputData(image);
  w->SetFileTypeToBinary();
  ASSERT_EQ(w->Write(), 1);
  auto v = readVtkVolume(path, {"vel[2]", "vel[0]"}, "vol");
  ASSERT_TRUE(v) << v.status().message();
  ASSERT_EQ(v->channels.size(), 2u);
  EXPECT_EQ(v->channels[0].name, "vel[2]");
  expectValues(v->channels[0], v->dims, [](int, int, int k) { return k; }, 0.0, 2.0);
  expectValues(v->channels[1], v->dims, [](int i, int, int) { return i; }, 0.0, 4.0);
}

// --- channels ------------------------------------------------------------------------------

TEST(VtkReader, VectorArrayBecomesComponentChannels) {
  TempDir dir;
  auto image = makeImage();
  addArray<vtkDoubleArray>(image, "v", 3, [](int i, int j, int k, int c) {
    return pattern(i, j, k) + 1000.0 * c;
  });
  addArray<vtkFloatArray>(image, "s", 1, [](int i, int, int, int) { return i * 0.5; });
  const std::string path = dir.file("vec.vti");
  writeVti(image, path);

  auto all = readVtkVolume(path, {}, "vol");
  ASSERT_TRUE(all) << all.status().message();
  ASSERT_EQ(all->channels.size(), 4u);
  EXPECT_EQ(all->channels[0].name, "v[0]");
  EXPECT_EQ(all->channels[1].name, "v[1]");
  EXPECT_EQ(all->channels[2].name, "v[2]");
  EXPECT_EQ(all->channels[3].name, "s");
  for (int c = 0; c < 3; ++c) {
    expectValues(all->channels[std::size_t(c)], all->dims,
                 [c](int i, int j, int k) { return pattern(i, j, k) + 1000.0 * c; }, 1000.0 * c,
                 234.0 + 1000.0 * c);
  }
  expectValues(all->channels[3], all->dims, [](int i, int, int) { return i * 0.5; }, 0.0, 2.0);

  auto one = readVtkVolume(path, {"v[1]"}, "vol");
  ASSERT_TRUE(one) << one.status().message();
  ASSERT_EQ(one->channels.size(), 1u);
  EXPECT_EQ(one->channels[0].name, "v[1]");
  expectValues(one->channels[0], one->dims,
               [](int i, int j, int k) { return pattern(i, j, k) + 1000.0; }, 1000.0, 1234.0);

  // Requested order is kept.
  auto two = readVtkVolume(path, {"s", "v[2]"}, "vol");
  ASSERT_TRUE(two) << two.status().message();
  ASSERT_EQ(two->channels.size(), 2u);
  EXPECT_EQ(two->channels[0].name, "s");
  EXPECT_EQ(two->channels[1].name, "v[2]");
}

TEST(VtkReader, UnnamedArraysAreNamedValue) {
  TempDir dir;
  auto image = makeImage();
  addArray<vtkFloatArray>(image, nullptr, 1, [](int i, int j, int k, int) { return pattern(i, j, k); });
  addArray<vtkFloatArray>(image, nullptr, 1, [](int i, int j, int k, int) { return -pattern(i, j, k); });
  const std::string path = dir.file("unnamed.vti");
  writeVti(image, path);
  auto v = readVtkVolume(path, {}, "vol");
  ASSERT_TRUE(v) << v.status().message();
  ASSERT_EQ(v->channels.size(), 2u);
  EXPECT_EQ(v->channels[0].name, "value");
  EXPECT_EQ(v->channels[1].name, "value1");
  expectValues(v->channels[0], v->dims, [](int i, int j, int k) { return pattern(i, j, k); }, 0.0,
               234.0);
  expectValues(v->channels[1], v->dims, [](int i, int j, int k) { return -pattern(i, j, k); },
               -234.0, 0.0);

  // An unnamed array does not take the name of a named one that comes later.
  auto mixed = makeImage();
  addArray<vtkFloatArray>(mixed, nullptr, 1, [](int, int, int, int) { return 1.0; });
  addArray<vtkFloatArray>(mixed, "value", 1, [](int, int, int, int) { return 2.0; });
  const std::string mixedPath = dir.file("mixed.vti");
  writeVti(mixed, mixedPath);
  auto m = readVtkVolume(mixedPath, {}, "vol");
  ASSERT_TRUE(m) << m.status().message();
  ASSERT_EQ(m->channels.size(), 2u);
  EXPECT_EQ(m->channels[0].name, "value1");
  EXPECT_DOUBLE_EQ(m->channels[0].hi, 1.0);
  EXPECT_EQ(m->channels[1].name, "value");
  EXPECT_DOUBLE_EQ(m->channels[1].hi, 2.0);
}

TEST(VtkReader, NanAndInfAreSanitised) {
  TempDir dir;
  auto image = makeImage();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  auto* array = addArray<vtkFloatArray>(
      image, "f", 1, [](int i, int j, int k, int) { return pattern(i, j, k) + 1.0; });
  // Finite values span [1, 235] minus the replaced nodes; keep both extremes finite.
  array->SetValue(3, nan);    // (3,0,0)
  array->SetValue(17, nan);   // (2,3,0)
  array->SetValue(30, nan);   // (0,2,1)
  array->SetValue(41, inf);   // (1,0,2)
  array->SetValue(44, inf);   // (4,0,2)
  const std::string path = dir.file("nonfinite.vti");
  writeVti(image, path);

  auto v = readVtkVolume(path, {}, "vol");
  ASSERT_TRUE(v) << v.status().message();
  ASSERT_EQ(v->channels.size(), 1u);
  const Channel& ch = v->channels[0];
  EXPECT_EQ(ch.sanitized.nan, 3u);
  EXPECT_EQ(ch.sanitized.posInf, 2u);
  EXPECT_EQ(ch.sanitized.negInf, 0u);
  EXPECT_DOUBLE_EQ(ch.lo, 1.0);
  EXPECT_DOUBLE_EQ(ch.hi, 235.0);
  ASSERT_EQ(ch.data.size(), 60u);
  EXPECT_EQ(ch.data[3], float(ch.lo));
  EXPECT_EQ(ch.data[17], float(ch.lo));
  EXPECT_EQ(ch.data[30], float(ch.lo));
  EXPECT_EQ(ch.data[41], float(ch.hi));
  EXPECT_EQ(ch.data[44], float(ch.hi));
  EXPECT_EQ(ch.data[4], 5.0f);  // untouched neighbours
  EXPECT_EQ(ch.data[59], 235.0f);
  for (float x : ch.data) EXPECT_TRUE(std::isfinite(x));
}

// --- failures ------------------------------------------------------------------------------

void expectBadInput(const Expected<Volume>& v, const std::vector<std::string>& mentions) {
  ASSERT_FALSE(v);
  EXPECT_EQ(v.status().code(), ErrorCode::kBadInput);
  for (const auto& m : mentions) {
    EXPECT_NE(v.status().message().find(m), std::string::npos)
        << "message does not mention '" << m << "': " << v.status().message();
  }
}

TEST(VtkReaderFailure, MissingFile) {
  TempDir dir;
  const std::string path = dir.file("absent.vti");
  expectBadInput(readVtkVolume(path, {}, "scene.json: volume"),
                 {"scene.json: volume", path, "no such file"});
}

TEST(VtkReaderFailure, UnknownExtension) {
  TempDir dir;
  const std::string path = dir.file("volume.xyz");
  peakcast::test::writeText(path, "whatever");
  expectBadInput(readVtkVolume(path, {}, "vol"), {path, ".xyz"});
}

TEST(VtkReaderFailure, TruncatedVti) {
  TempDir dir;
  auto image = makeImage(16, 12, 10);
  addPatternArrays(image);
  struct Mode {
    const char* name;
    int mode;
    bool encode;
  };
  const Mode modes[] = {{"appended_base64", vtkXMLWriter::Appended, true},
                        {"appended_raw", vtkXMLWriter::Appended, false},
                        {"binary", vtkXMLWriter::Binary, true},
                        {"ascii", vtkXMLWriter::Ascii, true}};
  for (const Mode& m : modes) {
    SCOPED_TRACE(m.name);
    const std::string path = dir.file(std::string("trunc_") + m.name + ".vti");
    writeVti(image, path, m.mode, m.encode);
    ASSERT_TRUE(readVtkVolume(path, {}, "vol"));  // valid before truncation
    const auto size = std::filesystem::file_size(path);
    std::filesystem::resize_file(path, size / 2);
    expectBadInput(readVtkVolume(path, {}, "vol"), {path});
  }
}

TEST(VtkReaderFailure, TruncatedNrrdAndLegacy) {
  TempDir dir;
  {
    const std::string path = dir.file("short.nrrd");
    const std::string header = "NRRD0004\ntype: float\ndimension: 3\nsizes: 5 4 3\n"
                               "encoding: raw\nendian: little\n\n";
    auto values = patternFloats(1.0f, 0.0f);
    values.resize(values.size() / 2);
    writeBytes(path, header + rawBytes(values));
    expectBadInput(readVtkVolume(path, {}, "vol"), {path});
  }
  {
    auto image = makeImage(16, 12, 10);
    addPatternArrays(image);
    const std::string path = dir.file("short.vtk");
    vtkNew<vtkStructuredPointsWriter> w;
    w->SetFileName(path.c_str());
    w->SetInputData(image);
    w->SetFileTypeToBinary();
    ASSERT_EQ(w->Write(), 1);
    std::filesystem::resize_file(path, std::filesystem::file_size(path) / 2);
    expectBadInput(readVtkVolume(path, {}, "vol"), {path});
  }
}

/// Truncates a valid file at many lengths: every read fails cleanly or, where the cut only
/// lost trailing bytes, still returns the full volume. Never a crash (run under ASan too).
TEST(VtkReaderFailure, TruncationSweepNeverCrashes) {
  TempDir dir;
  auto image = makeImage(9, 7, 5);
  addPatternArrays(image);
  image->GetPointData()->SetActiveScalars("i16");
  std::vector<std::string> files;
  files.push_back(dir.file("sweep.vti"));
  writeVti(image, files.back());
  files.push_back(dir.file("sweep_ascii.vti"));
  writeVti(image, files.back(), vtkXMLWriter::Ascii);
  for (bool binary : {true, false}) {
    files.push_back(dir.file(binary ? "sweep_bin.vtk" : "sweep_ascii.vtk"));
    vtkNew<vtkStructuredPointsWriter> w;
    w->SetFileName(files.back().c_str());
    w->SetInputData(image);
    if (binary) w->SetFileTypeToBinary();
    ASSERT_EQ(w->Write(), 1);
  }
  for (bool compress : {false, true}) {
    files.push_back(dir.file(compress ? "sweep_z.mha" : "sweep.mha"));
    vtkNew<vtkMetaImageWriter> w;
    w->SetFileName(files.back().c_str());
    w->SetCompression(compress);
    w->SetInputData(image);
    w->Write();
  }
  {
    files.push_back(dir.file("sweep.nrrd"));
    std::vector<float> values(9 * 7 * 5, 1.5f);
    writeBytes(files.back(), "NRRD0004\ntype: float\ndimension: 3\nsizes: 9 7 5\n"
                             "encoding: raw\nendian: little\n\n" + rawBytes(values));
  }
  for (const auto& original : files) {
    SCOPED_TRACE(original);
    auto whole = readVtkVolume(original, {}, "vol");
    ASSERT_TRUE(whole) << whole.status().message();
    const std::string bytes = peakcast::test::readText(original);
    const std::string ext = std::filesystem::path(original).extension().string();
    int failures = 0;
    for (int cut = 0; cut < 24; ++cut) {
      const std::size_t len = bytes.size() * std::size_t(cut) / 24;
      const std::string path = dir.file("cut" + std::to_string(cut) + ext);
      writeBytes(path, bytes.substr(0, len));
      auto v = readVtkVolume(path, {}, "vol");
      if (v) {
        EXPECT_EQ(v->nodeCount(), whole->nodeCount()) << "cut at " << len;
        EXPECT_EQ(v->channels.size(), whole->channels.size()) << "cut at " << len;
      } else {
        EXPECT_EQ(v.status().code(), ErrorCode::kBadInput) << v.status().message();
        ++failures;
      }
    }
    EXPECT_GE(failures, 20) << "most cuts must be detected";
  }
}

TEST(VtkReaderFailure, TruncatedMetaImage) {
  // vtkMetaImageReader itself reports nothing for a short data section (MetaIO prints "data
  // not read completely" to stdout and the image comes back zero-filled).
  TempDir dir;
  auto image = makeImage(16, 12, 10);
  addArray<vtkShortArray>(image, "s", 1, [](int i, int j, int k, int) { return pattern(i, j, k); });
  image->GetPointData()->SetActiveScalars("s");
  for (bool compress : {false, true}) {
    SCOPED_TRACE(compress ? "compressed" : "raw");
    const std::string path = dir.file(compress ? "short_z.mha" : "short.mha");
    vtkNew<vtkMetaImageWriter> w;
    w->SetFileName(path.c_str());
    w->SetCompression(compress);
    w->SetInputData(image);
    w->Write();
    ASSERT_TRUE(readVtkVolume(path, {}, "vol"));
    std::filesystem::resize_file(path, std::filesystem::file_size(path) * 3 / 4);
    expectBadInput(readVtkVolume(path, {}, "vol"), {path, "not read completely"});
  }
}

TEST(VtkReaderFailure, NrrdHeaderWithoutFinalNewlineDoesNotHang) {
  // vtkNrrdReader 9.1 loops forever on such a header; the reader must refuse it first.
  TempDir dir;
  const std::string path = dir.file("cut.nrrd");
  writeBytes(path, "NRRD0004\ntype: float\ndimension: 3\nsizes: 5 4 3\nencod");
  expectBadInput(readVtkVolume(path, {}, "vol"), {path, "header"});
  const std::string nul = dir.file("nul.nrrd");
  const char kNulHeader[] = "NRRD0004\ntype: float\ndim\0ension: 3\n\n";
  writeBytes(nul, std::string(kNulHeader, sizeof(kNulHeader) - 1));
  expectBadInput(readVtkVolume(nul, {}, "vol"), {nul, "header"});
}

TEST(VtkReaderFailure, GarbageFiles) {
  TempDir dir;
  std::string garbage;
  for (int i = 0; i < 4096; ++i) garbage += char((i * 7919 + 13) % 251);
  for (const char* name : {"garbage.nrrd", "garbage.vti", "garbage.vtk", "garbage.mha"}) {
    SCOPED_TRACE(name);
    const std::string path = dir.file(name);
    writeBytes(path, garbage);
    expectBadInput(readVtkVolume(path, {}, "vol"), {path});
  }
  // A NRRD magic followed by nonsense.
  const std::string path = dir.file("bad_header.nrrd");
  writeBytes(path, "NRRD0004\ntype: banana\ndimension: 3\nsizes: 5 4 3\nencoding: raw\n\n" +
                       garbage);
  expectBadInput(readVtkVolume(path, {}, "vol"), {path});
  // An empty file.
  const std::string empty = dir.file("empty.vti");
  writeBytes(empty, "");
  expectBadInput(readVtkVolume(empty, {}, "vol"), {empty});
}

TEST(VtkReaderFailure, OneVoxelThickImage) {
  TempDir dir;
  auto image = makeImage(kNx, kNy, 1);
  addArray<vtkFloatArray>(image, "f", 1, [](int i, int j, int k, int) { return pattern(i, j, k); });
  const std::string path = dir.file("flat.vti");
  writeVti(image, path);
  expectBadInput(readVtkVolume(path, {}, "vol"), {path, "dims"});
}

TEST(VtkReaderFailure, MissingChannelListsPresentOnes) {
  TempDir dir;
  auto image = makeImage();
  addPatternArrays(image);
  addArray<vtkFloatArray>(image, "vel", 2, [](int i, int, int, int c) { return i + c; });
  const std::string path = dir.file("pattern.vti");
  writeVti(image, path);
  expectBadInput(readVtkVolume(path, {"u8", "density"}, "scene.json: volume.channels"),
                 {"scene.json: volume.channels", "channel 'density'", path,
                  "u8, i16, f32, vel[0], vel[1]"});
  // "vel" itself is not a channel: its components are.
  expectBadInput(readVtkVolume(path, {"vel"}, "vol"), {"channel 'vel'"});
}

TEST(VtkReaderFailure, LegacyPolyDataRejected) {
  TempDir dir;
  vtkNew<vtkPolyData> poly;
  vtkNew<vtkPoints> points;
  points->InsertNextPoint(0, 0, 0);
  points->InsertNextPoint(1, 0, 0);
  poly->SetPoints(points);
  const std::string path = dir.file("poly.vtk");
  vtkNew<vtkPolyDataWriter> w;
  w->SetFileName(path.c_str());
  w->SetInputData(poly);
  ASSERT_EQ(w->Write(), 1);
  expectBadInput(readVtkVolume(path, {}, "vol"), {path, "polydata"});
}

TEST(VtkReaderFailure, NoPointData) {
  TempDir dir;
  auto image = makeImage();
  const std::string path = dir.file("empty_arrays.vti");
  writeVti(image, path);
  expectBadInput(readVtkVolume(path, {}, "vol"), {path, "no point-data arrays"});
}

}  // namespace
}  // namespace peakcast::io
