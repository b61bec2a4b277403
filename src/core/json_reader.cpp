#include "core/json_reader.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <fstream>
#include <sstream>
#include <vector>

namespace peakcast::io {

void throwInput(const std::string& message) { throw InputError{message}; }

Json parseJsonText(const std::string& text, const std::string& file) {
  try {
    return Json::parse(text);
  } catch (const Json::parse_error& e) {
    // Turn the byte offset into line:column for the user.
    std::size_t line = 1, col = 1;
    // e.byte is the 1-based position of the offending character.
    for (std::size_t i = 0; i + 1 < e.byte && i < text.size(); ++i) {
      if (text[i] == '\n') ++line, col = 1;
      else ++col;
    }
    std::ostringstream s;
    s << file << ":" << line << ":" << col << ": malformed JSON: " << e.what();
    throwInput(s.str());
  }
  catch (const Json::exception& e) {  // e.g. out_of_range: a number like 1e999 overflows
    throwInput(file + ": invalid JSON value: " + e.what());
  }
}

Json parseJsonFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throwInput(path + ": cannot open (no such file or not readable)");
  std::stringstream ss;
  ss << in.rdbuf();
  return parseJsonText(ss.str(), path);
}

JsonObject::JsonObject(const Json& j, std::string file, std::string path, Json* resolved)
    : j_(j), file_(std::move(file)), path_(std::move(path)), resolved_(resolved) {
  if (!j_.is_object())
    throwInput(file_ + ": " + (path_.empty() ? std::string("top level") : path_) +
               ": must be a JSON object");
  if (resolved_ && !resolved_->is_object()) *resolved_ = Json::object();
}

std::string JsonObject::where(const std::string& key) const {
  std::string p = path_;
  if (!key.empty()) p = p.empty() ? key : p + "." + key;
  return file_ + ": " + (p.empty() ? std::string("top level") : p);
}

void JsonObject::fail(const std::string& key, const std::string& message) const {
  throwInput(where(key) + ": " + message);
}

bool JsonObject::has(const std::string& key) const { return j_.contains(key); }

const Json* JsonObject::find(const std::string& key) {
  asked_.insert(key);
  auto it = j_.find(key);
  if (it == j_.end()) return nullptr;
  used_.insert(key);
  return &*it;
}

void JsonObject::resolve(const std::string& key, Json value) {
  if (resolved_) (*resolved_)[key] = std::move(value);
}

const Json& JsonObject::raw(const std::string& key) {
  const Json* v = find(key);
  if (!v) missing(key, "required field is missing");
  return *v;
}

std::optional<double> JsonObject::optionalNumber(const std::string& key) {
  const Json* v = find(key);
  if (!v || v->is_null()) return std::nullopt;
  if (!v->is_number()) fail(key, "must be a number, got " + v->dump());
  const double d = v->get<double>();
  if (!std::isfinite(d)) fail(key, "must be finite");
  resolve(key, d);
  return d;
}

double JsonObject::number(const std::string& key, std::optional<double> fallback) {
  if (auto v = optionalNumber(key)) return *v;
  if (!fallback) missing(key, "required number is missing");
  resolve(key, *fallback);
  return *fallback;
}

std::optional<long long> JsonObject::optionalInteger(const std::string& key, long long lo, long long hi) {
  const Json* v = find(key);
  if (!v || v->is_null()) return std::nullopt;
  if (!v->is_number_integer() && !(v->is_number_float() && std::floor(v->get<double>()) == v->get<double>()))
    fail(key, "must be an integer, got " + v->dump());
  if (v->is_number_float() && std::abs(v->get<double>()) > 9e15) fail(key, "integer out of range");
  const long long n = v->is_number_unsigned()
                          ? (v->get<unsigned long long>() > (unsigned long long)LLONG_MAX ? LLONG_MAX
                                                                                          : (long long)v->get<unsigned long long>())
                          : v->is_number_integer() ? v->get<long long>() : (long long)v->get<double>();
  if (n < lo || n > hi) {
    std::ostringstream s;
    s << where(key) << " = " << n << ": must lie in [" << lo << ", " << hi << "]";
    throwInput(s.str());
  }
  resolve(key, n);
  return n;
}

long long JsonObject::integer(const std::string& key, std::optional<long long> fallback, long long lo,
                              long long hi) {
  if (auto v = optionalInteger(key, lo, hi)) return *v;
  if (!fallback) missing(key, "required integer is missing");
  resolve(key, *fallback);
  return *fallback;
}

bool JsonObject::boolean(const std::string& key, std::optional<bool> fallback) {
  const Json* v = find(key);
  if (!v) {
    if (!fallback) missing(key, "required boolean is missing");
    resolve(key, *fallback);
    return *fallback;
  }
  if (!v->is_boolean()) fail(key, "must be true or false, got " + v->dump());
  resolve(key, v->get<bool>());
  return v->get<bool>();
}

std::string JsonObject::string(const std::string& key, std::optional<std::string> fallback) {
  const Json* v = find(key);
  if (!v) {
    if (!fallback) missing(key, "required string is missing");
    resolve(key, *fallback);
    return *fallback;
  }
  if (!v->is_string()) fail(key, "must be a string, got " + v->dump());
  resolve(key, v->get<std::string>());
  return v->get<std::string>();
}

std::string JsonObject::choice(const std::string& key, const std::vector<std::string>& choices,
                               std::optional<std::string> fallback) {
  const std::string s = string(key, fallback);
  for (const auto& c : choices)
    if (c == s) return s;
  std::string list;
  for (const auto& c : choices) list += (list.empty() ? "" : ", ") + c;
  fail(key, "'" + s + "' is not one of: " + list);
}

std::vector<double> JsonObject::numbers(const std::string& key, std::size_t minSize, std::size_t maxSize,
                                        std::optional<std::vector<double>> fallback) {
  const Json* v = find(key);
  if (!v) {
    if (!fallback) missing(key, "required array is missing");
    resolve(key, *fallback);
    return *fallback;
  }
  if (!v->is_array()) fail(key, "must be an array of numbers, got " + v->dump());
  if (v->size() < minSize || v->size() > maxSize) {
    std::ostringstream s;
    if (minSize == maxSize) s << "must have " << minSize << " numbers, has " << v->size();
    else s << "must have " << minSize << " to " << maxSize << " numbers, has " << v->size();
    fail(key, s.str());
  }
  std::vector<double> out;
  for (std::size_t i = 0; i < v->size(); ++i) {
    const Json& e = (*v)[i];
    if (!e.is_number()) fail(key + "[" + std::to_string(i) + "]", "must be a number, got " + e.dump());
    const double d = e.get<double>();
    if (!std::isfinite(d)) fail(key + "[" + std::to_string(i) + "]", "must be finite");
    out.push_back(d);
  }
  resolve(key, out);
  return out;
}

glm::dvec3 JsonObject::vec3(const std::string& key, std::optional<glm::dvec3> fallback) {
  std::optional<std::vector<double>> fb;
  if (fallback) fb = std::vector<double>{fallback->x, fallback->y, fallback->z};
  const auto v = numbers(key, 3, 3, fb);
  return {v[0], v[1], v[2]};
}

std::vector<std::string> JsonObject::strings(const std::string& key,
                                             std::optional<std::vector<std::string>> fallback) {
  const Json* v = find(key);
  if (!v) {
    if (!fallback) missing(key, "required array of strings is missing");
    resolve(key, *fallback);
    return *fallback;
  }
  if (!v->is_array()) fail(key, "must be an array of strings, got " + v->dump());
  std::vector<std::string> out;
  for (std::size_t i = 0; i < v->size(); ++i) {
    if (!(*v)[i].is_string()) fail(key + "[" + std::to_string(i) + "]", "must be a string");
    out.push_back((*v)[i].get<std::string>());
  }
  resolve(key, out);
  return out;
}

JsonObject JsonObject::object(const std::string& key) {
  const Json& v = raw(key);
  Json* sub = nullptr;
  if (resolved_) {
    (*resolved_)[key] = Json::object();
    sub = &(*resolved_)[key];
  }
  const std::string p = path_.empty() ? key : path_ + "." + key;
  return JsonObject(v, file_, p, sub);
}

namespace {

/// Optimal-string-alignment distance (an adjacent transposition counts as one edit).
std::size_t editDistance(const std::string& a, const std::string& b) {
  const std::size_t n = a.size(), m = b.size();
  std::vector<std::vector<std::size_t>> d(n + 1, std::vector<std::size_t>(m + 1));
  for (std::size_t i = 0; i <= n; ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= m; ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= n; ++i)
    for (std::size_t j = 1; j <= m; ++j) {
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + (a[i - 1] != b[j - 1])});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  return d[n][m];
}

/// Whether `typed` is close enough to `meant` to suggest it: ≤ 1 edit for short keys, ≤ 2 from
/// five characters on (so "transfer_fucntion" finds "transfer_function", "dt" finds nothing).
bool nearMiss(const std::string& typed, const std::string& meant) {
  if (typed == meant) return false;
  return editDistance(typed, meant) <= (meant.size() >= 5 ? 2u : 1u);
}

}  // namespace

void JsonObject::missing(const std::string& key, const std::string& message) const {
  for (auto it = j_.begin(); it != j_.end(); ++it)
    if (!used_.count(it.key()) && nearMiss(it.key(), key))
      fail(it.key(), "unknown key (did you mean '" + key + "'?)");
  fail(key, message);
}

void JsonObject::finish() const {
  for (auto it = j_.begin(); it != j_.end(); ++it) {
    if (!used_.count(it.key())) {
      std::string hint;
      for (const std::string& known : asked_)
        if (nearMiss(it.key(), known)) {
          hint = " (did you mean '" + known + "'?)";
          break;
        }
      fail(it.key(), "unknown key" + (hint.empty() ? std::string(" (docs/scene-format.md lists every key)") : hint));
    }
  }
}

}  // namespace peakcast::io
