// Parsing of quantities with units, as the command line and config files accept them:
// lengths "1mm", "0.2 m", "200mm" (bare numbers take the given default unit) and angles "70deg",
// "1.2rad". Returns SI values (metres, radians); throws sightline::Error on bad text.
#pragma once

#include <string>

namespace sightline {

enum class LengthUnit { kMetre, kMillimetre };

double parse_length(const std::string& text, LengthUnit default_unit = LengthUnit::kMillimetre);
double parse_angle(const std::string& text);     // bare numbers are degrees
double parse_duration(const std::string& text);  // "10s", "500ms", "2min"; bare = seconds
constexpr double deg2rad(double d) {
  return d * 3.14159265358979323846 / 180.0;
}
constexpr double rad2deg(double r) {
  return r * 180.0 / 3.14159265358979323846;
}

}  // namespace sightline
