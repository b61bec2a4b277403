// peakcast — one name table per option enum: the spelling the scene parser accepts, the resolved
// scene and every output write, and --help lists, in one place per enum (render_options.h
// defines each table next to its enum).
#pragma once

#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace peakcast {

/// One value of an option enum and its name in files and on the command line.
template <class E>
struct EnumName {
  E value;
  std::string_view name;
};

// Each option enum E has, next to it, a table and
//   constexpr std::span<const EnumName<E>> enumNames(E);   (found by argument-dependent lookup)

/// The name of `v` ("?" for a value outside its table).
template <class E>
constexpr std::string_view enumName(E v) {
  for (const EnumName<E>& n : enumNames(E{}))
    if (n.value == v) return n.name;
  return "?";
}

/// The value named `name`, or std::nullopt.
template <class E>
constexpr std::optional<E> parseEnumName(std::string_view name) {
  for (const EnumName<E>& n : enumNames(E{}))
    if (n.name == name) return n.value;
  return std::nullopt;
}

/// Every name of E, in the table's order (for messages, JSON choices and --help).
template <class E>
std::vector<std::string> enumNameList() {
  std::vector<std::string> out;
  for (const EnumName<E>& n : enumNames(E{})) out.emplace_back(n.name);
  return out;
}

}  // namespace peakcast
