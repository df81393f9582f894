#include "sightline/core/units.hpp"

#include <cctype>
#include <cmath>
#include <cstdlib>

#include "sightline/core/error.hpp"

namespace sightline {
namespace {

// Splits "12.5 mm" into 12.5 and "mm"; throws when the number part is missing or not finite.
std::pair<double, std::string> split_quantity(const std::string& text, const char* what) {
  const char* begin = text.c_str();
  char* end = nullptr;
  const double value = std::strtod(begin, &end);
  if (end == begin || !std::isfinite(value)) {
    throw Error("'" + text + "' is not a " + what + " (expected a number with an optional unit)");
  }
  std::string unit;
  for (const char* c = end; *c; ++c) {
    if (!std::isspace(static_cast<unsigned char>(*c))) unit += static_cast<char>(std::tolower(*c));
  }
  return {value, unit};
}

}  // namespace

double parse_length(const std::string& text, LengthUnit default_unit) {
  auto [v, unit] = split_quantity(text, "length");
  if (unit.empty()) unit = default_unit == LengthUnit::kMillimetre ? "mm" : "m";
  if (unit == "mm") return v * 1e-3;
  if (unit == "cm") return v * 1e-2;
  if (unit == "m") return v;
  if (unit == "um") return v * 1e-6;
  throw Error("'" + text + "': unknown length unit '" + unit + "' (use mm, cm or m)");
}

double parse_angle(const std::string& text) {
  auto [v, unit] = split_quantity(text, "angle");
  if (unit.empty() || unit == "deg" || unit == "°") return deg2rad(v);
  if (unit == "rad") return v;
  throw Error("'" + text + "': unknown angle unit '" + unit + "' (use deg or rad)");
}

double parse_duration(const std::string& text) {
  auto [v, unit] = split_quantity(text, "duration");
  if (unit.empty() || unit == "s") return v;
  if (unit == "ms") return v * 1e-3;
  if (unit == "min") return v * 60.0;
  throw Error("'" + text + "': unknown time unit '" + unit + "' (use ms, s or min)");
}

}  // namespace sightline
