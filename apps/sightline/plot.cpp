// A small raster plot of coverage curves, written as PNG with stb_image_write; labels drawn with
// stb_easy_font's quads.
#include <stb_easy_font.h>
#include <stb_image_write.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <vector>

#include <fmt/core.h>

#include "report.hpp"
#include "sightline/io/atomic_file.hpp"

namespace sightline::cli {
namespace {

struct Canvas {
  int w, h;
  std::vector<std::uint8_t> rgb;
  Canvas(int w_, int h_) : w(w_), h(h_), rgb(std::size_t(w_) * h_ * 3, 255) {}
  void put(int x, int y, std::array<std::uint8_t, 3> c) {
    if (x < 0 || y < 0 || x >= w || y >= h) return;
    std::copy(c.begin(), c.end(), rgb.begin() + (std::size_t(y) * w + x) * 3);
  }
  void rect(int x0, int y0, int x1, int y1, std::array<std::uint8_t, 3> c) {
    for (int y = y0; y < y1; ++y)
      for (int x = x0; x < x1; ++x) put(x, y, c);
  }
  void line(double x0, double y0, double x1, double y1, std::array<std::uint8_t, 3> c, int thick) {
    const int steps = int(std::max(std::abs(x1 - x0), std::abs(y1 - y0))) + 1;
    for (int i = 0; i <= steps; ++i) {
      const double t = double(i) / steps;
      const int x = int(std::lround(x0 + t * (x1 - x0))), y = int(std::lround(y0 + t * (y1 - y0)));
      rect(x - thick / 2, y - thick / 2, x - thick / 2 + thick, y - thick / 2 + thick, c);
    }
  }
  void text(int x, int y, const std::string& s, int scale = 2,
            std::array<std::uint8_t, 3> c = {0, 0, 0}) {
    static char buffer[99999];
    const int quads =
        stb_easy_font_print(0, 0, const_cast<char*>(s.c_str()), nullptr, buffer, sizeof buffer);
    const float* v = reinterpret_cast<const float*>(buffer);
    for (int q = 0; q < quads; ++q) {
      const float* p = v + q * 16;  // 4 vertices x (x, y, z, colour)
      const int x0 = int(p[0] * scale), y0 = int(p[1] * scale);
      const int x1 = int(p[8] * scale), y1 = int(p[9] * scale);
      rect(x + std::min(x0, x1), y + std::min(y0, y1), x + std::max(x0, x1), y + std::max(y0, y1),
           c);
    }
  }
};

}  // namespace

void write_curves_png(const std::string& path, const BenchTable& table,
                      const std::vector<std::string>& methods) {
  const int W = 900, H = 600, left = 90, right = 240, top = 50, bottom = 70;
  Canvas cv(W, H);
  const int pw = W - left - right, ph = H - top - bottom;
  // Mean curve per method over every model and run.
  std::vector<std::pair<std::string, std::vector<double>>> curves;
  double ymin = 1.0;
  std::size_t n = 0;
  for (const auto& m : methods) {
    auto it = table.find(m);
    if (it == table.end()) continue;
    std::vector<double> mean;
    std::size_t count = 0;
    for (const auto& [model, cell] : it->second) {
      for (const auto& c : cell.curves) {
        if (mean.size() < c.size()) mean.resize(c.size(), 0.0);
        for (std::size_t k = 0; k < c.size(); ++k) mean[k] += c[k];
        ++count;
      }
    }
    for (double& v : mean) v /= double(std::max<std::size_t>(count, 1));
    if (!mean.empty()) ymin = std::min(ymin, mean.front());
    n = std::max(n, mean.size());
    curves.emplace_back(m, mean);
  }
  ymin = std::floor(ymin * 10.0) / 10.0;
  const double ymax = 1.0;
  auto X = [&](double k) { return left + (n > 1 ? (k - 1) / double(n - 1) : 0.0) * pw; };
  auto Y = [&](double c) { return top + (1.0 - (c - ymin) / (ymax - ymin)) * ph; };
  for (int g = 0; g <= 10; ++g) {
    const double c = ymin + (ymax - ymin) * g / 10.0;
    cv.line(left, Y(c), left + pw, Y(c), {225, 225, 225}, 1);
    cv.text(left - 60, int(Y(c)) - 7, fmt::format("{:.2f}", c));
  }
  for (std::size_t k = 1; k <= n; ++k) {
    cv.line(X(double(k)), top + ph, X(double(k)), top + ph + 6, {0, 0, 0}, 1);
    if (k == 1 || k % 2 == 0) cv.text(int(X(double(k))) - 8, top + ph + 12, std::to_string(k));
  }
  cv.line(left, top, left, top + ph, {0, 0, 0}, 2);
  cv.line(left, top + ph, left + pw, top + ph, {0, 0, 0}, 2);
  cv.text(left + pw / 2 - 120, H - 30, "views selected by greedy set cover");
  cv.text(left, 15, "Mean coverage C_k over all models and runs", 2);
  const std::array<std::array<std::uint8_t, 3>, 6> colours = {
      {{31, 119, 180}, {214, 39, 40}, {44, 160, 44}, {255, 127, 14}, {148, 103, 189}, {0, 0, 0}}};
  for (std::size_t m = curves.size(); m-- > 0;) {  // the first method drawn last, on top
    const auto& c = curves[m].second;
    const auto col = colours[m % colours.size()];
    for (std::size_t k = 1; k < c.size(); ++k) {
      cv.line(X(double(k)), Y(c[k - 1]), X(double(k + 1)), Y(c[k]), col, 3);
    }
    const int ly = top + 20 + int(m) * 30;
    cv.rect(left + pw + 20, ly, left + pw + 50, ly + 6, col);
    cv.text(left + pw + 60, ly - 5, curves[m].first);
  }
  std::string bytes;
  auto append = [](void* ctx, void* data, int size) {
    static_cast<std::string*>(ctx)->append(static_cast<const char*>(data), std::size_t(size));
  };
  if (!stbi_write_png_to_func(append, &bytes, W, H, 3, cv.rgb.data(), W * 3)) {
    throw std::runtime_error(path + ": PNG encoding failed");
  }
  io::write_file_atomically(
      path, [&](std::ostream& out) { out << bytes; }, true);
}

}  // namespace sightline::cli
