// Tests of the raw + JSON sidecar volume reader (src/io/raw_reader.cpp): hand-written bytes
// for every dtype in both byte orders, offsets, several channels in one file, spacing and
// origin, the writeRawVolume round trip, channel selection, and every failure (kBadInput,
// naming the field).

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "core/json_reader.h"
#include "io/volume_io.h"
#include "peakcast/status.h"
#include "peakcast/volume.h"
#include "test_util.h"

namespace peakcast::io {
namespace {

namespace fs = std::filesystem;
using peakcast::test::TempDir;
using peakcast::test::writeText;

bool contains(const std::string& s, const std::string& needle) { return s.find(needle) != std::string::npos; }

/// Appends `v` as sizeof(T) bytes in the given byte order.
template <class T>
void appendValue(std::vector<unsigned char>& bytes, T v, bool bigEndian) {
  unsigned char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  const bool nativeBig = std::endian::native == std::endian::big;
  if (bigEndian != nativeBig) std::reverse(b, b + sizeof(T));
  bytes.insert(bytes.end(), b, b + sizeof(T));
}

void writeBytes(const std::string& path, const std::vector<unsigned char>& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
}

constexpr int kNx = 3, kNy = 2, kNz = 2;  // 12 nodes
constexpr int kN = kNx * kNy * kNz;
const glm::dvec3 kSpacing{0.5, 2.0, 1.25};
const glm::dvec3 kOrigin{-1.0, 2.5, 3.0};

/// A sidecar with one channel "value" in `file` at `offset`.
Json sidecar(const std::string& dtype, const std::string& order, const std::string& file, long long offset = 0) {
  Json j;
  j["peakcast_raw"] = 1;
  j["dims"] = {kNx, kNy, kNz};
  j["spacing"] = {kSpacing.x, kSpacing.y, kSpacing.z};
  j["origin"] = {kOrigin.x, kOrigin.y, kOrigin.z};
  j["dtype"] = dtype;
  j["byte_order"] = order;
  j["channels"] = Json::array({Json{{"name", "value"}, {"file", file}, {"offset", offset}}});
  return j;
}

/// The 12 test values of each dtype (extremes included), as doubles.
std::vector<double> valuesFor(const std::string& dtype) {
  if (dtype == "uint8") return {0, 1, 2, 17, 100, 127, 128, 200, 254, 255, 3, 64};
  if (dtype == "uint16") return {0, 1, 255, 256, 257, 1000, 32767, 32768, 40000, 65534, 65535, 513};
  if (dtype == "int16") return {-32768, -32767, -256, -1, 0, 1, 255, 256, 1000, 32766, 32767, -513};
  if (dtype == "float32") return {-1.5, 0.0, 0.25, 3.0e38, -3.0e38, 1.0e-38, 7.125, -0.0, 1.0 / 3.0, 12345.678, 2.0, 1.0e-45};
  // float64: some not representable in float32 (the reader converts with float(x)).
  return {-2.5, 0.1, 1.0 / 3.0, 1.0e10, -1.0e-3, 0.0, 65504.0, 3.0e38, -7.0, 123456789.123, 0.5, 2.0};
}

std::vector<unsigned char> encode(const std::string& dtype, const std::vector<double>& values, bool big) {
  std::vector<unsigned char> b;
  for (double v : values) {
    if (dtype == "uint8") b.push_back(static_cast<unsigned char>(v));
    else if (dtype == "uint16") appendValue<std::uint16_t>(b, static_cast<std::uint16_t>(v), big);
    else if (dtype == "int16") appendValue<std::int16_t>(b, static_cast<std::int16_t>(v), big);
    else if (dtype == "float32") appendValue<float>(b, static_cast<float>(v), big);
    else appendValue<double>(b, v, big);
  }
  return b;
}

int dtypeSize(const std::string& dtype) {
  if (dtype == "uint8") return 1;
  if (dtype == "uint16" || dtype == "int16") return 2;
  if (dtype == "float32") return 4;
  return 8;
}

void expectGeometry(const Volume& v) {
  EXPECT_EQ(v.dims.x, kNx);
  EXPECT_EQ(v.dims.y, kNy);
  EXPECT_EQ(v.dims.z, kNz);
  EXPECT_EQ(v.spacing.x, kSpacing.x);
  EXPECT_EQ(v.spacing.y, kSpacing.y);
  EXPECT_EQ(v.spacing.z, kSpacing.z);
  EXPECT_EQ(v.origin.x, kOrigin.x);
  EXPECT_EQ(v.origin.y, kOrigin.y);
  EXPECT_EQ(v.origin.z, kOrigin.z);
}

void expectValues(const Channel& c, const std::vector<double>& values) {
  ASSERT_EQ(c.data.size(), values.size());
  float lo = std::numeric_limits<float>::infinity(), hi = -lo;
  for (std::size_t i = 0; i < values.size(); ++i) {
    const float want = static_cast<float>(values[i]);
    // Bit-exact: also distinguishes −0 from +0.
    EXPECT_EQ(std::bit_cast<std::uint32_t>(c.data[i]), std::bit_cast<std::uint32_t>(want))
        << "value " << i << ": got " << c.data[i] << ", want " << want;
    lo = std::min(lo, want);
    hi = std::max(hi, want);
  }
  EXPECT_EQ(c.lo, double(lo));
  EXPECT_EQ(c.hi, double(hi));
  EXPECT_EQ(c.kind, FieldKind::kGrid);
  EXPECT_EQ(c.sanitized.total(), 0u);
}

// ---------------------------------------------------------------------------------------
// Round trips.

TEST(RawReader, EveryDtypeBothByteOrders) {
  for (const std::string dtype : {"uint8", "uint16", "int16", "float32", "float64"}) {
    for (const bool big : {false, true}) {
      SCOPED_TRACE(dtype + (big ? " big" : " little"));
      TempDir dir;
      const auto values = valuesFor(dtype);
      const auto bytes = encode(dtype, values, big);
      ASSERT_EQ(bytes.size(), std::size_t(kN * dtypeSize(dtype)));
      writeBytes(dir.file("v.raw"), bytes);
      writeText(dir.file("v.json"), sidecar(dtype, big ? "big" : "little", "v.raw").dump());
      Expected<Volume> r = readRawVolume(dir.file("v.json"), {}, "test");
      ASSERT_TRUE(r) << r.status().message();
      expectGeometry(*r);
      ASSERT_EQ(r->channels.size(), 1u);
      EXPECT_EQ(r->channels[0].name, "value");
      expectValues(r->channels[0], values);
      EXPECT_EQ(r->source, dir.file("v.json"));
    }
  }
}

TEST(RawReader, ByteOrderMattersForMultiByteTypes) {
  // The same bytes read as the other byte order give the byte-swapped values.
  TempDir dir;
  std::vector<unsigned char> bytes;
  for (int i = 0; i < kN; ++i) appendValue<std::uint16_t>(bytes, std::uint16_t(0x0102 + i), /*big=*/true);
  writeBytes(dir.file("v.raw"), bytes);
  writeText(dir.file("big.json"), sidecar("uint16", "big", "v.raw").dump());
  writeText(dir.file("little.json"), sidecar("uint16", "little", "v.raw").dump());
  Expected<Volume> b = readRawVolume(dir.file("big.json"), {}, "test");
  Expected<Volume> l = readRawVolume(dir.file("little.json"), {}, "test");
  ASSERT_TRUE(b) << b.status().message();
  ASSERT_TRUE(l) << l.status().message();
  EXPECT_EQ(b->channels[0].data[0], float(0x0102));
  EXPECT_EQ(l->channels[0].data[0], float(0x0201));
  EXPECT_EQ(b->channels[0].data[5], float(0x0107));
  EXPECT_EQ(l->channels[0].data[5], float(0x0701));
}

TEST(RawReader, DefaultByteOrderIsLittle) {
  TempDir dir;
  std::vector<unsigned char> bytes;
  for (int i = 0; i < kN; ++i) appendValue<std::int16_t>(bytes, std::int16_t(-300 + 7 * i), /*big=*/false);
  writeBytes(dir.file("v.raw"), bytes);
  Json j = sidecar("int16", "little", "v.raw");
  j.erase("byte_order");
  writeText(dir.file("v.json"), j.dump());
  Expected<Volume> r = readRawVolume(dir.file("v.json"), {}, "test");
  ASSERT_TRUE(r) << r.status().message();
  EXPECT_EQ(r->channels[0].data[0], -300.0f);
  EXPECT_EQ(r->channels[0].data[11], float(-300 + 77));
}

TEST(RawReader, DefaultSpacingAndOrigin) {
  TempDir dir;
  writeBytes(dir.file("v.raw"), encode("uint8", valuesFor("uint8"), false));
  Json j = sidecar("uint8", "little", "v.raw");
  j.erase("spacing");
  j.erase("origin");
  writeText(dir.file("v.json"), j.dump());
  Expected<Volume> r = readRawVolume(dir.file("v.json"), {}, "test");
  ASSERT_TRUE(r) << r.status().message();
  EXPECT_EQ(r->spacing.x, 1.0);
  EXPECT_EQ(r->spacing.y, 1.0);
  EXPECT_EQ(r->spacing.z, 1.0);
  EXPECT_EQ(r->origin.x, 0.0);
  EXPECT_EQ(r->origin.y, 0.0);
  EXPECT_EQ(r->origin.z, 0.0);
}

TEST(RawReader, NonZeroOffset) {
  for (const std::string dtype : {"uint8", "int16", "float64"}) {
    SCOPED_TRACE(dtype);
    TempDir dir;
    const auto values = valuesFor(dtype);
    std::vector<unsigned char> bytes(13, 0xAB);  // a 13-byte header of junk: odd, unaligned
    const auto data = encode(dtype, values, true);
    bytes.insert(bytes.end(), data.begin(), data.end());
    writeBytes(dir.file("v.raw"), bytes);
    writeText(dir.file("v.json"), sidecar(dtype, "big", "v.raw", 13).dump());
    Expected<Volume> r = readRawVolume(dir.file("v.json"), {}, "test");
    ASSERT_TRUE(r) << r.status().message();
    expectGeometry(*r);
    expectValues(r->channels[0], values);
  }
}

TEST(RawReader, TwoChannelsInOneFileAtDifferentOffsets) {
  TempDir dir;
  std::vector<double> a(kN), b(kN);
  for (int i = 0; i < kN; ++i) {
    a[i] = 0.5 * i - 2.0;
    b[i] = 1000.0 - 3.25 * i;
  }
  // Layout: 8 bytes header, channel b, 4 bytes gap, channel a.
  std::vector<unsigned char> bytes(8, 0);
  const auto eb = encode("float32", b, false), ea = encode("float32", a, false);
  bytes.insert(bytes.end(), eb.begin(), eb.end());
  bytes.insert(bytes.end(), 4, 0xFF);
  const long long offA = 8 + 4 * kN + 4;
  bytes.insert(bytes.end(), ea.begin(), ea.end());
  writeBytes(dir.file("both.raw"), bytes);
  Json j = sidecar("float32", "little", "both.raw");
  j["channels"] = Json::array({Json{{"name", "a"}, {"file", "both.raw"}, {"offset", offA}},
                               Json{{"name", "b"}, {"file", "both.raw"}, {"offset", 8}}});
  // Channel a ends exactly at the end of the file; b is followed by more bytes.
  j["allow_trailing"] = true;
  writeText(dir.file("v.json"), j.dump());
  Expected<Volume> r = readRawVolume(dir.file("v.json"), {}, "test");
  ASSERT_TRUE(r) << r.status().message();
  expectGeometry(*r);
  ASSERT_EQ(r->channels.size(), 2u);
  EXPECT_EQ(r->channels[0].name, "a");
  EXPECT_EQ(r->channels[1].name, "b");
  expectValues(r->channels[r->findChannel("a")], a);
  expectValues(r->channels[r->findChannel("b")], b);
  EXPECT_EQ(r->channels[r->findChannel("a")].lo, -2.0);
  EXPECT_EQ(r->channels[r->findChannel("a")].hi, 0.5 * (kN - 1) - 2.0);
  EXPECT_EQ(r->channels[r->findChannel("b")].lo, 1000.0 - 3.25 * (kN - 1));
  EXPECT_EQ(r->channels[r->findChannel("b")].hi, 1000.0);
}

TEST(RawReader, AbsoluteDataPath) {
  TempDir dir, other;
  writeBytes(other.file("v.raw"), encode("uint8", valuesFor("uint8"), false));
  writeText(dir.file("v.json"), sidecar("uint8", "little", other.file("v.raw")).dump());
  Expected<Volume> r = readRawVolume(dir.file("v.json"), {}, "test");
  ASSERT_TRUE(r) << r.status().message();
  expectValues(r->channels[0], valuesFor("uint8"));
}

TEST(RawReader, WriteReadRoundTripIsBitExact) {
  TempDir dir;
  Volume v;
  v.dims = {4, 3, 2};
  v.spacing = {0.1, 1.0 / 3.0, 2.75};  // not exactly representable in decimal
  v.origin = {-0.7, 1e-5, 123.456};
  const std::vector<float> special = {0.0f, -0.0f, 1.0f, -1.0f, std::numeric_limits<float>::denorm_min(),
                                      std::numeric_limits<float>::min(), std::numeric_limits<float>::max(),
                                      -std::numeric_limits<float>::max(), 0.1f, 1.0f / 3.0f};
  for (const char* name : {"density", "temp"}) {
    Channel c;
    c.name = name;
    c.kind = FieldKind::kGrid;
    c.data.resize(v.nodeCount());
    for (std::size_t i = 0; i < c.data.size(); ++i)
      c.data[i] = i < special.size() ? special[i] : std::sin(float(i) * (name[0] == 'd' ? 1.7f : -0.3f)) * 1e3f;
    sanitizeChannel(c);
    v.channels.push_back(c);
  }
  ASSERT_TRUE(writeRawVolume(v, dir.file("vol.json")));
  EXPECT_TRUE(fs::exists(dir.file("vol.density.raw")));
  EXPECT_TRUE(fs::exists(dir.file("vol.temp.raw")));
  EXPECT_EQ(fs::file_size(dir.file("vol.density.raw")), v.nodeCount() * 4);
  EXPECT_EQ(peakcast::test::countFiles(dir.path()), 3);  // no temporaries left

  Expected<Volume> r = readRawVolume(dir.file("vol.json"), {}, "test");
  ASSERT_TRUE(r) << r.status().message();
  EXPECT_EQ(r->dims, v.dims);
  EXPECT_EQ(std::bit_cast<std::uint64_t>(r->spacing.x), std::bit_cast<std::uint64_t>(v.spacing.x));
  EXPECT_EQ(std::bit_cast<std::uint64_t>(r->spacing.y), std::bit_cast<std::uint64_t>(v.spacing.y));
  EXPECT_EQ(std::bit_cast<std::uint64_t>(r->spacing.z), std::bit_cast<std::uint64_t>(v.spacing.z));
  EXPECT_EQ(std::bit_cast<std::uint64_t>(r->origin.x), std::bit_cast<std::uint64_t>(v.origin.x));
  EXPECT_EQ(std::bit_cast<std::uint64_t>(r->origin.y), std::bit_cast<std::uint64_t>(v.origin.y));
  EXPECT_EQ(std::bit_cast<std::uint64_t>(r->origin.z), std::bit_cast<std::uint64_t>(v.origin.z));
  ASSERT_EQ(r->channels.size(), 2u);
  for (std::size_t c = 0; c < 2; ++c) {
    SCOPED_TRACE(v.channels[c].name);
    EXPECT_EQ(r->channels[c].name, v.channels[c].name);
    ASSERT_EQ(r->channels[c].data.size(), v.channels[c].data.size());
    EXPECT_EQ(std::memcmp(r->channels[c].data.data(), v.channels[c].data.data(), v.channels[c].data.size() * 4), 0);
    EXPECT_EQ(r->channels[c].lo, v.channels[c].lo);
    EXPECT_EQ(r->channels[c].hi, v.channels[c].hi);
  }
  EXPECT_EQ(r->channels[0].lo, -double(std::numeric_limits<float>::max()));
  EXPECT_EQ(r->channels[0].hi, double(std::numeric_limits<float>::max()));
}

TEST(RawReader, WriteSkipsAnalyticChannels) {
  TempDir dir;
  Volume v;
  v.dims = {2, 2, 2};
  v.channels.push_back(makeAnalyticChannel("ml", FieldKind::kMarschnerLobb, AnalyticParams{}));
  Channel g;
  g.name = "g";
  g.data = {1, 2, 3, 4, 5, 6, 7, 8};
  sanitizeChannel(g);
  v.channels.push_back(g);
  ASSERT_TRUE(writeRawVolume(v, dir.file("v.json")));
  Expected<Volume> r = readRawVolume(dir.file("v.json"), {}, "test");
  ASSERT_TRUE(r) << r.status().message();
  ASSERT_EQ(r->channels.size(), 1u);
  EXPECT_EQ(r->channels[0].name, "g");
  EXPECT_EQ(r->channels[0].data[7], 8.0f);
  EXPECT_FALSE(fs::exists(dir.file("v.ml.raw")));
}

TEST(RawReader, LoadsOnlyTheWantedChannels) {
  TempDir dir;
  Volume v;
  v.dims = {3, 3, 3};
  for (const char* name : {"a", "b", "c"}) {
    Channel c;
    c.name = name;
    c.data.assign(v.nodeCount(), float(name[0]));
    sanitizeChannel(c);
    v.channels.push_back(c);
  }
  ASSERT_TRUE(writeRawVolume(v, dir.file("v.json")));
  {
    Expected<Volume> r = readRawVolume(dir.file("v.json"), {"b"}, "test");
    ASSERT_TRUE(r) << r.status().message();
    ASSERT_EQ(r->channels.size(), 1u);
    EXPECT_EQ(r->channels[0].name, "b");
    EXPECT_EQ(r->channels[0].data[13], float('b'));
  }
  {
    Expected<Volume> r = readRawVolume(dir.file("v.json"), {"c", "a"}, "test");
    ASSERT_TRUE(r) << r.status().message();
    ASSERT_EQ(r->channels.size(), 2u);
    EXPECT_EQ(r->findChannel("b"), -1);
    ASSERT_GE(r->findChannel("a"), 0);
    ASSERT_GE(r->findChannel("c"), 0);
    EXPECT_EQ(r->channels[r->findChannel("a")].data[0], float('a'));
    EXPECT_EQ(r->channels[r->findChannel("c")].data[26], float('c'));
  }
  // Channels not asked for are not even opened: their data files may be missing or wrong.
  fs::remove(dir.file("v.a.raw"));
  writeText(dir.file("v.c.raw"), "short");
  {
    Expected<Volume> r = readRawVolume(dir.file("v.json"), {"b"}, "test");
    ASSERT_TRUE(r) << r.status().message();
    ASSERT_EQ(r->channels.size(), 1u);
    EXPECT_EQ(r->channels[0].name, "b");
  }
  // Empty list: all channels (and here that fails on the missing one).
  Expected<Volume> all = readRawVolume(dir.file("v.json"), {}, "test");
  ASSERT_FALSE(all);
  EXPECT_EQ(all.status().code(), ErrorCode::kBadInput);
  EXPECT_TRUE(contains(all.status().message(), "v.a.raw")) << all.status().message();
}

TEST(RawReader, ReadVolumeDispatchesJsonToTheRawReader) {
  TempDir dir;
  writeBytes(dir.file("v.raw"), encode("uint16", valuesFor("uint16"), true));
  writeText(dir.file("v.json"), sidecar("uint16", "big", "v.raw").dump());
  Expected<Volume> r = readVolume(dir.file("v.json"), {"value"}, "scene.json: volume.file");
  ASSERT_TRUE(r) << r.status().message();
  expectValues(r->channels[0], valuesFor("uint16"));
}

TEST(RawReader, SanitisesNonFiniteFloats) {
  TempDir dir;
  std::vector<double> values(kN, 0.0);
  for (int i = 0; i < kN; ++i) values[i] = 1.0 + i;  // finite range [1, 12] before sanitising
  values[2] = std::numeric_limits<double>::quiet_NaN();
  values[3] = std::numeric_limits<double>::quiet_NaN();
  values[5] = std::numeric_limits<double>::infinity();
  values[7] = -std::numeric_limits<double>::infinity();
  values[11] = 0.5;
  writeBytes(dir.file("v.raw"), encode("float32", values, false));
  writeText(dir.file("v.json"), sidecar("float32", "little", "v.raw").dump());
  Expected<Volume> r = readRawVolume(dir.file("v.json"), {}, "test");
  ASSERT_TRUE(r) << r.status().message();
  const Channel& c = r->channels[0];
  EXPECT_EQ(c.sanitized.nan, 2u);
  EXPECT_EQ(c.sanitized.posInf, 1u);
  EXPECT_EQ(c.sanitized.negInf, 1u);
  // finite values: 1, 2, 5, 7, 9, 10, 11, 0.5 → lo 0.5, hi 11
  EXPECT_EQ(c.lo, 0.5);
  EXPECT_EQ(c.hi, 11.0);
  EXPECT_EQ(c.data[2], 0.5f);
  EXPECT_EQ(c.data[3], 0.5f);
  EXPECT_EQ(c.data[5], 11.0f);
  EXPECT_EQ(c.data[7], 0.5f);
  EXPECT_EQ(c.data[0], 1.0f);
}

// ---------------------------------------------------------------------------------------
// Errors.

struct RawError : ::testing::Test {
  TempDir dir;
  /// Writes a good uint16 volume (v.raw, v.json), applies `edit` to the sidecar, reads it.
  Status readWith(const std::function<void(Json&)>& edit, std::size_t rawBytes = kN * 2,
                  const std::vector<std::string>& wanted = {}) {
    std::vector<unsigned char> bytes = encode("uint16", valuesFor("uint16"), false);
    bytes.resize(rawBytes, 0x11);
    writeBytes(dir.file("v.raw"), bytes);
    Json j = sidecar("uint16", "little", "v.raw");
    edit(j);
    writeText(dir.file("v.json"), j.dump());
    Expected<Volume> r = readRawVolume(dir.file("v.json"), wanted, "scene.json: volume.file");
    return r.status();
  }
  void expectBad(const Status& s, const std::vector<std::string>& needles) {
    EXPECT_FALSE(s.isOk());
    EXPECT_EQ(s.code(), ErrorCode::kBadInput) << s.message();
    for (const auto& n : needles) EXPECT_TRUE(contains(s.message(), n)) << "no '" << n << "' in: " << s.message();
  }
};

TEST_F(RawError, DataFileTooShort) {
  const Status s = readWith([](Json&) {}, kN * 2 - 1);
  expectBad(s, {dir.file("v.json"), "channels[0].file", "v.raw", "holds 23 bytes", "need 24", "truncated"});
}

TEST_F(RawError, DataFileTooShortForTheOffset) {
  const Status s = readWith([](Json& j) { j["channels"][0]["offset"] = 1; });
  expectBad(s, {"channels[0].file", "holds 24 bytes", "offset 1", "need 25"});
}

TEST_F(RawError, DataFileTooLong) {
  const Status s = readWith([](Json&) {}, kN * 2 + 1);
  expectBad(s, {dir.file("v.json"), "channels[0].file", "holds 25 bytes", "need 24", "1 bytes more",
                "\"offset\": 1", "allow_trailing"});
}

// A header not skipped (#24): the hint names the offset that reads the data where it is, and
// that offset loads the values unshifted.
TEST_F(RawError, HeaderNotSkippedSuggestsTheOffset) {
  std::vector<unsigned char> bytes(96, 0x7f);  // a 96-byte header
  const std::vector<unsigned char> data = encode("uint16", valuesFor("uint16"), false);
  bytes.insert(bytes.end(), data.begin(), data.end());
  writeBytes(dir.file("v.raw"), bytes);
  Json j = sidecar("uint16", "little", "v.raw");
  writeText(dir.file("v.json"), j.dump());
  Expected<Volume> r = readRawVolume(dir.file("v.json"), {}, "test");
  ASSERT_FALSE(r);
  expectBad(r.status(), {"channels[0].file", "96 bytes more", "set \"offset\": 96"});
  j["channels"][0]["offset"] = 96;
  writeText(dir.file("v.json"), j.dump());
  Expected<Volume> fixed = readRawVolume(dir.file("v.json"), {}, "test");
  ASSERT_TRUE(fixed) << fixed.status().message();
  expectValues(fixed->channels[0], valuesFor("uint16"));
}

TEST_F(RawError, DataFileLongerIsFineWithAllowTrailing) {
  std::vector<unsigned char> bytes = encode("uint16", valuesFor("uint16"), false);
  bytes.resize(kN * 2 + 100, 0x11);
  writeBytes(dir.file("v.raw"), bytes);
  Json j = sidecar("uint16", "little", "v.raw");
  j["allow_trailing"] = true;
  writeText(dir.file("v.json"), j.dump());
  Expected<Volume> r = readRawVolume(dir.file("v.json"), {}, "test");
  ASSERT_TRUE(r) << r.status().message();
  expectValues(r->channels[0], valuesFor("uint16"));
  // allow_trailing does not allow short files.
  bytes.resize(kN * 2 - 2);
  writeBytes(dir.file("v.raw"), bytes);
  Expected<Volume> s = readRawVolume(dir.file("v.json"), {}, "test");
  ASSERT_FALSE(s);
  EXPECT_EQ(s.status().code(), ErrorCode::kBadInput);
  EXPECT_TRUE(contains(s.status().message(), "truncated")) << s.status().message();
}

TEST_F(RawError, MissingDataFile) {
  const Status s = readWith([](Json& j) { j["channels"][0]["file"] = "nope.raw"; });
  expectBad(s, {"channels[0].file", "nope.raw", "cannot open"});
}

TEST_F(RawError, MissingSidecar) {
  Expected<Volume> r = readRawVolume(dir.file("absent.json"), {}, "test");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.status().code(), ErrorCode::kBadInput);
  EXPECT_TRUE(contains(r.status().message(), dir.file("absent.json"))) << r.status().message();
  // Through the dispatcher, the message names the scene field.
  Expected<Volume> d = readVolume(dir.file("absent.json"), {}, "scene.json: volume.file");
  ASSERT_FALSE(d);
  EXPECT_EQ(d.status().code(), ErrorCode::kBadInput);
  EXPECT_TRUE(contains(d.status().message(), "scene.json: volume.file")) << d.status().message();
  EXPECT_TRUE(contains(d.status().message(), "no such file")) << d.status().message();
}

TEST_F(RawError, MalformedSidecar) {
  writeText(dir.file("v.json"), "{\"peakcast_raw\": 1,\n \"dims\": [3, 2 2]}");
  Expected<Volume> r = readRawVolume(dir.file("v.json"), {}, "test");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.status().code(), ErrorCode::kBadInput);
  EXPECT_TRUE(contains(r.status().message(), dir.file("v.json") + ":2:")) << r.status().message();
  EXPECT_TRUE(contains(r.status().message(), "malformed JSON")) << r.status().message();
}

TEST_F(RawError, UnknownDtype) {
  const Status s = readWith([](Json& j) { j["dtype"] = "int64"; });
  expectBad(s, {dir.file("v.json"), "dtype", "'int64'", "uint8", "float64"});
}

TEST_F(RawError, MissingDtype) {
  const Status s = readWith([](Json& j) { j.erase("dtype"); });
  expectBad(s, {"dtype", "missing"});
}

TEST_F(RawError, UnknownKeyInSidecar) {
  const Status s = readWith([](Json& j) { j["endianness"] = "little"; });
  expectBad(s, {dir.file("v.json"), "endianness", "unknown key"});
}

TEST_F(RawError, UnknownKeyInChannel) {
  const Status s = readWith([](Json& j) { j["channels"][0]["stride"] = 2; });
  expectBad(s, {"channels[0].stride", "unknown key"});
}

TEST_F(RawError, BadByteOrder) {
  const Status s = readWith([](Json& j) { j["byte_order"] = "middle"; });
  expectBad(s, {dir.file("v.json"), "byte_order", "'middle'", "little", "big"});
}

TEST_F(RawError, DimsWithOne) {
  const Status s = readWith([](Json& j) { j["dims"] = {1, 4, 3}; }, 12 * 2);
  expectBad(s, {dir.file("v.json"), "dims[0] = 1", "at least 2"});
}

TEST_F(RawError, DimsThatOverflow) {
  const Status s = readWith([](Json& j) { j["dims"] = {2000000000, 2000000000, 2000000000}; });
  expectBad(s, {dir.file("v.json"), "dims", "overflow"});
}

TEST_F(RawError, DimsNotIntegers) {
  expectBad(readWith([](Json& j) { j["dims"] = {3, 2.5, 2}; }), {"dims", "integers"});
  expectBad(readWith([](Json& j) { j["dims"] = {3, 2}; }), {"dims", "3 numbers"});
}

TEST_F(RawError, BadSpacing) {
  expectBad(readWith([](Json& j) { j["spacing"] = {1.0, 0.0, 1.0}; }), {"spacing[1] = 0", "> 0"});
  expectBad(readWith([](Json& j) { j["spacing"] = {1.0, 1.0, -2.0}; }), {"spacing[2] = -2"});
}

TEST_F(RawError, BadVersion) {
  expectBad(readWith([](Json& j) { j["peakcast_raw"] = 2; }), {"peakcast_raw", "= 2"});
  expectBad(readWith([](Json& j) { j.erase("peakcast_raw"); }), {"peakcast_raw", "missing"});
}

TEST_F(RawError, NegativeOffset) {
  expectBad(readWith([](Json& j) { j["channels"][0]["offset"] = -4; }), {"channels[0].offset", "= -4"});
}

TEST_F(RawError, NoChannels) {
  expectBad(readWith([](Json& j) { j["channels"] = Json::array(); }), {"channels", "non-empty"});
}

TEST_F(RawError, MissingChannelListsThePresentOnes) {
  const Status s = readWith(
      [](Json& j) {
        j["channels"] = Json::array({Json{{"name", "density"}, {"file", "v.raw"}, {"offset", 0}},
                                     Json{{"name", "temperature"}, {"file", "v.raw"}, {"offset", 0}}});
      },
      kN * 2, {"pressure"});
  expectBad(s, {"scene.json: volume.file", "'pressure'", dir.file("v.json"), "density, temperature"});
}

}  // namespace
}  // namespace peakcast::io
