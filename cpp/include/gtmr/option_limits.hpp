// The accepted values of an option (docs/model.md section 8.1): one table per options
// type (nmpc_option_limits(), simulation_option_limits(), platform_limits(),
// gtmr_spec_limits(), sweep_option_limits()), read by the validators of those types, by
// the bindings' property setters and, through the bindings (`NmpcOptions.limits()`, ...),
// by the command line. Changing a range is one edit in one table.
#pragma once

#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace gtmr {

struct OptionLimit {
  std::string name;  // the field, as in C++ and Python
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_open = false;             // min itself excluded
  bool max_open = false;             // max itself excluded
  bool integer = false;              // an integer in [min, max]
  std::vector<double> values;        // when non-empty: exactly one of these numbers
  std::vector<std::string> choices;  // when non-empty: a text option, one of these words
  std::string unit;                  // SI unit ("s", "m", "rad", "N", ...), empty when none
  std::string description;
  std::string expected;  // wording of the accepted values when the generated one is not enough
};
using OptionLimits = std::vector<OptionLimit>;

// The accepted values in words: `expected` when given, else e.g. "an integer in 1..10000",
// "a number in (0, 10] s", "a finite number >= 0", "one of auto, speed, robust".
std::string expected_text(const OptionLimit& limit);

// A number is accepted when it is finite, within the bounds (open or closed), an integer
// when `integer`, and one of `values` when those are given. A word: one of `choices`.
inline bool accepts(const OptionLimit& l, double v) {
  if (!std::isfinite(v)) return false;
  if (l.min_open ? !(v > l.min) : !(v >= l.min)) return false;
  if (l.max_open ? !(v < l.max) : !(v <= l.max)) return false;
  if (l.integer && std::floor(v) != v) return false;
  if (l.values.empty()) return true;
  for (double x : l.values)
    if (v == x) return true;
  return false;
}
bool accepts(const OptionLimit& limit, const std::string& value);

// Throws std::invalid_argument "label = value: expected <expected_text>" when the value is
// not accepted; the label defaults to the option's name (e.g. "state_weight[x]" for one
// component, "rotor 3 c_f" for one rotor).
void check(const OptionLimit& limit, double value, const std::string& label = {});
void check(const OptionLimit& limit, const std::string& value, const std::string& label = {});

// The entry called `name` (std::invalid_argument listing the names when there is none).
const OptionLimit& find_limit(const OptionLimits& limits, const std::string& name);

}  // namespace gtmr
