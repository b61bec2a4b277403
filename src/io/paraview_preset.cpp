#include "io/paraview_preset.h"

#include <cmath>
#include <sstream>

#include "core/json_reader.h"

namespace peakcast::io {

namespace {

/// A flat array of numbers whose length is a multiple of `stride`.
std::vector<double> flatNumbers(const Json& v, std::size_t stride, const std::string& at, const char* layout) {
  if (!v.is_array() || v.empty() || v.size() % stride != 0) {
    std::ostringstream s;
    s << at << ": must be a non-empty flat array " << layout << " (a multiple of " << stride
      << " numbers), got " << (v.is_array() ? std::to_string(v.size()) + " values" : v.dump());
    throwInput(s.str());
  }
  std::vector<double> out;
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!v[i].is_number()) throwInput(at + "[" + std::to_string(i) + "]: must be a number, got " + v[i].dump());
    const double d = v[i].get<double>();
    if (!std::isfinite(d)) throwInput(at + "[" + std::to_string(i) + "]: must be finite");
    out.push_back(d);
  }
  return out;
}

}  // namespace

ParaViewPreset readParaViewPreset(const std::string& path, const std::optional<std::string>& name,
                                  const std::string& where) {
  Json doc;
  try {
    doc = parseJsonFile(path);
  } catch (const InputError& e) {
    throwInput(where + ": " + e.message);
  }
  const std::string file = where + ": " + path;
  std::vector<const Json*> presets;
  if (doc.is_array()) {
    for (const Json& p : doc) presets.push_back(&p);
  } else if (doc.is_object()) {
    presets.push_back(&doc);
  } else {
    throwInput(file + ": a ParaView preset file is a JSON array of presets or one preset object");
  }
  auto nameOf = [](const Json& p) {
    return p.is_object() && p.contains("Name") && p["Name"].is_string() ? p["Name"].get<std::string>()
                                                                          : std::string();
  };
  std::size_t pick = 0;
  if (name) {
    std::size_t found = presets.size();
    for (std::size_t i = 0; i < presets.size() && found == presets.size(); ++i)
      if (nameOf(*presets[i]) == *name) found = i;
    if (found == presets.size()) {
      std::string list;
      for (const Json* p : presets) list += (list.empty() ? "'" : ", '") + nameOf(*p) + "'";
      throwInput(file + ": no preset is named '" + *name + "' (the file has " + list + ")");
    }
    pick = found;
  } else if (presets.size() != 1) {
    std::string list;
    for (const Json* p : presets) list += (list.empty() ? "'" : ", '") + nameOf(*p) + "'";
    throwInput(where + ": " + path + " holds " + std::to_string(presets.size()) +
               " presets; pick one with transfer_function.name (" + (list.empty() ? "none" : list) + ")");
  }
  const Json& p = *presets[pick];
  std::ostringstream label;
  label << file << ": preset " << (doc.is_array() ? "[" + std::to_string(pick) + "]" : std::string());
  if (!nameOf(p).empty()) label << " '" << nameOf(p) << "'";
  const std::string at = label.str();
  if (!p.is_object()) throwInput(at + ": must be a JSON object");

  ParaViewPreset out;
  out.name = nameOf(p);
  if (p.contains("ColorSpace")) {
    const Json& cs = p["ColorSpace"];
    if (!cs.is_string()) throwInput(at + ".ColorSpace: must be a string, got " + cs.dump());
    if (cs.get<std::string>() != "RGB")
      throwInput(at + ".ColorSpace: '" + cs.get<std::string>() +
                 "' is not supported; only \"RGB\" interpolation is implemented (re-save the preset "
                 "with colour space RGB)");
  }
  if (!p.contains("RGBPoints"))
    throwInput(at + ".RGBPoints: missing (indexed/categorical presets are not supported)");
  const std::vector<double> rgb = flatNumbers(p["RGBPoints"], 4, at + ".RGBPoints", "[x, r, g, b, ...]");
  for (std::size_t i = 0; i < rgb.size(); i += 4)
    out.color.push_back({rgb[i], glm::dvec3(rgb[i + 1], rgb[i + 2], rgb[i + 3]), 0.5, 0.0});
  if (p.contains("Points")) {
    const std::vector<double> pts =
        flatNumbers(p["Points"], 4, at + ".Points", "[x, y, midpoint, sharpness, ...]");
    for (std::size_t i = 0; i < pts.size(); i += 4) out.opacity.push_back({pts[i], pts[i + 1], pts[i + 2], pts[i + 3]});
  }
  return out;
}

}  // namespace peakcast::io
