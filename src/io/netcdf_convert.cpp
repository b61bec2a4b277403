// Classic NetCDF → peakcast volume (convert.h). Reads with io/netcdf_reader.h, no VTK.
//
// Every field must have the same three dimensions after dropping those of length 1 (a
// single time step, say); the last dimension becomes x (fastest in the file and in a Volume),
// the first z. World units are grid indices: spacing (1, 1, 1), origin 0, whatever the
// coordinate variables say, because NetCDF axes mix units (degrees, metres) and are often
// uneven (Levitus' 20 depth levels run from 0 to 5000 m in steps of 10 to 1000 m). Each axis'
// coordinate values are recorded in the provenance instead, so a user can map an index back.
// Missing data (missing_value, _FillValue, valid range; §netcdf_reader.h) become NaN, and a
// "mask" channel marks the nodes where every converted field has a value.
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "io/convert.h"
#include "io/netcdf_reader.h"

namespace peakcast::io {

namespace {

using netcdf::File;
using netcdf::NcType;
using netcdf::Variable;

/// Dimension indices of `v` without the ones of length 1, slowest first.
std::vector<int> squeezedDims(const File& f, const Variable& v) {
  std::vector<int> out;
  for (int d : v.dims)
    if (f.dims[std::size_t(d)].length != 1) out.push_back(d);
  return out;
}

std::string describeDims(const File& f, const std::vector<int>& dims) {
  std::ostringstream s;
  s << "(";
  for (std::size_t k = 0; k < dims.size(); ++k)
    s << (k ? ", " : "") << f.dims[std::size_t(dims[k])].name << " " << f.dims[std::size_t(dims[k])].length;
  s << ")";
  return s.str();
}

Json attributeJson(const netcdf::Attribute& a) {
  if (a.type == NcType::kChar) return a.text;
  if (a.values.size() == 1) return a.values[0];
  return a.values;
}

/// The coordinate variable of dimension `d` (1-D, same name), described for the provenance.
Json axisJson(const File& f, int d, const char* axis) {
  const netcdf::Dimension& dim = f.dims[std::size_t(d)];
  Json j{{"axis", axis}, {"dimension", dim.name}, {"length", dim.length}, {"world", "grid index (spacing 1, origin 0)"}};
  const Variable* c = f.find(dim.name);
  if (c == nullptr || c->dims.size() != 1 || c->dims[0] != d || c->type == NcType::kChar) return j;
  Expected<std::vector<double>> values = netcdf::readValues(f, *c);
  if (!values || values->empty()) return j;
  j["coordinate_variable"] = c->name;
  for (const char* key : {"units", "positive", "point_spacing"})
    if (const netcdf::Attribute* a = c->attribute(key)) j[key] = attributeJson(*a);
  const std::vector<double>& x = *values;
  j["first"] = x.front();
  j["last"] = x.back();
  bool even = true;
  const double step = x.size() > 1 ? x[1] - x[0] : 0.0;
  for (std::size_t i = 2; i < x.size(); ++i)
    even = even && std::abs((x[i] - x[i - 1]) - step) <= 1e-9 * std::max(1.0, std::abs(step));
  j["even"] = even;
  if (even) j["step"] = step;
  else j["values"] = x;
  return j;
}

}  // namespace

Expected<Converted> convertNetcdf(const std::string& path, const ConvertOptions& options) {
  Expected<File> header = netcdf::readHeader(path);
  if (!header) return header.status();
  const File& f = *header;

  std::vector<const Variable*> fields;
  if (options.fields.empty()) {
    for (const Variable& v : f.variables)
      if (v.type != NcType::kChar && squeezedDims(f, v).size() == 3) fields.push_back(&v);
    if (fields.empty())
      return Status::badInput(path + ": no variable with three dimensions (of length > 1); variables: " + f.variableList());
  } else {
    for (const std::string& name : options.fields) {
      const Variable* v = f.find(name);
      if (v == nullptr)
        return Status::badInput(path + ": variable '" + name + "' not found; the file has: " + f.variableList());
      if (v->type == NcType::kChar) return Status::badInput(path + ": variable '" + name + "' is text (char), not numbers");
      fields.push_back(v);
    }
  }
  const std::vector<int> dims = squeezedDims(f, *fields[0]);
  for (const Variable* v : fields) {
    const std::vector<int> d = squeezedDims(f, *v);
    if (d.size() != 3)
      return Status::badInput(path + ": variable '" + v->name + "' has dims " + describeDims(f, d) +
                              "; a volume needs exactly three of length > 1");
    if (d != dims)
      return Status::badInput(path + ": variable '" + v->name + "' has dims " + describeDims(f, d) + ", but '" +
                              fields[0]->name + "' has " + describeDims(f, dims) + "; every field needs the same grid");
  }
  for (const Variable* v : fields)
    if (v->name == "mask") return Status::badInput(path + ": variable 'mask': the name is taken by the mask channel");

  Converted out;
  Volume& vol = out.volume;
  for (int m = 0; m < 3; ++m) {
    const std::uint64_t len = f.dims[std::size_t(dims[std::size_t(2 - m)])].length;
    if (len > std::uint64_t(std::numeric_limits<int>::max()))
      return Status::badInput(path + ": dimension '" + f.dims[std::size_t(dims[std::size_t(2 - m)])].name + "' is too long");
    vol.dims[m] = int(len);
  }
  if (Status s = validateGeometry(vol.dims, vol.spacing, vol.origin, path + ": dims"); !s) return s;
  if (Status s = checkExpectedDims(path, vol.dims, options); !s) return s;

  Json fieldInfo = Json::array();
  std::vector<int> valueChannels;
  for (const Variable* v : fields) {
    std::uint64_t missing = 0;
    Expected<std::vector<double>> values = netcdf::readPhysicalValues(f, *v, &missing);
    if (!values) return values.status();
    if (values->size() != vol.nodeCount())
      return Status::badInput(path + ": variable '" + v->name + "' holds " + std::to_string(values->size()) +
                              " values, its dims " + std::to_string(vol.nodeCount()));
    Channel c;
    c.name = v->name;
    c.kind = FieldKind::kGrid;
    c.data.resize(values->size());
    std::uint64_t nonFinite = 0;
    for (std::size_t i = 0; i < values->size(); ++i) {
      const float x = float((*values)[i]);
      if (!std::isfinite(x)) {  // NaN stays NaN; a value beyond float's range is no value either
        c.data[i] = std::numeric_limits<float>::quiet_NaN();
        ++nonFinite;
      } else {
        c.data[i] = x;
      }
    }
    setFiniteRange(c);
    Json info{{"name", v->name}, {"source_variable", v->name}, {"netcdf_type", netcdf::ncTypeName(v->type)},
              {"missing", nonFinite}, {"finite_range", {c.lo, c.hi}}};
    for (const char* key : {"long_name", "units", "missing_value", "_FillValue", "scale_factor", "add_offset"})
      if (const netcdf::Attribute* a = v->attribute(key)) info[key] = attributeJson(*a);
    fieldInfo.push_back(info);
    valueChannels.push_back(int(vol.channels.size()));
    vol.channels.push_back(std::move(c));
  }
  std::uint64_t masked = 0;
  bool anyMissing = false;
  for (const Json& j : fieldInfo) anyMissing = anyMissing || j["missing"].get<std::uint64_t>() > 0;
  if (anyMissing) masked = appendMask(vol, valueChannels);
  vol.source = path;

  Json& p = out.provenance;
  p["reader"] = "peakcast classic NetCDF reader (src/io/netcdf_reader.cpp)";
  p["source_format"] = f.version == 1 ? "NetCDF classic (CDF-1)" : "NetCDF 64-bit offset (CDF-2)";
  p["fields"] = fieldInfo;
  p["axes"] = {axisJson(f, dims[2], "x"), axisJson(f, dims[1], "y"), axisJson(f, dims[0], "z")};
  if (anyMissing)
    p["mask"] = {{"channel", "mask"}, {"meaning", "1 where every field has a value, 0 where any is missing"},
                 {"masked_nodes", masked}, {"value_channels_there", "NaN (peakcast replaces NaN by the channel's lo at load, docs/algorithms.md §1.2)"}};
  for (const netcdf::Attribute& a : f.attributes) p["global_attributes"][a.name] = attributeJson(a);
  return out;
}

}  // namespace peakcast::io
