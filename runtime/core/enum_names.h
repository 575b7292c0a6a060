// Enum values and their names (option values, JSON fields, file fields) in one table per enum,
// for both directions: NameOf for output, ParseName for input with the one-line error every
// option of the project gives ("unknown WHAT 'x' (expected a, b or c)").
#pragma once

#include <span>
#include <string>
#include <string_view>

#include "runtime/core/check.h"

namespace firefleet::core {

template <typename E>
struct EnumName {
  E value;
  const char* name;
};

// The name of `value` in `table`, "?" when the table does not have it.
template <typename E>
const char* NameOf(std::span<const EnumName<E>> table, E value) {
  for (const EnumName<E>& e : table) {
    if (e.value == value) return e.name;
  }
  return "?";
}

// "a, b or c" (the table's names in order); with `also`, "a, b, c or ALSO".
template <typename E>
std::string ExpectedNames(std::span<const EnumName<E>> table, std::string_view also = {}) {
  std::string out;
  const std::size_t n = table.size() + (also.empty() ? 0 : 1);
  for (std::size_t i = 0; i < n; ++i) {
    if (i > 0) out += i + 1 == n ? " or " : ", ";
    out += i < table.size() ? std::string_view(table[i].name) : also;
  }
  return out;
}

// The value named `name`; throws firefleet::Error "unknown WHAT 'name' (expected ...)" otherwise
// (`also` is a further accepted form the caller handles, named in the message).
template <typename E>
E ParseName(std::span<const EnumName<E>> table, std::string_view name, std::string_view what,
            std::string_view also = {}) {
  for (const EnumName<E>& e : table) {
    if (name == e.name) return e.value;
  }
  FIREFLEET_THROW("unknown ", what, " '", name, "' (expected ", ExpectedNames(table, also), ")");
}

}  // namespace firefleet::core
