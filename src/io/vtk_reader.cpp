// peakcast — VTK-backed volume reader: .vti (XML image data), .vtk (legacy structured points),
// .nrrd/.nhdr and .mha/.mhd, converted to a peakcast::Volume of float32 channels.
//
// VTK does not throw: it reports problems through its global output window and vtkLogger
// (stderr), sometimes only as warnings, and some readers return a half-filled image after a
// short read. While a file is read, VTK's messages are therefore captured instead of printed
// (and MetaIO's, which go straight to std::cout), and any error, any warning that says a read
// failed, a non-zero error code, or a missing / short output makes the read a kBadInput that
// names the file and quotes VTK. VTK 9.1 traps avoided before reading: vtkNrrdReader hangs on
// a header whose last line has no end of line, crashes on NRRD headers it mis-parses (not 3-D,
// bad sizes, some data file forms: nrrdHeaderProblem), and it takes a first NRRD axis of
// ≤ 9 samples for vector components (undone below for 3-D files).

#include <algorithm>
#include <cmath>
#include <cctype>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <system_error>
#include <vector>

#include <vtkAlgorithm.h>
#include <vtkDataArray.h>
#include <vtkDataObject.h>
#include <vtkDataSetAttributes.h>
#include <vtkDataSetReader.h>
#include <vtkErrorCode.h>
#include <vtkImageAlgorithm.h>
#include <vtkImageData.h>
#include <vtkInformation.h>
#include <vtkLogger.h>
#include <vtkMatrix3x3.h>
#include <vtkMetaImageReader.h>
#include <vtkNew.h>
#include <vtkNrrdReader.h>
#include <zlib.h>
#include <vtkObject.h>
#include <vtkObjectFactory.h>
#include <vtkOutputWindow.h>
#include <vtkPointData.h>
#include <vtkSmartPointer.h>
#include <vtkStreamingDemandDrivenPipeline.h>
#include <vtkStructuredPointsReader.h>
#include <vtkType.h>
#include <vtkXMLImageDataReader.h>

#include "core/memory_budget.h"
#include "io/axis_alignment.h"
#include "io/vtk_capture.h"
#include "io/volume_io.h"
#include "io/scene_io.h"
#include "peakcast/status.h"
#include "peakcast/volume.h"

namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

// VTK's messages are captured during a read (io/vtk_capture.h).
using peakcast::io::AxisFrame;
using peakcast::io::vtkcapture::ScopedCapture;

std::string prefixed(const std::string& where, const std::string& rest) {
  return where.empty() ? rest : where + ": " + rest;
}

/// "<where>: <path>: <what>[: what VTK said]"; `printed` is MetaIO's stdout/stderr text, used
/// when VTK itself said nothing.
peakcast::Status readFailure(const std::string& where, const std::string& path,
                             const std::string& what, const ScopedCapture& capture,
                             const std::string& printed = {}) {
  std::string msg = prefixed(where, path + ": " + what);
  std::string said = capture.said();
  if (said.empty()) said = printed;
  if (!said.empty()) msg += ": " + said;
  return peakcast::Status::badInput(msg);
}

/// A readable name for a legacy VTK dataset type, for the rejection message.
std::string legacyTypeName(int type) {
  switch (type) {
    case VTK_POLY_DATA: return "polydata";
    case VTK_STRUCTURED_GRID: return "structured grid";
    case VTK_RECTILINEAR_GRID: return "rectilinear grid";
    case VTK_UNSTRUCTURED_GRID: return "unstructured grid";
    case VTK_STRUCTURED_POINTS: return "structured points";
    case VTK_IMAGE_DATA: return "image data";
    default: return "unrecognised";
  }
}

/// One output channel: component `component` of point-data array `array`, or, when `flat`,
/// all of the array's values in memory order (tuple-major) as one scalar channel.
struct ChannelSource {
  std::string name;
  vtkDataArray* array = nullptr;
  int component = 0;
  bool flat = false;
};

template <class T>
void copyStrided(const T* src, std::size_t stride, std::size_t count, float* dst) {
  for (std::size_t t = 0; t < count; ++t) dst[t] = static_cast<float>(src[t * stride]);
}

/// Converts `count` values of a channel source to float32, x fastest (VTK's point order).
void convertChannel(const ChannelSource& s, std::size_t count, float* dst) {
  vtkDataArray* array = s.array;
  const int nc = array->GetNumberOfComponents();
  const std::size_t stride = s.flat ? 1 : std::size_t(nc);
  const std::size_t first = s.flat ? 0 : std::size_t(s.component);
  if (array->HasStandardMemoryLayout()) {
    void* raw = array->GetVoidPointer(0);
    switch (array->GetDataType()) {
      vtkTemplateMacro(
          copyStrided(static_cast<const VTK_TT*>(raw) + first, stride, count, dst); return);
      default:
        break;  // VTK_BIT and anything unusual: the generic path below
    }
  }
  for (std::size_t t = 0; t < count; ++t) {
    const std::size_t i = s.flat ? t / std::size_t(nc) : t;
    const int c = s.flat ? int(t % std::size_t(nc)) : s.component;
    dst[t] = static_cast<float>(array->GetComponent(static_cast<vtkIdType>(i), c));
  }
}

/// VTK's XML writer stores an unnamed array as "Array 0x<address>": such names are treated as
/// absent.
bool isSyntheticName(const std::string& name) {
  if (name.rfind("Array 0x", 0) != 0 || name.size() == 8) return false;
  return std::all_of(name.begin() + 8, name.end(),
                     [](unsigned char c) { return std::isxdigit(c) != 0; });
}

/// The few NRRD header fields needed to undo vtkNrrdReader's component guess (below).
struct NrrdAxes {
  int dimension = 0;
  std::vector<long long> sizes;
  double firstSpacing = 0.0;  ///< spacing of the first axis, 0 when the header gives none
  std::string firstKind;
};

/// The header text vtkNrrdReader (VTK 9.1) parses: it reads the first 4 MiB, cuts them after
/// the first blank line (searching from offset 1) and reads that up to the first NUL as a C
/// string.
std::string vtkNrrdHeaderText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string buf(0x400000 - 1, '\0');
  in.read(buf.data(), std::streamsize(buf.size()));
  buf.resize(static_cast<std::size_t>(in.gcount()));
  for (std::size_t i = 1; i < buf.size(); ++i) {  // VTK starts its search at offset 1
    if (buf[i] != '\n') continue;
    if (i + 1 < buf.size() && buf[i + 1] == '\n') {
      buf.resize(i + 2);
      break;
    }
    if (i + 2 < buf.size() && buf[i + 1] == '\r' && buf[i + 2] == '\n') {
      buf.resize(i + 3);
      break;
    }
  }
  if (auto nul = buf.find('\0'); nul != std::string::npos) buf.resize(nul);
  return buf;
}

/// vtkNrrdReader (VTK 9.1) loops forever on a header whose last line has no end of line: it
/// calls getline on vtkNrrdHeaderText until it sees an empty line, which it never does once
/// getline fails at the end without clearing the line. Says whether `header` would do so.
bool nrrdHeaderWouldHang(const std::string& header) {
  return !header.empty() && header.back() != '\n';
}

/// A NRRD count: decimal digits only, 1 to INT_MAX (vtkNrrdReader keeps sizes in an int).
std::optional<long long> nrrdCount(const std::string& word) {
  if (word.empty() || word.size() > 10 ||
      !std::all_of(word.begin(), word.end(), [](unsigned char c) { return std::isdigit(c) != 0; }))
    return std::nullopt;
  const long long v = std::stoll(word);
  if (v < 1 || v > 2147483647LL) return std::nullopt;
  return v;
}

std::string trimmed(const std::string& s) {
  const auto a = s.find_first_not_of(" \t\r\n\v\f");
  if (a == std::string::npos) return {};
  return s.substr(a, s.find_last_not_of(" \t\r\n\v\f") - a + 1);
}

std::vector<std::string> splitWords(const std::string& s);

/// Bytes per value of a NRRD `type` (teem's spellings); 0 for `block` or an unknown type.
int nrrdTypeBytes(const std::string& type) {
  static const std::pair<const char*, int> kTypes[] = {
      {"signed char", 1}, {"int8", 1}, {"int8_t", 1}, {"uchar", 1}, {"unsigned char", 1}, {"uint8", 1},
      {"uint8_t", 1}, {"short", 2}, {"short int", 2}, {"signed short", 2}, {"signed short int", 2}, {"int16", 2},
      {"int16_t", 2}, {"ushort", 2}, {"unsigned short", 2}, {"unsigned short int", 2}, {"uint16", 2},
      {"uint16_t", 2}, {"int", 4}, {"signed int", 4}, {"int32", 4}, {"int32_t", 4}, {"uint", 4},
      {"unsigned int", 4}, {"uint32", 4}, {"uint32_t", 4}, {"longlong", 8}, {"long long", 8},
      {"long long int", 8}, {"signed long long", 8}, {"signed long long int", 8}, {"int64", 8}, {"int64_t", 8},
      {"ulonglong", 8}, {"unsigned long long", 8}, {"unsigned long long int", 8}, {"uint64", 8},
      {"uint64_t", 8}, {"float", 4}, {"double", 8}};
  for (const auto& [name, bytes] : kTypes)
    if (type == name) return bytes;
  return 0;
}

/// A NRRD whose data ends early (#24): VTK 9.1 reports it in its own terms (a header size, a
/// file position of −1). For raw and gzip data (attached, or one detached file with no line
/// skip) the data's length is checked against sizes × type: "truncated: needs N bytes, has M"
/// (M counted after inflating for gzip). Empty when the data is long enough or not checked.
std::string nrrdTruncation(const std::string& path, const std::string& header) {
  namespace fs = std::filesystem;
  std::istringstream in(header);
  std::string line;
  std::getline(in, line);
  std::string type, encoding = "raw", dataFile;
  std::vector<long long> sizes;
  long long byteSkip = 0, lineSkip = 0;
  while (std::getline(in, line) && !line.empty() && line != "\r") {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line[0] == '#') continue;
    const auto delim = line.find(": ");
    if (delim == std::string::npos) continue;
    const std::string field = line.substr(0, delim), value = trimmed(line.substr(delim + 2));
    if (field == "type") type = lower(value);
    else if (field == "encoding") encoding = lower(value);
    else if (field == "data file" || field == "datafile") dataFile = value;
    else if (field == "byte skip" || field == "byteskip") byteSkip = std::atoll(value.c_str());
    else if (field == "line skip" || field == "lineskip") lineSkip = std::atoll(value.c_str());
    else if (field == "sizes")
      for (const std::string& w : splitWords(value)) sizes.push_back(nrrdCount(w).value_or(0));
  }
  const int bytes = nrrdTypeBytes(type);
  if (bytes == 0 || sizes.empty() || byteSkip < 0 || lineSkip != 0) return {};
  const bool gzip = encoding == "gzip" || encoding == "gz";
  if (!gzip && encoding != "raw") return {};
  std::optional<std::uint64_t> need = std::uint64_t(bytes);
  for (long long n : sizes) need = peakcast::memory::checkedMul(need.value_or(0), std::uint64_t(std::max(0LL, n)));
  if (!need || *need == 0) return {};
  std::string dataPath = path;
  std::uint64_t start = header.size();
  if (!dataFile.empty()) {
    const fs::path f(dataFile);
    dataPath = f.is_absolute() ? f.string() : (fs::path(path).parent_path() / f).string();
    start = 0;
  }
  std::error_code ec;
  const std::uint64_t fileSize = fs::file_size(dataPath, ec);
  if (ec) return {};
  const std::string what = dataPath == path ? std::string("after its header") : "in the data file " + dataPath;
  if (!gzip) {
    // byte skip applies to raw data before it is read (teem: it may be given for gzip too,
    // then it counts decompressed bytes; only the raw case is checked here).
    const std::uint64_t need0 = *need + std::uint64_t(byteSkip);
    const std::uint64_t have = fileSize > start ? fileSize - start : 0;
    if (have >= need0) return {};
    return "truncated: needs " + std::to_string(need0) + " bytes of data (sizes × " + std::to_string(bytes) +
           "-byte " + type + (byteSkip ? " + byte skip" : "") + "), has " + std::to_string(have) + " " + what;
  }
  std::ifstream f(dataPath, std::ios::binary);
  f.seekg(std::streamoff(start));
  z_stream z{};
  if (inflateInit2(&z, 15 + 32) != Z_OK) return {};  // gzip or zlib headers
  std::vector<unsigned char> inBuf(1 << 16), outBuf(1 << 16);
  std::uint64_t have = 0;
  int rc = Z_OK;
  bool corrupt = false;
  while (rc != Z_STREAM_END && have < *need + std::uint64_t(byteSkip)) {
    if (z.avail_in == 0) {
      f.read(reinterpret_cast<char*>(inBuf.data()), std::streamsize(inBuf.size()));
      z.avail_in = uInt(f.gcount());
      z.next_in = inBuf.data();
      if (z.avail_in == 0) break;  // the compressed stream ends early
    }
    z.avail_out = uInt(outBuf.size());
    z.next_out = outBuf.data();
    rc = inflate(&z, Z_NO_FLUSH);
    have += outBuf.size() - z.avail_out;
    if (rc != Z_OK && rc != Z_STREAM_END && rc != Z_BUF_ERROR) {
      corrupt = true;
      break;
    }
  }
  inflateEnd(&z);
  const std::uint64_t need0 = *need + std::uint64_t(byteSkip);
  if (have >= need0) return {};
  return std::string(corrupt ? "corrupt gzip data" : "truncated") + ": needs " + std::to_string(need0) +
         " bytes of data (sizes × " + std::to_string(bytes) + "-byte " + type + "), the gzip data " + what +
         " inflates to " + std::to_string(have);
}

/// What in a NRRD header (vtkNrrdHeaderText) vtkNrrdReader 9.1 cannot read safely or
/// correctly, as "field 'F' ...: why"; empty when nothing. The header is walked as VTK walks it
/// (fields until the first empty line, "field: value", '#' comments, exact field names), and
/// refused where VTK would crash, loop or return wrong values:
///  * `dimension` other than 3, or 4 (first axis a vector). VTK takes a first axis of <= 9
///    samples (and any 4th axis) for vector components and keeps the rest as the file's
///    dimensionality; its raw reader opens the data file only for 2 or 3 dimensions and reads
///    through a null stream otherwise (SIGSEGV for `dimension: 2`, `sizes: 8 8`, or 5-D).
///  * `sizes` missing, not `dimension` positive integers, or read by VTK with another axis
///    count: VTK sizes its axis list from the `dimension` / `space dimension` / `space` seen
///    before the line (none: zero axes, a crash; a negative count: an exception). Sizes of 0
///    or less become zero or negative component counts.
///  * `data file` given twice (VTK then reads each file as 2-D slices, past the end of its
///    list: SIGSEGV), empty (VTK indexes its first word: a crash), a LIST or a file-name pattern
///    (the pattern is VTK's printf format, unchecked, and a step of 0 never ends; VTK reads
///    several data files only as 2-D slices): peakcast reads one data file.
///  * `encoding: ascii` (or txt, text): VTK reads attached data from the start of the header,
///    8-bit types with operator>> into a char (characters, not numbers) and one value per node
///    whatever the vector components, leaving the rest uninitialised.
///  * no `type` (VTK would silently read shorts).
std::string nrrdHeaderProblem(const std::string& header) {
  std::istringstream in(header);
  std::string line;
  std::getline(in, line);  // the magic, checked by CanReadFile
  std::optional<std::string> dimension, sizes, type, encoding, dataFile;
  long long vtkAxes = 0;   // VTK's running axis count ("dimension", "space dimension", "space")
  long long sizesAxes = 0;  // ... when it read "sizes"
  bool spacingsBad = false;
  int dataFileFields = 0;  // VTK appends each one's file to its list
  while (std::getline(in, line) && !line.empty()) {
    if (line[0] == '#') continue;
    const auto delim = line.find(": ");
    if (delim == std::string::npos) continue;
    const std::string field = line.substr(0, delim);
    const std::string value = trimmed(line.substr(delim + 2));
    if (field == "dimension") {
      dimension = value;
      vtkAxes = std::atoll(value.c_str());
    } else if (field == "space dimension") {
      vtkAxes = std::atoll(value.c_str());
    } else if (field == "space") {
      if (value.find("time") == std::string::npos) vtkAxes = 3;
    } else if (field == "sizes") {
      sizes = value;
      sizesAxes = vtkAxes;
    } else if (field == "spacings") {
      if (vtkAxes < 0 || vtkAxes > 16) spacingsBad = true;
    } else if (field == "type") {
      type = value;
    } else if (field == "encoding") {
      encoding = lower(value);
    } else if (field == "data file" || field == "datafile") {
      dataFile = value;
      ++dataFileFields;
      if (value.rfind("LIST", 0) == 0) break;  // VTK takes the rest for file names: refused below
    }
  }

  if (!dimension) return "has no 'dimension' field";
  if (*dimension != "3" && *dimension != "4") {
    return "field 'dimension' is '" + *dimension +
           "': only 3-D volumes (or 4-D ones whose first axis is a vector) can be read";
  }
  const long long dims = *dimension == "3" ? 3 : 4;
  if (!sizes) return "has no 'sizes' field";
  const std::vector<std::string> words = splitWords(*sizes);
  if (words.size() != std::size_t(dims)) {
    return "field 'sizes' has " + std::to_string(words.size()) + " values, 'dimension' is " +
           *dimension;
  }
  for (const std::string& w : words) {
    if (!nrrdCount(w)) return "field 'sizes': '" + w + "' is not a positive integer";
  }
  if (sizesAxes != dims || spacingsBad) {
    return "field 'sizes' (or 'spacings') is read with " + std::to_string(sizesAxes) +
           " axes, not 'dimension' " + *dimension +
           ": 'dimension' must come first, and a 'space dimension' or 'space' field before "
           "'sizes' must not change the axis count";
  }
  if (!type) return "has no 'type' field";
  if (dataFileFields > 1) {
    return "field 'data file' appears " + std::to_string(dataFileFields) +
           " times (one data file only)";
  }
  if (dataFile) {
    const std::vector<std::string> files = splitWords(*dataFile);
    if (files.empty()) return "field 'data file' is empty";
    if (files[0] == "LIST" || files.size() >= 4) {
      return "field 'data file' is '" + *dataFile +
             "': a list or pattern of data files is not supported (one data file only)";
    }
  }
  if (encoding && (*encoding == "ascii" || *encoding == "txt" || *encoding == "text")) {
    return "field 'encoding' is '" + *encoding +
           "', which vtkNrrdReader 9.1 misreads (use raw or gzip, e.g. unu save -e raw)";
  }
  return {};
}

/// MetaIO (inside vtkMetaImageReader) prints its complaints to std::cout / std::cerr rather
/// than through VTK. While one of these lives, both go to a buffer (reads are serialised by
/// vtkReadMutex; other threads' output to these streams in that window is captured too).
class ScopedStdCapture {
 public:
  ScopedStdCapture() : out_(std::cout.rdbuf(buffer_.rdbuf())), err_(std::cerr.rdbuf(buffer_.rdbuf())) {}
  ~ScopedStdCapture() {
    std::cout.rdbuf(out_);
    std::cerr.rdbuf(err_);
  }
  ScopedStdCapture(const ScopedStdCapture&) = delete;
  ScopedStdCapture& operator=(const ScopedStdCapture&) = delete;
  /// True when MetaIO printed a complaint. A short data section only makes it print
  /// "M_ReadElementsData: data not read completely" (or "Uncompress failed"): vtkMetaImageReader
  /// reports nothing and returns a zero-filled image.
  bool complained() const {
    const std::string text = lower(buffer_.str());
    for (const char* word : {"fail", "error", "cannot", "not read", "not defined"}) {
      if (text.find(word) != std::string::npos) return true;
    }
    return false;
  }

  /// What was printed, on one line ("; " between lines), at most 200 characters.
  std::string firstLine() const {
    std::string text;
    std::istringstream lines(buffer_.str());
    std::string line;
    while (std::getline(lines, line)) {
      const auto a = line.find_first_not_of(" \t\r");
      if (a == std::string::npos) continue;
      const auto b = line.find_last_not_of(" \t\r");
      text += (text.empty() ? "" : "; ") + line.substr(a, b - a + 1);
    }
    if (text.size() > 200) text = text.substr(0, 200) + "...";
    return text;
  }

 private:
  std::ostringstream buffer_;
  std::streambuf* out_;
  std::streambuf* err_;
};

std::vector<std::string> splitWords(const std::string& s) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : s) {
    if (std::isspace(static_cast<unsigned char>(c))) {
      if (!cur.empty()) out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  if (!cur.empty()) out.push_back(cur);
  return out;
}

NrrdAxes readNrrdAxes(const std::string& path) {
  NrrdAxes axes;
  std::ifstream in(path, std::ios::binary);
  std::string line;
  std::size_t bytes = 0;
  while (std::getline(in, line) && bytes < (1u << 20)) {
    bytes += line.size() + 1;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) break;  // end of the header
    const auto delim = line.find(": ");
    if (line[0] == '#' || delim == std::string::npos) continue;
    const std::string field = line.substr(0, delim);
    const std::string value = line.substr(delim + 2);
    const auto words = splitWords(value);
    try {
      if (field == "dimension") {
        axes.dimension = std::stoi(value);
      } else if (field == "sizes") {
        axes.sizes.clear();
        for (const auto& w : words) axes.sizes.push_back(std::stoll(w));
      } else if (field == "spacings" && !words.empty()) {
        const double sp = std::stod(words[0]);
        if (std::isfinite(sp) && sp > 0) axes.firstSpacing = sp;
      } else if (field == "space directions" && !words.empty() && words[0] != "none") {
        // "(a,b,c)": the first axis's step; only its length is used (axis-aligned volumes).
        std::string v = words[0];
        for (char& c : v) {
          if (c == '(' || c == ')' || c == ',') c = ' ';
        }
        double sq = 0.0;
        for (const auto& w : splitWords(v)) sq += std::stod(w) * std::stod(w);
        if (std::isfinite(sq) && sq > 0) axes.firstSpacing = std::sqrt(sq);
      } else if (field == "kinds" && !words.empty()) {
        axes.firstKind = lower(words[0]);
      }
    } catch (const std::exception&) {
      // A malformed field: leave it unset; vtkNrrdReader reports what it makes of it.
    }
  }
  return axes;
}

/// A header's axis directions (NRRD `space directions` + `space origin`; MetaImage
/// `TransformMatrix` × `ElementSpacing` + `Offset`/`Origin`/`Position`): column m is axis m's
/// world step. vtkNrrdReader and vtkMetaImageReader (VTK 9.1) keep only the step lengths, so a
/// mirrored axis would load mirrored and misplaced; the reader applies the signs itself.
struct HeaderOrientation {
  bool present = false;
  bool hasOrigin = false;
  AxisFrame frame;  ///< frame.step[m] = axis m's world step; frame.origin when hasOrigin
};

std::vector<double> numbersIn(std::string s) {
  for (char& c : s)
    if (c == '(' || c == ')' || c == ',') c = ' ';
  std::vector<double> out;
  for (const std::string& w : splitWords(s)) out.push_back(std::stod(w));
  return out;
}

HeaderOrientation readHeaderOrientation(const std::string& path, bool nrrd) {
  HeaderOrientation o;
  std::ifstream in(path, std::ios::binary);
  std::string line;
  std::size_t bytes = 0;
  std::vector<double> matrix, spacing;
  while (std::getline(in, line) && bytes < (1u << 20)) {
    bytes += line.size() + 1;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (nrrd && line.empty()) break;  // the NRRD header ends at its blank line
    const std::string sep = nrrd ? ": " : " = ";
    const auto at = line.find(sep);
    if (line.empty() || line[0] == '#' || at == std::string::npos) continue;
    std::string key = line.substr(0, at);
    while (!key.empty() && key.back() == ' ') key.pop_back();
    const std::string value = line.substr(at + sep.size());
    try {
      if (nrrd && key == "space directions") {
        const std::vector<double> v = numbersIn(value);
        if (v.size() == 9) {  // three spatial axes (no "none" axis)
          o.present = true;
          for (int m = 0; m < 3; ++m)
            for (int k = 0; k < 3; ++k) o.frame.step[m][k] = v[std::size_t(3 * m + k)];
        }
      } else if (nrrd && key == "space origin") {
        const std::vector<double> v = numbersIn(value);
        if (v.size() == 3) {
          o.hasOrigin = true;
          for (int k = 0; k < 3; ++k) o.frame.origin[k] = v[std::size_t(k)];
        }
      } else if (!nrrd && (key == "TransformMatrix" || key == "Rotation" || key == "Orientation")) {
        matrix = numbersIn(value);
      } else if (!nrrd && key == "ElementSpacing") {
        spacing = numbersIn(value);
      } else if (!nrrd && (key == "Offset" || key == "Origin" || key == "Position")) {
        const std::vector<double> v = numbersIn(value);
        if (v.size() == 3) {
          o.hasOrigin = true;
          for (int k = 0; k < 3; ++k) o.frame.origin[k] = v[std::size_t(k)];
        }
      } else if (!nrrd && key == "ElementDataFile") {
        break;  // the data follows
      }
    } catch (const std::exception&) {
      // A malformed field: leave it unset; the VTK reader reports what it makes of it.
    }
  }
  if (!nrrd && matrix.size() == 9) {
    if (spacing.size() != 3) spacing = {1.0, 1.0, 1.0};
    // MetaIO writes the direction matrix row by row with axis m's direction in column m
    // (ITK's convention); a diagonal or signed-permutation matrix reads alike either way.
    o.present = true;
    for (int m = 0; m < 3; ++m)
      for (int k = 0; k < 3; ++k) o.frame.step[m][k] = matrix[std::size_t(3 * k + m)] * spacing[std::size_t(m)];
  }
  return o;
}

/// vtkErrorCode::GetStringFromErrorCode lives in VTK::CommonMisc, which peakcast does not link.
std::string errorCodeText(unsigned long code) {
  switch (code) {
    case vtkErrorCode::FileNotFoundError: return "file not found";
    case vtkErrorCode::CannotOpenFileError: return "cannot open file";
    case vtkErrorCode::UnrecognizedFileTypeError: return "unrecognized file type";
    case vtkErrorCode::PrematureEndOfFileError: return "premature end of file; truncated?";
    case vtkErrorCode::FileFormatError: return "file format error";
    case vtkErrorCode::NoFileNameError: return "no file name";
    case vtkErrorCode::OutOfDiskSpaceError: return "out of disk space";
    default: return "error code " + std::to_string(code);
  }
}

enum class Format { kXml, kLegacy, kNrrd, kMeta };

}  // namespace

namespace peakcast::io {

/// The header's `encoding` is raw (the default when absent).
bool nrrdRawEncoding(const std::string& header) {
  std::istringstream in(header);
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line) && !line.empty() && line != "\r") {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.rfind("encoding: ", 0) == 0) return lower(trimmed(line.substr(10))) == "raw";
  }
  return true;
}

Expected<Volume> readVtkVolume(const std::string& path, const std::vector<std::string>& channels,
                               const std::string& where, const SlabRequest* slabRequest) {
  namespace fs = std::filesystem;
  const std::string ext = lower(fs::path(path).extension().string());
  Format format;
  if (ext == ".vti") {
    format = Format::kXml;
  } else if (ext == ".vtk") {
    format = Format::kLegacy;
  } else if (ext == ".nrrd" || ext == ".nhdr") {
    format = Format::kNrrd;
  } else if (ext == ".mha" || ext == ".mhd") {
    format = Format::kMeta;
  } else {
    return Status::badInput(prefixed(
        where, path + ": unknown volume extension '" + ext +
                   "' (expected .vti, .vtk, .nrrd, .nhdr, .mha or .mhd)"));
  }

  {
    std::error_code ec;
    if (!fs::is_regular_file(path, ec)) {
      if (fs::exists(path, ec)) return Status::badInput(prefixed(where, path + ": not a regular file"));
      return Status::badInput(prefixed(where, path + ": no such file"));
    }
    std::ifstream probe(path, std::ios::binary);
    if (!probe) return Status::badInput(prefixed(where, path + ": cannot open for reading"));
  }

  ScopedCapture capture;
  std::optional<ScopedStdCapture> stdCapture;  // MetaImage only
  vtkSmartPointer<vtkAlgorithm> reader;
  // Formats without array names: the readers invent one ("ImageFile", "MetaImage"); such
  // arrays are named as unnamed ones are ("value").
  bool formatHasNames = true;
  bool nrrdRaw = false;

  switch (format) {
    case Format::kXml: {
      auto r = vtkSmartPointer<vtkXMLImageDataReader>::New();
      if (!r->CanReadFile(path.c_str())) {
        return readFailure(where, path, "not a VTK XML image data (.vti) file", capture);
      }
      r->SetFileName(path.c_str());
      reader = r;
      break;
    }
    case Format::kLegacy: {
      auto probe = vtkSmartPointer<vtkDataSetReader>::New();
      probe->SetFileName(path.c_str());
      const int type = probe->ReadOutputType();
      if (type < 0) {
        return readFailure(where, path, "not a legacy VTK file", capture);
      }
      if (type != VTK_STRUCTURED_POINTS && type != VTK_IMAGE_DATA) {
        return Status::badInput(prefixed(
            where, path + ": legacy VTK dataset is " + legacyTypeName(type) +
                       "; only structured points (image data) can be read as a volume"));
      }
      auto r = vtkSmartPointer<vtkStructuredPointsReader>::New();
      r->SetFileName(path.c_str());
      // Without these the legacy reader keeps only the first array of each attribute kind.
      r->ReadAllScalarsOn();
      r->ReadAllVectorsOn();
      r->ReadAllNormalsOn();
      r->ReadAllTensorsOn();
      r->ReadAllColorScalarsOn();
      r->ReadAllTCoordsOn();
      r->ReadAllFieldsOn();
      reader = r;
      break;
    }
    case Format::kNrrd: {
      auto r = vtkSmartPointer<vtkNrrdReader>::New();
      if (!r->CanReadFile(path.c_str())) {
        return readFailure(where, path, "not a NRRD file", capture);
      }
      const std::string header = vtkNrrdHeaderText(path);
      if (nrrdHeaderWouldHang(header)) {
        return Status::badInput(prefixed(
            where, path + ": NRRD header is incomplete or malformed (it must be text ending "
                          "with a newline, then a blank line before any data)"));
      }
      if (const std::string problem = nrrdHeaderProblem(header); !problem.empty()) {
        return Status::badInput(prefixed(where, path + ": NRRD header " + problem));
      }
      if (const std::string cut = nrrdTruncation(path, header); !cut.empty())
        return Status::badInput(prefixed(where, path + ": " + cut));
      r->SetFileName(path.c_str());
      reader = r;
      formatHasNames = false;
      nrrdRaw = nrrdRawEncoding(header);
      break;
    }
    case Format::kMeta: {
      auto r = vtkSmartPointer<vtkMetaImageReader>::New();
      stdCapture.emplace();
      if (!r->CanReadFile(path.c_str())) {
        return readFailure(where, path, "not a MetaImage file", capture, stdCapture->firstLine());
      }
      r->SetFileName(path.c_str());
      reader = r;
      formatHasNames = false;
      break;
    }
  }

  // The header's extent against the memory budget, before VTK allocates the arrays.
  reader->UpdateInformation();
  // A distributed rank (#22): a raw NRRD of scalars whose axes need no flip or permutation is
  // read as its z slab only (VTK's image reader seeks to the update extent's slices); any
  // other file is read whole and cut by the scene loader.
  std::optional<NodeSlab> slab;
  int wholeExtent[6] = {0, 0, 0, 0, 0, 0};
  if (vtkInformation* info = reader->GetOutputInformation(0);
      slabRequest != nullptr && nrrdRaw && info != nullptr && info->Has(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT())) {
    info->Get(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT(), wholeExtent);
    const glm::ivec3 d(wholeExtent[1] - wholeExtent[0] + 1, wholeExtent[3] - wholeExtent[2] + 1,
                       wholeExtent[5] - wholeExtent[4] + 1);
    int components = 1;
    if (vtkInformation* field = vtkDataObject::GetActiveFieldInformation(
            info, vtkDataObject::FIELD_ASSOCIATION_POINTS, vtkDataSetAttributes::SCALARS);
        field != nullptr && field->Has(vtkDataObject::FIELD_NUMBER_OF_COMPONENTS()))
      components = field->Get(vtkDataObject::FIELD_NUMBER_OF_COMPONENTS());
    double sp[3] = {1.0, 1.0, 1.0};
    if (info->Has(vtkDataObject::SPACING())) info->Get(vtkDataObject::SPACING(), sp);
    bool plain = components == 1 && d.x >= 2 && d.y >= 2 && d.z >= 2;
    if (plain) {
      const HeaderOrientation h = readHeaderOrientation(path, true);
      if (h.present) {
        Expected<AxisAlignment> a = alignAxes(h.frame, d, prefixed(where, path));
        plain = a && a->identity();
      }
    }
    if (plain) slab = slabRequest->slabOf(d, glm::dvec3(sp[0], sp[1], std::fabs(sp[2]) > 0 ? std::fabs(sp[2]) : 1.0),
                                          slabRequest->dt);
  }
  if (vtkInformation* info = reader->GetOutputInformation(0);
      info != nullptr && info->Has(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT())) {
    int e[6];
    info->Get(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT(), e);
    if (slab) {  // only the slab's planes are read
      e[4] = wholeExtent[4] + slab->storedBegin;
      e[5] = wholeExtent[4] + slab->storedEnd - 1;
    }
    if (e[1] >= e[0] && e[3] >= e[2] && e[5] >= e[4]) {
      // Per node: every component (a NRRD's vector axis, a VTK file's multi-component
      // scalars) in VTK's own array type, plus the float channel peakcast converts each to.
      std::uint64_t components = 1, typeBytes = sizeof(float);
      if (vtkInformation* field = vtkDataObject::GetActiveFieldInformation(
              info, vtkDataObject::FIELD_ASSOCIATION_POINTS, vtkDataSetAttributes::SCALARS)) {
        if (field->Has(vtkDataObject::FIELD_NUMBER_OF_COMPONENTS()))
          components = std::uint64_t(std::max(1, field->Get(vtkDataObject::FIELD_NUMBER_OF_COMPONENTS())));
        if (field->Has(vtkDataObject::FIELD_ARRAY_TYPE()))
          typeBytes = std::uint64_t(std::max(1, vtkDataArray::GetDataTypeSize(field->Get(vtkDataObject::FIELD_ARRAY_TYPE()))));
      }
      const std::optional<std::uint64_t> bytes = memory::checkedProduct(
          {std::uint64_t(std::int64_t(e[1]) - e[0] + 1), std::uint64_t(std::int64_t(e[3]) - e[2] + 1),
           std::uint64_t(std::int64_t(e[5]) - e[4] + 1), components, typeBytes + sizeof(float)});
      const std::string what = path + ": extent " + std::to_string(e[1] - e[0] + 1) + "×" +
                               std::to_string(e[3] - e[2] + 1) + "×" + std::to_string(e[5] - e[4] + 1) + " nodes" +
                               (components > 1 ? " × " + std::to_string(components) + " components" : std::string());
      if (Status st = memory::check(bytes, what); !st) return Status::badInput(prefixed(where, st.message()));
    }
  }
  if (slab) {
    int e[6] = {wholeExtent[0], wholeExtent[1], wholeExtent[2], wholeExtent[3], wholeExtent[4] + slab->storedBegin,
                wholeExtent[4] + slab->storedEnd - 1};
    reader->UpdateExtent(e);
  } else {
    reader->Update();
  }
  const std::string printed = stdCapture ? stdCapture->firstLine() : std::string();
  const bool metaComplained = stdCapture && stdCapture->complained();
  stdCapture.reset();
  if (capture.failed() || metaComplained) {
    return readFailure(where, path, "VTK could not read the file", capture, printed);
  }
  if (reader->GetErrorCode() != vtkErrorCode::NoError) {
    return readFailure(where, path,
                       "VTK could not read the file (" + errorCodeText(reader->GetErrorCode()) + ")",
                       capture, printed);
  }
  vtkImageData* image = vtkImageData::SafeDownCast(reader->GetOutputDataObject(0));
  if (image == nullptr) {
    return readFailure(where, path, "VTK produced no image data", capture, printed);
  }

  int extent[6];
  image->GetExtent(extent);
  if (slab) {  // the volume's geometry is the whole file's; its channels hold the slab
    if (extent[4] != wholeExtent[4] + slab->storedBegin || extent[5] != wholeExtent[4] + slab->storedEnd - 1)
      return readFailure(where, path, "VTK did not read the requested z slab", capture, printed);
    extent[4] = wholeExtent[4];
    extent[5] = wholeExtent[5];
  }
  glm::ivec3 dims(extent[1] - extent[0] + 1, extent[3] - extent[2] + 1,
                  extent[5] - extent[4] + 1);
  double sp[3], org[3];
  image->GetSpacing(sp);
  image->GetOrigin(org);
  // The first node is at origin + extent_min·spacing (VTK extents need not start at 0); a
  // direction matrix is applied below.
  glm::dvec3 spacing(sp[0], sp[1], sp[2]);
  glm::dvec3 origin(org[0] + extent[0] * sp[0], org[1] + extent[2] * sp[1],
                          org[2] + extent[4] * sp[2]);

  vtkPointData* pd = image->GetPointData();
  const int numArrays = pd != nullptr ? pd->GetNumberOfArrays() : 0;

  // vtkNrrdReader guesses that a fastest axis of 9 or fewer samples holds vector components
  // (sizes "5 4 3" become a 4×3×1 image of 5-component tuples, the first axis's spacing
  // dropped). For a 3-dimensional NRRD whose first axis is not declared a vector kind, undo
  // the guess: the tuples are stored x fastest, so the array read flat is the scalar volume.
  vtkDataArray* nrrdFlat = nullptr;
  if (format == Format::kNrrd && numArrays == 1 && pd->GetArray(0) != nullptr) {
    const NrrdAxes axes = readNrrdAxes(path);
    vtkDataArray* scalars = pd->GetArray(0);
    const int nc = scalars->GetNumberOfComponents();
    const bool spatialKind = axes.firstKind.empty() || axes.firstKind == "domain" ||
                             axes.firstKind == "space" || axes.firstKind == "???" ||
                             axes.firstKind == "none";
    if (axes.dimension == 3 && axes.sizes.size() == 3 && nc > 1 && axes.sizes[0] == nc &&
        axes.sizes[1] == dims.x && axes.sizes[2] == dims.y && dims.z == 1 && spatialKind) {
      dims = glm::ivec3(nc, dims.x, dims.y);
      spacing = glm::dvec3(axes.firstSpacing > 0 ? axes.firstSpacing : 1.0, sp[0], sp[1]);
      nrrdFlat = scalars;
    }
  }

  // The grid's axis directions: NRRD / MetaImage headers (VTK 9.1's readers keep only the
  // step lengths), or the image's Direction (.vti). Flips and permutations are applied so the
  // box is the scanner's; an oblique grid is refused (io/axis_alignment.h).
  std::optional<AxisAlignment> align;
  std::string orientation;
  const glm::ivec3 fileDims = dims;  // as stored; `dims` becomes the world-ordered grid's
  {
    std::optional<AxisFrame> frame;
    std::string source = "header";
    if (format == Format::kNrrd || format == Format::kMeta) {
      const HeaderOrientation h = readHeaderOrientation(path, format == Format::kNrrd);
      if (h.present) {
        frame = h.frame;
        if (!h.hasOrigin) frame->origin = origin;
      }
    } else if (vtkMatrix3x3* dm = image->GetDirectionMatrix(); dm != nullptr && !dm->IsIdentity()) {
      AxisFrame f;  // column m of Direction is axis m's unit direction
      for (int m = 0; m < 3; ++m)
        f.step[m] = glm::dvec3(dm->GetElement(0, m), dm->GetElement(1, m), dm->GetElement(2, m)) * spacing[m];
      f.origin = glm::dvec3(org[0], org[1], org[2]);
      for (int m = 0; m < 3; ++m) f.origin += double(extent[2 * m]) * f.step[m];
      frame = f;
      source = "image's Direction";
    }
    if (frame) {
      Expected<AxisAlignment> a = alignAxes(*frame, dims, prefixed(where, path));
      if (!a) return a.status();
      orientation = a->describe(source);
      dims = a->dims;
      spacing = a->spacing;
      origin = a->origin;
      if (!a->identity()) align = *a;
    }
  }
  if (Status st = validateGeometry(dims, spacing, origin, prefixed(where, path)); !st) return st;

  // Array names: the file's, or "value", "value1", ... for unnamed arrays (avoiding the names
  // of named ones). Channel names: the array name, or "name[c]" per component. Should two
  // channels end up with one name, the first in file order wins.
  std::vector<std::pair<vtkDataArray*, std::string>> arrays;
  std::set<std::string> arrayNames;
  for (int a = 0; a < numArrays; ++a) {
    vtkDataArray* array = pd->GetArray(a);  // null for non-numeric (string, variant) arrays
    if (array == nullptr || array->GetNumberOfComponents() < 1) continue;
    const char* rawName = array->GetName();
    std::string name = (formatHasNames && rawName != nullptr) ? std::string(rawName) : "";
    if (isSyntheticName(name)) name.clear();
    if (!name.empty()) arrayNames.insert(name);
    arrays.emplace_back(array, name);
  }
  int unnamed = 0;
  for (auto& [array, name] : arrays) {
    while (name.empty()) {
      std::string n = unnamed == 0 ? std::string("value") : "value" + std::to_string(unnamed);
      ++unnamed;
      if (arrayNames.insert(n).second) name = n;
    }
  }
  std::vector<ChannelSource> sources;
  std::set<std::string> channelNames;
  for (const auto& [array, name] : arrays) {
    const int nc = array->GetNumberOfComponents();
    if (nc == 1 || array == nrrdFlat) {
      if (channelNames.insert(name).second) sources.push_back({name, array, 0, array == nrrdFlat});
    } else {
      for (int c = 0; c < nc; ++c) {
        std::string cname = name + "[" + std::to_string(c) + "]";
        if (channelNames.insert(cname).second) sources.push_back({cname, array, c, false});
      }
    }
  }
  if (sources.empty()) {
    return Status::badInput(prefixed(where, path + ": no point-data arrays (nothing to load)"));
  }

  std::vector<const ChannelSource*> selected;
  if (channels.empty()) {
    for (const auto& s : sources) selected.push_back(&s);
  } else {
    std::set<std::string> seen;
    for (const auto& want : channels) {
      if (!seen.insert(want).second) continue;
      auto it = std::find_if(sources.begin(), sources.end(),
                             [&](const ChannelSource& s) { return s.name == want; });
      if (it == sources.end()) {
        std::string list;
        for (const auto& s : sources) list += (list.empty() ? "" : ", ") + s.name;
        return Status::badInput(
            prefixed(where, path + " has no channel '" + want + "'; it has: " + list));
      }
      selected.push_back(&*it);
    }
  }

  Volume volume;
  volume.dims = dims;
  volume.spacing = spacing;
  volume.origin = origin;
  volume.source = path;
  volume.orientation = orientation;
  const std::uint64_t n = slab ? std::uint64_t(dims.x) * std::uint64_t(dims.y) *
                                     std::uint64_t(slab->storedEnd - slab->storedBegin)
                              : volume.nodeCount();
  for (const ChannelSource* s : selected) {
    const std::uint64_t have =
        std::uint64_t(s->array->GetNumberOfTuples()) *
        (s->flat ? std::uint64_t(s->array->GetNumberOfComponents()) : std::uint64_t(1));
    if (have != n) {
      return Status::badInput(prefixed(
          where, path + ": array '" + s->name + "' has " + std::to_string(have) +
                     " values, expected " + std::to_string(n) + " (" + std::to_string(dims.x) +
                     "x" + std::to_string(dims.y) + "x" + std::to_string(dims.z) +
                     "); the file may be truncated"));
    }
    Channel ch;
    ch.name = s->name;
    ch.kind = FieldKind::kGrid;
    ch.data.resize(static_cast<std::size_t>(n));
    convertChannel(*s, static_cast<std::size_t>(n), ch.data.data());
    if (align) ch.data = applyAlignment(ch.data, fileDims, *align);
    if (slab) {  // §1.2 with the whole volume's finite range (reduced over the ranks)
      double lo = 0.0, hi = 0.0;
      finiteRange(ch.data, lo, hi);
      slabRequest->minMax("channel " + ch.name, lo, hi);
      sanitizeChannel(ch, lo, hi);
    } else {
      sanitizeChannel(ch);
    }
    volume.channels.push_back(std::move(ch));
  }
  if (slab) volume.slab = *slab;
  return volume;
}

}  // namespace peakcast::io
