// Internal: the text of the std::invalid_argument every validator throws,
// "name = value: expected range" (or "what: expected range").
#pragma once

#include <charconv>
#include <cmath>
#include <stdexcept>
#include <string>

namespace gtmr::detail {

// The shortest text that reads back as v ("0.1", "-1", "nan").
inline std::string number_text(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

[[noreturn]] inline void invalid(const std::string& what, const std::string& expected) {
  throw std::invalid_argument(what + ": expected " + expected);
}

[[noreturn]] inline void invalid(const std::string& name, const std::string& value, const std::string& range) {
  invalid(name + " = " + value, range);
}

// Throws "name = v: expected <expected>" unless v is finite.
inline void check_finite(double v, const char* name, const char* expected = "a finite number") {
  if (!std::isfinite(v)) invalid(name, number_text(v), expected);
}

// The same for the first non-finite component k of a vector, as "name[k]" (the label is
// built only then: checks on hot paths cost a comparison per component).
template <class Vector>
void check_finite_components(const Vector& v, const char* name, const char* expected = "a finite number") {
  for (int k = 0; k < static_cast<int>(v.size()); ++k)
    if (!std::isfinite(v[k])) invalid(std::string(name) + "[" + std::to_string(k) + "]", number_text(v[k]), expected);
}

}  // namespace gtmr::detail
