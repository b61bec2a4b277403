// peakcast — a small reader of classic NetCDF files (CDF-1 "classic" and CDF-2 "64-bit
// offset"; the format of Ferret's .cdf data sets). It parses the header (dimensions,
// attributes, variables) and reads one variable's values as double. NetCDF-4 (HDF5) and
// CDF-5 files are refused with a message that says so.
//
// Format (NetCDF User Guide, "File Format Specification"): big-endian throughout; a header
// "CDF" version numrecs dim_list gatt_list var_list, then the data. A variable's values are
// row-major (its last dimension varies fastest); record variables (first dimension of length
// 0 in the header, the "unlimited" one) store one slab per record, the slabs of all record
// variables interleaved.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "peakcast/status.h"

namespace peakcast::io::netcdf {

enum class NcType : int { kByte = 1, kChar = 2, kShort = 3, kInt = 4, kFloat = 5, kDouble = 6 };
const char* ncTypeName(NcType type);
int ncTypeSize(NcType type);

struct Attribute {
  std::string name;
  NcType type = NcType::kChar;
  std::string text;            ///< kChar values
  std::vector<double> values;  ///< numeric values
};

struct Dimension {
  std::string name;
  std::uint64_t length = 0;  ///< for the record dimension: the file's number of records
  bool isRecord = false;
};

struct Variable {
  std::string name;
  std::vector<int> dims;  ///< indices into File::dims, slowest first
  std::vector<Attribute> attributes;
  NcType type = NcType::kFloat;
  std::uint64_t vsize = 0;  ///< bytes per record (record variables) or in all, as the header says
  std::uint64_t begin = 0;  ///< file offset of the first value
  bool isRecord = false;

  const Attribute* attribute(const std::string& name) const;
};

struct File {
  std::string path;
  int version = 1;  ///< 1 classic, 2 64-bit offset
  std::uint64_t numRecords = 0;
  std::uint64_t fileSize = 0;
  std::uint64_t recordSize = 0;  ///< bytes between consecutive records of one record variable
  std::vector<Dimension> dims;
  std::vector<Attribute> attributes;
  std::vector<Variable> variables;

  const Variable* find(const std::string& name) const;
  /// Lengths of the variable's dimensions, slowest first.
  std::vector<std::uint64_t> shape(const Variable& v) const;
  /// Names of the variables, in file order, ", "-separated (for messages).
  std::string variableList() const;
};

/// Reads and checks the header of `path`. Every variable's data must lie inside the file
/// (a truncated file is kBadInput naming the variable and the byte counts).
Expected<File> readHeader(const std::string& path);

/// Reads every value of `v` as double, in file order (last dimension fastest; records in
/// order). No attribute (missing_value, scale_factor, ...) is applied.
Expected<std::vector<double>> readValues(const File& file, const Variable& v);

/// Values of `v` with its missing-data attributes applied (CF / NetCDF conventions): values
/// equal to missing_value or _FillValue, or outside valid_min / valid_max / valid_range,
/// become NaN; then scale_factor and add_offset are applied. Returns how many became NaN in
/// `missing` when it is not null.
Expected<std::vector<double>> readPhysicalValues(const File& file, const Variable& v,
                                                 std::uint64_t* missing = nullptr);

}  // namespace peakcast::io::netcdf
