// Internal: the text of the std::invalid_argument every validator throws,
// "name = value: expected range" (or "what: expected range").
#pragma once

#include <charconv>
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

}  // namespace gtmr::detail
