// peakcast — the memory budget (docs/cli.md "Memory budget").
//
// Every large allocation whose size comes from input — volume channels, TF textures, the
// modes' tables, the film — is checked against one process-wide budget before it is made,
// from the declared sizes and with checked (overflow-free) arithmetic. The budget defaults to
// half the physical memory and is set by `--max-memory SIZE`. A refusal is bad input (exit 2)
// whose message names the file and field, the bytes needed, the budget and the excess.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "peakcast/status.h"

namespace peakcast::memory {

/// Physical memory in bytes (sysconf(_SC_PHYS_PAGES) × _SC_PAGE_SIZE); 0 if unknown.
std::uint64_t physicalBytes();
/// Half the physical memory; 4 GiB where it is unknown.
std::uint64_t defaultBudget();
/// The budget in force (defaultBudget() until setBudget).
std::uint64_t budget();
/// Sets the budget (bytes ≥ 1); 0 restores the default.
void setBudget(std::uint64_t bytes);

/// Parses a size: a whole number of bytes, optionally with a suffix K, M, G, T (binary:
/// 2^10, 2^20, 2^30, 2^40; an optional trailing "B" or "iB", any case), e.g. "512M", "8G",
/// "1073741824". Fails (bad input naming `flag`) on anything else, on 0 and on overflow.
Expected<std::uint64_t> parseSize(const std::string& text, const std::string& flag = "--max-memory");

/// "1.50 GiB", "512 MiB", "123 bytes": for messages.
std::string formatBytes(std::uint64_t bytes);

/// a × b, or nullopt when it overflows 64 bits.
std::optional<std::uint64_t> checkedMul(std::uint64_t a, std::uint64_t b);
/// a + b, or nullopt when it overflows 64 bits.
std::optional<std::uint64_t> checkedAdd(std::uint64_t a, std::uint64_t b);
/// The product of `factors`, or nullopt on overflow.
std::optional<std::uint64_t> checkedProduct(std::initializer_list<std::uint64_t> factors);

/// OK when `bytes` fits the budget, else bad input: "<what>: needs N, which exceeds the
/// memory budget of B by E (set --max-memory)". `bytes` = nullopt means it overflowed 64 bits.
Status check(std::optional<std::uint64_t> bytes, const std::string& what);

/// Several parts that must fit together (the volume, a mode's table, the film): check()
/// names the part list and the total.
class Tally {
 public:
  void add(const std::string& part, std::optional<std::uint64_t> bytes);
  std::optional<std::uint64_t> total() const { return total_; }
  Status check(const std::string& where) const;

 private:
  std::vector<std::pair<std::string, std::uint64_t>> parts_;
  std::optional<std::uint64_t> total_ = 0;
};

}  // namespace peakcast::memory
