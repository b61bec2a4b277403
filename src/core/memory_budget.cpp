#include "core/memory_budget.h"

#include <unistd.h>

#include <atomic>
#include <cctype>
#include <cstdio>
#include <limits>

namespace peakcast::memory {

namespace {
std::atomic<std::uint64_t> gBudget{0};  ///< 0: the default
}

std::uint64_t physicalBytes() {
  const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGE_SIZE);
  if (pages <= 0 || page <= 0) return 0;
  return checkedMul(std::uint64_t(pages), std::uint64_t(page)).value_or(std::numeric_limits<std::uint64_t>::max());
}

std::uint64_t defaultBudget() {
  const std::uint64_t phys = physicalBytes();
  return phys ? phys / 2 : std::uint64_t(4) << 30;
}

std::uint64_t budget() {
  const std::uint64_t b = gBudget.load(std::memory_order_relaxed);
  return b ? b : defaultBudget();
}

void setBudget(std::uint64_t bytes) { gBudget.store(bytes); }

Expected<std::uint64_t> parseSize(const std::string& text, const std::string& flag) {
  const auto bad = [&](const std::string& why) {
    return Status::badInput(flag + ": '" + text + "' " + why +
                            " (a whole number of bytes, or with a suffix K, M, G or T, e.g. 512M, 8G)");
  };
  std::size_t i = 0;
  std::uint64_t v = 0;
  while (i < text.size() && std::isdigit(static_cast<unsigned char>(text[i]))) {
    const std::optional<std::uint64_t> next = checkedAdd(checkedMul(v, 10).value_or(~0ull), std::uint64_t(text[i] - '0'));
    if (!next || *next == ~0ull) return bad("overflows 64 bits");
    v = *next;
    ++i;
  }
  if (i == 0) return bad("is not a size");
  std::string suffix;
  for (; i < text.size(); ++i) suffix += char(std::toupper(static_cast<unsigned char>(text[i])));
  int shift = 0;
  std::string unit = suffix;
  if (!unit.empty() && std::string("KMGT").find(unit[0]) != std::string::npos) {
    shift = 10 * (1 + int(std::string("KMGT").find(unit[0])));
    unit = unit.substr(1);
  }
  if (!(unit.empty() || unit == "B" || (shift && unit == "IB"))) return bad("has an unknown unit");
  if (shift && v > (~0ull >> shift)) return bad("overflows 64 bits");
  v <<= shift;
  if (v == 0) return bad("must be at least 1 byte");
  return v;
}

std::string formatBytes(std::uint64_t bytes) {
  char b[64];
  if (bytes < 1024) {
    std::snprintf(b, sizeof b, "%llu bytes", static_cast<unsigned long long>(bytes));
    return b;
  }
  const char* units[] = {"KiB", "MiB", "GiB", "TiB", "PiB", "EiB"};
  double x = double(bytes) / 1024.0;
  int u = 0;
  while (x >= 1024.0 && u < 5) {
    x /= 1024.0;
    ++u;
  }
  std::snprintf(b, sizeof b, "%.2f %s (%llu bytes)", x, units[u], static_cast<unsigned long long>(bytes));
  return b;
}

std::optional<std::uint64_t> checkedMul(std::uint64_t a, std::uint64_t b) {
  std::uint64_t r;
  if (__builtin_mul_overflow(a, b, &r)) return std::nullopt;
  return r;
}

std::optional<std::uint64_t> checkedAdd(std::uint64_t a, std::uint64_t b) {
  std::uint64_t r;
  if (__builtin_add_overflow(a, b, &r)) return std::nullopt;
  return r;
}

std::optional<std::uint64_t> checkedProduct(std::initializer_list<std::uint64_t> factors) {
  std::optional<std::uint64_t> p = 1;
  for (std::uint64_t f : factors) {
    if (!p) return p;
    p = checkedMul(*p, f);
  }
  return p;
}

Status check(std::optional<std::uint64_t> bytes, const std::string& what) {
  const std::uint64_t b = budget();
  if (!bytes)
    return Status::badInput(what + ": the size overflows 64 bits, far beyond the memory budget of " + formatBytes(b));
  if (*bytes <= b) return Status::ok();
  return Status::badInput(what + ": needs " + formatBytes(*bytes) + ", which exceeds the memory budget of " +
                          formatBytes(b) + " by " + formatBytes(*bytes - b) + " (set --max-memory SIZE)");
}

void Tally::add(const std::string& part, std::optional<std::uint64_t> bytes) {
  if (!bytes || !total_) {
    total_ = std::nullopt;
  } else {
    total_ = checkedAdd(*total_, *bytes);
  }
  parts_.push_back({part, bytes.value_or(~0ull)});
}

Status Tally::check(const std::string& where) const {
  if (total_ && *total_ <= budget()) return Status::ok();
  std::string list;
  for (const auto& [part, bytes] : parts_)
    if (bytes) list += (list.empty() ? "" : " + ") + part + " " + (bytes == ~0ull ? std::string("(overflows)") : formatBytes(bytes));
  return memory::check(total_, where + ": " + list + " together");
}

}  // namespace peakcast::memory
