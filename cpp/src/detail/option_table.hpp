// Internal: short constructors for the entries of the option tables (option_limits.hpp).
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "gtmr/option_limits.hpp"

namespace gtmr::detail {

// An integer in lo..hi (hi = infinity: no upper bound).
inline OptionLimit integer_in(std::string name, double lo, double hi, std::string unit, std::string description) {
  OptionLimit l;
  l.name = std::move(name);
  l.min = lo;
  l.max = hi;
  l.integer = true;
  l.unit = std::move(unit);
  l.description = std::move(description);
  return l;
}

// A finite number between lo and hi, each bound open or closed (infinite: none).
inline OptionLimit number_in(std::string name, double lo, bool lo_open, double hi, bool hi_open, std::string unit,
                             std::string description) {
  OptionLimit l;
  l.name = std::move(name);
  l.min = lo;
  l.max = hi;
  l.min_open = lo_open;
  l.max_open = hi_open;
  l.unit = std::move(unit);
  l.description = std::move(description);
  return l;
}

constexpr double kNoBound = std::numeric_limits<double>::infinity();

inline OptionLimit nonnegative(std::string name, std::string unit, std::string description) {
  return number_in(std::move(name), 0.0, false, kNoBound, false, std::move(unit), std::move(description));
}
inline OptionLimit positive(std::string name, std::string unit, std::string description) {
  return number_in(std::move(name), 0.0, true, kNoBound, false, std::move(unit), std::move(description));
}
inline OptionLimit finite(std::string name, std::string unit, std::string description) {
  return number_in(std::move(name), -kNoBound, false, kNoBound, false, std::move(unit), std::move(description));
}

// The pitch of an attitude within the Euler chart: |theta| < 90 deg - 1e-6 rad
// (docs/model.md section 6).
inline OptionLimit euler_pitch(std::string name) {
  const double bound = 0.5 * M_PI - 1e-6;
  OptionLimit l = number_in(std::move(name), -bound, true, bound, true, "rad", "pitch theta within the Euler chart");
  l.expected = "|theta| < 90 deg (Euler chart)";
  return l;
}

// Exactly one of the numbers `values` (e.g. a model number, a spin direction).
inline OptionLimit one_of(std::string name, std::vector<double> values, std::string description, std::string expected) {
  OptionLimit l;
  l.name = std::move(name);
  l.integer = true;
  l.min = values.empty() ? 0.0 : values.front();
  l.max = l.min;
  for (double v : values) {
    l.min = std::min(l.min, v);
    l.max = std::max(l.max, v);
  }
  l.values = std::move(values);
  l.description = std::move(description);
  l.expected = std::move(expected);
  return l;
}

// A word, one of `choices`.
inline OptionLimit word_in(std::string name, std::vector<std::string> choices, std::string description) {
  OptionLimit l;
  l.name = std::move(name);
  l.min = l.max = std::numeric_limits<double>::quiet_NaN();  // no numbers
  l.choices = std::move(choices);
  l.description = std::move(description);
  return l;
}

}  // namespace gtmr::detail
