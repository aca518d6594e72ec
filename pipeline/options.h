// Validators of the commands' numeric options, one rule for every command.
//
// CLI11's own Range lets NaN through (every comparison with NaN is false) and
// the commands used to read "-1" or "0" as "not given", so `--delta-max -1`
// silently meant the default.  Every numeric option takes one of these, and an
// option that may be left out is a std::optional, so that a given value is
// always checked and never replaced.  A refused value ends the command before
// anything is written, with "error: command line: --NAME: ... (allowed: ...)".
#pragma once

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <string>

namespace softcrystal
{
  /// A finite number in [lo, hi] (lo excluded when `lo_open`).
  inline CLI::Validator finite_number(const double lo, const bool lo_open,
                                      const double hi = std::numeric_limits<double>::max())
  {
    const std::string range =
        (lo_open ? "> " : ">= ") + CLI::detail::to_string(lo) +
        (hi < std::numeric_limits<double>::max() ? " and <= " + CLI::detail::to_string(hi)
                                                 : std::string()) +
        ", finite";
    return CLI::Validator(
        [=](std::string &text) -> std::string {
          double value = 0;
          if (!CLI::detail::lexical_cast(text, value))
            return "'" + text + "' is not a number (allowed: " + range + ")";
          if (!std::isfinite(value) || (lo_open ? !(value > lo) : !(value >= lo)) || !(value <= hi))
            return text + " (allowed: " + range + ")";
          return std::string();
        },
        "NUMBER " + range);
  }

  /// A material name: a letter, then letters, digits or '_' (it becomes a
  /// .prm subsection and part of file names); "wall" and "rigid" are the
  /// table's and the contact command's own words.
  inline CLI::Validator material_name()
  {
    return CLI::Validator(
        [](std::string &text) -> std::string {
          const bool ok = !text.empty() && std::isalpha(static_cast<unsigned char>(text[0])) &&
                          std::all_of(text.begin(), text.end(), [](const char c) {
                            return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
                          });
          if (!ok || text == "wall" || text == "rigid")
            return "'" + text +
                   "' (allowed: a letter, then letters, digits or _; not wall or rigid)";
          return std::string();
        },
        "NAME");
  }

  inline CLI::Validator positive_number() { return finite_number(0, true); }
  inline CLI::Validator non_negative_number() { return finite_number(0, false); }
  /// Whole numbers are checked the same way (CLI11 has parsed them already).
  inline CLI::Validator at_least(const double lo) { return finite_number(lo, false); }
} // namespace softcrystal
