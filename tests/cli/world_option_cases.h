// A value of each world option other than its default, for the tests that walk the
// world-option table (tests/cli).
#pragma once

#include <string>
#include <variant>

#include "runtime/cli/world_option_table.h"

namespace firefleet::cli {

// A value of `row` other than its default (a number moved, another choice, a made-up text).
inline std::string OtherValue(const WorldOption& row) {
  const std::string now = OptionText(row, CommonOptions{});
  if (!row.choices.empty()) {
    for (const std::string& c : row.choices) {
      if (c != now) return c;
    }
  }
  return std::visit(
      [&](auto field) -> std::string {
        using T = std::decay_t<decltype(field(std::declval<CommonOptions&>()))>;
        if constexpr (std::is_same_v<T, std::string>) {
          return "/tmp/other-" + std::string(row.name);
        } else if constexpr (std::is_same_v<T, double>) {
          return ExactText(std::stod(now) * 0.5 + 0.01);
        } else {
          return std::to_string(std::stoll(now) + 3);
        }
      },
      row.field);
}

}  // namespace firefleet::cli
