// Classic NetCDF (CDF-1, CDF-2) header parsing and variable reads; see netcdf_reader.h.
#include "io/netcdf_reader.h"
#include "core/memory_budget.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

namespace peakcast::io::netcdf {

namespace {

namespace fs = std::filesystem;

constexpr std::uint32_t kTagDimension = 0x0A, kTagVariable = 0x0B, kTagAttribute = 0x0C;
constexpr std::uint32_t kStreaming = 0xFFFFFFFFu;
/// Guards against garbage headers asking for absurd allocations; real headers are far below.
constexpr std::uint64_t kMaxListEntries = 1u << 20;
constexpr std::uint64_t kMaxNameBytes = 1u << 16;

/// Sequential big-endian reads of the header, every read checked against the file size.
class Cursor {
 public:
  Cursor(const std::string& path, std::uint64_t size) : in_(path, std::ios::binary), path_(path), size_(size) {}
  bool ok() const { return bool(in_); }
  std::uint64_t pos() const { return pos_; }

  [[noreturn]] void fail(const std::string& what) const {
    std::ostringstream s;
    s << path_ << ": NetCDF header at byte " << pos_ << ": " << what;
    throw InputError{s.str()};
  }
  void need(std::uint64_t n, const char* what) {
    if (n > size_ - pos_) {
      std::ostringstream s;
      s << "file ends after " << size_ << " bytes while reading " << what << " (truncated?)";
      fail(s.str());
    }
  }
  void read(void* dst, std::uint64_t n, const char* what) {
    need(n, what);
    in_.read(static_cast<char*>(dst), std::streamsize(n));
    if (!in_) fail(std::string("read failed in ") + what);
    pos_ += n;
  }
  std::uint32_t u32(const char* what) {
    unsigned char b[4];
    read(b, 4, what);
    return (std::uint32_t(b[0]) << 24) | (std::uint32_t(b[1]) << 16) | (std::uint32_t(b[2]) << 8) | b[3];
  }
  std::uint64_t u64(const char* what) {
    const std::uint64_t hi = u32(what);
    return (hi << 32) | u32(what);
  }
  void skipPadding(std::uint64_t n, const char* what) {
    const std::uint64_t pad = (4 - n % 4) % 4;
    unsigned char b[4];
    read(b, pad, what);
  }
  std::string name(const char* what) {
    const std::uint64_t n = u32(what);
    if (n > kMaxNameBytes) fail(std::string(what) + ": name length " + std::to_string(n) + " is not plausible");
    std::string s(n, '\0');
    read(s.data(), n, what);
    skipPadding(n, what);
    return s;
  }

 private:
  std::ifstream in_;
  std::string path_;
  std::uint64_t size_ = 0, pos_ = 0;
};

double decode(NcType type, const unsigned char* p) {
  switch (type) {
    case NcType::kByte: return double(static_cast<signed char>(p[0]));
    case NcType::kChar: return double(p[0]);
    case NcType::kShort: return double(std::int16_t((std::uint16_t(p[0]) << 8) | p[1]));
    case NcType::kInt: return double(std::int32_t((std::uint32_t(p[0]) << 24) | (std::uint32_t(p[1]) << 16) |
                                                  (std::uint32_t(p[2]) << 8) | p[3]));
    case NcType::kFloat: {
      const std::uint32_t u = (std::uint32_t(p[0]) << 24) | (std::uint32_t(p[1]) << 16) | (std::uint32_t(p[2]) << 8) | p[3];
      float f;
      std::memcpy(&f, &u, 4);
      return double(f);
    }
    case NcType::kDouble: {
      std::uint64_t u = 0;
      for (int i = 0; i < 8; ++i) u = (u << 8) | p[i];
      double d;
      std::memcpy(&d, &u, 8);
      return d;
    }
  }
  return 0.0;
}

NcType readType(Cursor& c, const char* what) {
  const std::uint32_t t = c.u32(what);
  if (t < 1 || t > 6) {
    if (t >= 7 && t <= 11) c.fail(std::string(what) + ": type " + std::to_string(t) + " is a CDF-5 type (not supported)");
    c.fail(std::string(what) + ": unknown type code " + std::to_string(t));
  }
  return NcType(int(t));
}

std::uint64_t listCount(Cursor& c, std::uint32_t expectedTag, const char* what) {
  const std::uint32_t tag = c.u32(what);
  const std::uint64_t n = c.u32(what);
  if (tag == 0) {
    if (n != 0) c.fail(std::string(what) + ": an absent list must have 0 entries");
    return 0;
  }
  if (tag != expectedTag) c.fail(std::string(what) + ": expected tag " + std::to_string(expectedTag) + ", found " + std::to_string(tag));
  if (n > kMaxListEntries) c.fail(std::string(what) + ": " + std::to_string(n) + " entries is not plausible");
  return n;
}

std::vector<Attribute> readAttributes(Cursor& c, const char* what) {
  std::vector<Attribute> out;
  const std::uint64_t n = listCount(c, kTagAttribute, what);
  for (std::uint64_t i = 0; i < n; ++i) {
    Attribute a;
    a.name = c.name(what);
    a.type = readType(c, what);
    const std::uint64_t count = c.u32(what);
    const std::uint64_t bytes = count * std::uint64_t(ncTypeSize(a.type));
    c.need(bytes, what);
    std::vector<unsigned char> raw(bytes);
    c.read(raw.data(), bytes, what);
    c.skipPadding(bytes, what);
    if (a.type == NcType::kChar) {
      a.text.assign(raw.begin(), raw.end());
      while (!a.text.empty() && a.text.back() == '\0') a.text.pop_back();
    } else {
      for (std::uint64_t k = 0; k < count; ++k) a.values.push_back(decode(a.type, raw.data() + k * ncTypeSize(a.type)));
    }
    out.push_back(std::move(a));
  }
  return out;
}

}  // namespace

const char* ncTypeName(NcType type) {
  switch (type) {
    case NcType::kByte: return "byte";
    case NcType::kChar: return "char";
    case NcType::kShort: return "short";
    case NcType::kInt: return "int";
    case NcType::kFloat: return "float";
    case NcType::kDouble: return "double";
  }
  return "?";
}

int ncTypeSize(NcType type) {
  switch (type) {
    case NcType::kByte:
    case NcType::kChar: return 1;
    case NcType::kShort: return 2;
    case NcType::kInt:
    case NcType::kFloat: return 4;
    case NcType::kDouble: return 8;
  }
  return 1;
}

const Attribute* Variable::attribute(const std::string& n) const {
  for (const Attribute& a : attributes)
    if (a.name == n) return &a;
  return nullptr;
}

const Variable* File::find(const std::string& n) const {
  for (const Variable& v : variables)
    if (v.name == n) return &v;
  return nullptr;
}

std::vector<std::uint64_t> File::shape(const Variable& v) const {
  std::vector<std::uint64_t> s;
  for (int d : v.dims) s.push_back(dims[std::size_t(d)].length);
  return s;
}

std::string File::variableList() const {
  std::string s;
  for (const Variable& v : variables) s += (s.empty() ? "" : ", ") + v.name;
  return s.empty() ? std::string("(none)") : s;
}

namespace {

/// Bytes of one record's slab (record variables) or of all values (others).
std::uint64_t slabBytes(const File& f, const Variable& v) {
  std::uint64_t n = std::uint64_t(ncTypeSize(v.type));
  for (std::size_t k = v.isRecord ? 1 : 0; k < v.dims.size(); ++k) {
    const std::uint64_t len = f.dims[std::size_t(v.dims[k])].length;
    if (len != 0 && n > std::numeric_limits<std::uint64_t>::max() / len) return std::numeric_limits<std::uint64_t>::max();
    n *= len;
  }
  return n;
}

}  // namespace

Expected<File> readHeader(const std::string& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return Status::badInput(path + ": no such file");
  File f;
  f.path = path;
  f.fileSize = fs::file_size(path, ec);
  if (ec) return Status::badInput(path + ": cannot stat: " + ec.message());
  try {
    Cursor c(path, f.fileSize);
    if (!c.ok()) return Status::badInput(path + ": cannot open for reading");
    unsigned char magic[4] = {0, 0, 0, 0};
    if (f.fileSize < 4) return Status::badInput(path + ": " + std::to_string(f.fileSize) + " bytes is too short for a NetCDF file");
    c.read(magic, 4, "magic");
    if (magic[0] == 0x89 && magic[1] == 'H' && magic[2] == 'D' && magic[3] == 'F')
      return Status::badInput(path + ": a NetCDF-4 (HDF5) file; only classic NetCDF (CDF-1, CDF-2) is read "
                                     "(convert it with `nccopy -k classic`)");
    if (magic[0] != 'C' || magic[1] != 'D' || magic[2] != 'F')
      return Status::badInput(path + ": not a NetCDF file (no \"CDF\" magic)");
    if (magic[3] == 5) return Status::badInput(path + ": a CDF-5 file; only classic NetCDF (CDF-1, CDF-2) is read");
    if (magic[3] != 1 && magic[3] != 2)
      return Status::badInput(path + ": unknown NetCDF version byte " + std::to_string(int(magic[3])));
    f.version = magic[3];
    const std::uint32_t numrecs = c.u32("numrecs");

    const std::uint64_t nd = listCount(c, kTagDimension, "dimension list");
    int recordDim = -1;
    for (std::uint64_t i = 0; i < nd; ++i) {
      Dimension d;
      d.name = c.name("dimension name");
      d.length = c.u32("dimension length");
      if (d.length == 0) {
        if (recordDim >= 0) c.fail("dimension '" + d.name + "': a second record (unlimited) dimension");
        d.isRecord = true;
        recordDim = int(i);
      }
      f.dims.push_back(std::move(d));
    }
    f.attributes = readAttributes(c, "global attributes");
    const std::uint64_t nv = listCount(c, kTagVariable, "variable list");
    for (std::uint64_t i = 0; i < nv; ++i) {
      Variable v;
      v.name = c.name("variable name");
      const std::uint64_t rank = c.u32("variable rank");
      if (rank > 1024) c.fail("variable '" + v.name + "': rank " + std::to_string(rank) + " is not plausible");
      for (std::uint64_t k = 0; k < rank; ++k) {
        const std::uint32_t id = c.u32("dimension id");
        if (id >= f.dims.size())
          c.fail("variable '" + v.name + "': dimension id " + std::to_string(id) + " does not exist (" +
                 std::to_string(f.dims.size()) + " dimensions)");
        if (int(id) == recordDim && k != 0) c.fail("variable '" + v.name + "': the record dimension must come first");
        v.dims.push_back(int(id));
      }
      v.isRecord = !v.dims.empty() && v.dims[0] == recordDim;
      v.attributes = readAttributes(c, "variable attributes");
      v.type = readType(c, "variable type");
      v.vsize = c.u32("variable size");
      v.begin = f.version == 1 ? c.u32("variable begin") : c.u64("variable begin");
      f.variables.push_back(std::move(v));
    }
    const std::uint64_t headerEnd = c.pos();

    // Record layout: one record holds every record variable's slab; a lone record variable
    // is not padded (NetCDF format specification).
    int recordVars = 0;
    for (const Variable& v : f.variables) recordVars += v.isRecord;
    for (const Variable& v : f.variables)
      if (v.isRecord) f.recordSize += recordVars == 1 ? slabBytes(f, v) : ((slabBytes(f, v) + 3) / 4) * 4;
    if (numrecs == kStreaming) {
      std::uint64_t first = std::numeric_limits<std::uint64_t>::max();
      for (const Variable& v : f.variables)
        if (v.isRecord) first = std::min(first, v.begin);
      f.numRecords = (recordVars == 0 || f.recordSize == 0 || first > f.fileSize) ? 0 : (f.fileSize - first) / f.recordSize;
    } else {
      f.numRecords = numrecs;
    }
    if (recordDim >= 0) f.dims[std::size_t(recordDim)].length = f.numRecords;

    for (const Variable& v : f.variables) {
      if (v.begin < headerEnd) {
        std::ostringstream s;
        s << path << ": variable '" << v.name << "': data offset " << v.begin << " lies inside the header (which ends at byte "
          << headerEnd << ")";
        return Status::badInput(s.str());
      }
      const std::uint64_t slab = slabBytes(f, v);
      std::uint64_t end = v.begin;
      if (!v.isRecord) end += slab;
      else if (f.numRecords > 0) end += (f.numRecords - 1) * f.recordSize + slab;
      if (slab == std::numeric_limits<std::uint64_t>::max() || end < v.begin || end > f.fileSize) {
        std::ostringstream s;
        s << path << ": variable '" << v.name << "' needs bytes up to " << end << ", but the file holds " << f.fileSize
          << " (truncated?)";
        return Status::badInput(s.str());
      }
    }
    return f;
  } catch (const InputError& e) {
    return Status::badInput(e.message);
  }
}

Expected<std::vector<double>> readValues(const File& file, const Variable& v) {
  std::ifstream in(file.path, std::ios::binary);
  if (!in) return Status::badInput(file.path + ": cannot open for reading");
  const std::uint64_t slab = slabBytes(file, v);
  const std::uint64_t records = v.isRecord ? file.numRecords : 1;
  const int size = ncTypeSize(v.type);
  // The declared shape against the memory budget before anything is allocated for it.
  if (Status s = memory::check(memory::checkedAdd(memory::checkedProduct({slab / std::uint64_t(size), records, sizeof(double)})
                                                      .value_or(~std::uint64_t(0)),
                                                  slab),
                               file.path + ": variable '" + v.name + "'");
      !s)
    return s;
  std::vector<double> out;
  out.reserve(std::size_t(slab / std::uint64_t(size) * records));
  std::vector<unsigned char> bytes(slab);
  for (std::uint64_t r = 0; r < records; ++r) {
    in.seekg(std::streamoff(v.begin + r * file.recordSize));
    in.read(reinterpret_cast<char*>(bytes.data()), std::streamsize(slab));
    if (!in) return Status::badInput(file.path + ": variable '" + v.name + "': short read (file changed or truncated?)");
    for (std::uint64_t k = 0; k < slab; k += std::uint64_t(size)) out.push_back(decode(v.type, bytes.data() + k));
  }
  return out;
}

Expected<std::vector<double>> readPhysicalValues(const File& file, const Variable& v, std::uint64_t* missing) {
  Expected<std::vector<double>> values = readValues(file, v);
  if (!values) return values;
  // Compare in the variable's own type (a float variable's missing_value may be stored as a
  // double attribute).
  auto asStored = [&](double x) { return v.type == NcType::kFloat ? double(float(x)) : x; };
  std::vector<double> sentinels;
  for (const char* name : {"missing_value", "_FillValue"})
    if (const Attribute* a = v.attribute(name))
      for (double x : a->values) sentinels.push_back(asStored(x));
  double lo = -std::numeric_limits<double>::infinity(), hi = std::numeric_limits<double>::infinity();
  if (const Attribute* a = v.attribute("valid_range"); a && a->values.size() == 2) lo = a->values[0], hi = a->values[1];
  if (const Attribute* a = v.attribute("valid_min"); a && a->values.size() == 1) lo = a->values[0];
  if (const Attribute* a = v.attribute("valid_max"); a && a->values.size() == 1) hi = a->values[0];
  double scale = 1.0, offset = 0.0;
  if (const Attribute* a = v.attribute("scale_factor"); a && a->values.size() == 1) scale = a->values[0];
  if (const Attribute* a = v.attribute("add_offset"); a && a->values.size() == 1) offset = a->values[0];
  std::uint64_t count = 0;
  for (double& x : *values) {
    const bool isMissing = std::isnan(x) || std::find(sentinels.begin(), sentinels.end(), x) != sentinels.end() ||
                           x < lo || x > hi;
    if (isMissing) {
      x = std::numeric_limits<double>::quiet_NaN();
      ++count;
    } else if (scale != 1.0 || offset != 0.0) {
      x = x * scale + offset;
    }
  }
  if (missing) *missing = count;
  return values;
}

}  // namespace peakcast::io::netcdf
