#include "gtmr/option_limits.hpp"

#include <cmath>
#include <stdexcept>

#include "detail/invalid_argument.hpp"

namespace gtmr {

namespace {

std::string join(const std::vector<std::string>& words, const std::string& last) {
  std::string out;
  for (std::size_t i = 0; i < words.size(); ++i) {
    if (i > 0) out += (i + 1 == words.size()) ? last : ", ";
    out += words[i];
  }
  return out;
}

}  // namespace

std::string expected_text(const OptionLimit& l) {
  if (!l.expected.empty()) return l.expected;
  if (!l.choices.empty()) return "one of " + join(l.choices, ", ");
  std::string text;
  if (!l.values.empty()) {
    std::vector<std::string> words;
    for (double v : l.values) words.push_back(detail::number_text(v));
    text = words.size() == 2 ? words[0] + " or " + words[1] : "one of " + join(words, ", ");
  } else {
    const bool lo = std::isfinite(l.min), hi = std::isfinite(l.max);
    const std::string a = detail::number_text(l.min), b = detail::number_text(l.max);
    if (l.integer) {
      text = lo && hi ? "an integer in " + a + ".." + b
             : lo     ? "an integer >= " + a
             : hi     ? "an integer <= " + b
                      : "an integer";
    } else if (lo && hi) {
      text = std::string("a number in ") + (l.min_open ? "(" : "[") + a + ", " + b + (l.max_open ? ")" : "]");
    } else if (lo) {
      text = std::string("a finite number ") + (l.min_open ? "> " : ">= ") + a;
    } else if (hi) {
      text = std::string("a finite number ") + (l.max_open ? "< " : "<= ") + b;
    } else {
      text = "a finite number";
    }
  }
  return l.unit.empty() ? text : text + " " + l.unit;
}

bool accepts(const OptionLimit& l, const std::string& v) {
  for (const std::string& c : l.choices)
    if (v == c) return true;
  return false;
}

void check(const OptionLimit& l, double v, const std::string& label) {
  if (!accepts(l, v)) detail::invalid(label.empty() ? l.name : label, detail::number_text(v), expected_text(l));
}

void check(const OptionLimit& l, const std::string& v, const std::string& label) {
  if (!accepts(l, v)) detail::invalid(label.empty() ? l.name : label, "'" + v + "'", expected_text(l));
}

const OptionLimit& find_limit(const OptionLimits& limits, const std::string& name) {
  for (const OptionLimit& l : limits)
    if (l.name == name) return l;
  std::vector<std::string> names;  // only for the message: look-ups run per sweep point
  for (const OptionLimit& l : limits) names.push_back(l.name);
  detail::invalid("option '" + name + "'", "one of " + join(names, ", "));
}

}  // namespace gtmr
