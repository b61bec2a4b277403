// A tiny classic NetCDF (CDF-1 / CDF-2) writer for tests: hand-made files with known bytes,
// written straight from the format specification (big-endian, 4-byte padding), independent
// of the reader under test.
#pragma once

#include <cstdint>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

namespace peakcast::test::nc {

struct Att {
  std::string name;
  int type;                    ///< 2 char, 5 float, 6 double, 3 short, 4 int
  std::string text;            ///< type 2
  std::vector<double> values;  ///< numeric types
};

struct Var {
  std::string name;
  std::vector<int> dims;
  int type = 5;  ///< 1 byte, 3 short, 4 int, 5 float, 6 double
  std::vector<double> values;  ///< all values, file order (records in order)
  std::vector<Att> atts;
};

struct Dim {
  std::string name;
  std::uint32_t length;  ///< 0: the record dimension
};

inline int typeSize(int t) { return t == 1 || t == 2 ? 1 : t == 3 ? 2 : t == 6 ? 8 : 4; }

class Bytes {
 public:
  std::vector<unsigned char> b;
  void u32(std::uint32_t v) {
    for (int s = 24; s >= 0; s -= 8) b.push_back(static_cast<unsigned char>(v >> s));
  }
  void u64(std::uint64_t v) {
    u32(std::uint32_t(v >> 32));
    u32(std::uint32_t(v));
  }
  void pad() {
    while (b.size() % 4) b.push_back(0);
  }
  void name(const std::string& s) {
    u32(std::uint32_t(s.size()));
    b.insert(b.end(), s.begin(), s.end());
    pad();
  }
  void value(int type, double v) {
    switch (type) {
      case 1: b.push_back(static_cast<unsigned char>(static_cast<signed char>(v))); break;
      case 3: {
        const auto s = static_cast<std::uint16_t>(static_cast<std::int16_t>(v));
        b.push_back(static_cast<unsigned char>(s >> 8));
        b.push_back(static_cast<unsigned char>(s));
        break;
      }
      case 4: u32(static_cast<std::uint32_t>(static_cast<std::int32_t>(v))); break;
      case 5: {
        const float f = float(v);
        std::uint32_t u;
        std::memcpy(&u, &f, 4);
        u32(u);
        break;
      }
      case 6: {
        std::uint64_t u;
        std::memcpy(&u, &v, 8);
        u64(u);
        break;
      }
    }
  }
  void atts(const std::vector<Att>& list) {
    if (list.empty()) {
      u32(0);
      u32(0);
      return;
    }
    u32(0x0C);
    u32(std::uint32_t(list.size()));
    for (const Att& a : list) {
      name(a.name);
      u32(std::uint32_t(a.type));
      if (a.type == 2) {
        u32(std::uint32_t(a.text.size()));
        b.insert(b.end(), a.text.begin(), a.text.end());
      } else {
        u32(std::uint32_t(a.values.size()));
        for (double v : a.values) value(a.type, v);
      }
      pad();
    }
  }
};

/// The bytes of a classic NetCDF file. `records` is the number of records (record variables
/// have values.size() = records × slab). `version` 1 or 2.
inline std::vector<unsigned char> build(const std::vector<Dim>& dims, const std::vector<Var>& vars, std::uint32_t records = 0,
                                        int version = 1, const std::vector<Att>& globals = {}) {
  auto isRecord = [&](const Var& v) { return !v.dims.empty() && dims[std::size_t(v.dims[0])].length == 0; };
  auto slab = [&](const Var& v) {
    std::uint64_t n = std::uint64_t(typeSize(v.type));
    for (std::size_t k = isRecord(v) ? 1 : 0; k < v.dims.size(); ++k) n *= dims[std::size_t(v.dims[k])].length;
    return n;
  };
  auto padded = [](std::uint64_t n) { return (n + 3) / 4 * 4; };
  // Header with placeholder begins; its size does not depend on their values.
  auto header = [&](const std::vector<std::uint64_t>& begins) {
    Bytes h;
    h.b = {'C', 'D', 'F', static_cast<unsigned char>(version)};
    h.u32(records);
    if (dims.empty()) {
      h.u32(0);
      h.u32(0);
    } else {
      h.u32(0x0A);
      h.u32(std::uint32_t(dims.size()));
      for (const Dim& d : dims) {
        h.name(d.name);
        h.u32(d.length);
      }
    }
    h.atts(globals);
    if (vars.empty()) {
      h.u32(0);
      h.u32(0);
    } else {
      h.u32(0x0B);
      h.u32(std::uint32_t(vars.size()));
      for (std::size_t i = 0; i < vars.size(); ++i) {
        const Var& v = vars[i];
        h.name(v.name);
        h.u32(std::uint32_t(v.dims.size()));
        for (int d : v.dims) h.u32(std::uint32_t(d));
        h.atts(v.atts);
        h.u32(std::uint32_t(v.type));
        h.u32(std::uint32_t(padded(slab(v))));
        if (version == 1) h.u32(std::uint32_t(begins[i]));
        else h.u64(begins[i]);
      }
    }
    return h;
  };
  std::vector<std::uint64_t> begins(vars.size(), 0);
  const std::uint64_t headerSize = header(begins).b.size();
  int recordVars = 0;
  for (const Var& v : vars) recordVars += isRecord(v);
  std::uint64_t at = headerSize;
  for (std::size_t i = 0; i < vars.size(); ++i)
    if (!isRecord(vars[i])) begins[i] = at, at += padded(slab(vars[i]));
  std::uint64_t recordSize = 0;
  for (std::size_t i = 0; i < vars.size(); ++i)
    if (isRecord(vars[i])) begins[i] = at + recordSize, recordSize += recordVars == 1 ? slab(vars[i]) : padded(slab(vars[i]));
  Bytes out = header(begins);
  for (const Var& v : vars) {
    if (isRecord(v)) continue;
    for (double x : v.values) out.value(v.type, x);
    out.pad();
  }
  for (std::uint32_t r = 0; r < records; ++r)
    for (const Var& v : vars) {
      if (!isRecord(v)) continue;
      const std::uint64_t per = slab(v) / std::uint64_t(typeSize(v.type));
      for (std::uint64_t k = 0; k < per; ++k) out.value(v.type, v.values[std::size_t(r * per + k)]);
      if (recordVars > 1) out.pad();
    }
  return out.b;
}

inline void write(const std::string& path, const std::vector<unsigned char>& bytes) {
  std::ofstream f(path, std::ios::binary);
  f.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
}

}  // namespace peakcast::test::nc
