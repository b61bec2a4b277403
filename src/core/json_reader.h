// peakcast — strict JSON object reading: every field is typed, range-checked and named in
// errors ("scene.json: camera.fov_deg: ..."), unknown keys are errors (pbrt's ReportUnused),
// and every value used — given or defaulted — is recorded into a resolved copy.
#pragma once

#include <cmath>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <glm/vec3.hpp>
#include <nlohmann/json.hpp>

#include "peakcast/enum_names.h"
#include "peakcast/status.h"

namespace peakcast::io {

// std::map-backed, so pointers to nested resolved objects stay valid as keys are added.
using Json = nlohmann::json;

/// Parses `text` as JSON; a syntax error throws InputError naming `file`, line and column.
Json parseJsonText(const std::string& text, const std::string& file);
/// Reads and parses a file; a missing file throws InputError.
Json parseJsonFile(const std::string& path);

class JsonObject {
 public:
  /// `path` is the dotted location of this object ("camera"); `file` the file it came from.
  /// Throws InputError if `j` is not an object. Defaults and given values are written into
  /// `resolved` (an object) when it is not null.
  JsonObject(const Json& j, std::string file, std::string path, Json* resolved);

  bool has(const std::string& key) const;

  double number(const std::string& key, std::optional<double> fallback = std::nullopt);
  std::optional<double> optionalNumber(const std::string& key);
  long long integer(const std::string& key, std::optional<long long> fallback = std::nullopt,
                    long long lo = LLONG_MIN, long long hi = LLONG_MAX);
  std::optional<long long> optionalInteger(const std::string& key, long long lo = LLONG_MIN,
                                           long long hi = LLONG_MAX);
  bool boolean(const std::string& key, std::optional<bool> fallback = std::nullopt);
  std::string string(const std::string& key, std::optional<std::string> fallback = std::nullopt);
  /// A string that must be one of `choices`.
  std::string choice(const std::string& key, const std::vector<std::string>& choices,
                     std::optional<std::string> fallback = std::nullopt);
  /// An option enum by its name table (peakcast/enum_names.h): one of E's names, `fallback`'s
  /// when the key is absent.
  template <class E>
  E enumChoice(const std::string& key, E fallback) {
    return *parseEnumName<E>(choice(key, enumNameList<E>(), std::string(enumName(fallback))));
  }
  std::vector<double> numbers(const std::string& key, std::size_t minSize, std::size_t maxSize,
                              std::optional<std::vector<double>> fallback = std::nullopt);
  glm::dvec3 vec3(const std::string& key, std::optional<glm::dvec3> fallback = std::nullopt);
  std::vector<std::string> strings(const std::string& key,
                                   std::optional<std::vector<std::string>> fallback = std::nullopt);

  /// A nested object; its resolved copy goes under the same key.
  JsonObject object(const std::string& key);
  /// A raw value (marked as used); the caller records its resolved form with resolve().
  const Json& raw(const std::string& key);
  void resolve(const std::string& key, Json value);

  /// "file: path.key" for messages about `key`.
  std::string where(const std::string& key = "") const;
  [[noreturn]] void fail(const std::string& key, const std::string& message) const;

  /// Throws InputError if the object holds keys that were never read.
  void finish() const;

 private:
  const Json* find(const std::string& key);
  /// A required key is absent: when an unread key of this object is a near miss of it (a
  /// typo), names that key instead ("unknown key 'x' (did you mean 'key'?)").
  [[noreturn]] void missing(const std::string& key, const std::string& message) const;
  const Json& j_;
  std::string file_, path_;
  Json* resolved_;
  std::set<std::string> used_;
  std::set<std::string> asked_;  ///< every key read or looked for (for finish()'s suggestions)
};

/// JSON has no infinity or NaN: a non-finite number is written as null.
inline Json finiteOrNull(double v) { return std::isfinite(v) ? Json(v) : Json(); }

/// "file: message" as InputError.
[[noreturn]] void throwInput(const std::string& message);

}  // namespace peakcast::io
