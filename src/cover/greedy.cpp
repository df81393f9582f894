#include <algorithm>
#include <cmath>
#include <queue>

#include "sightline/core/error.hpp"
#include "sightline/cover/set_cover.hpp"

namespace sightline {

std::size_t required_points(double target, std::size_t num_points) {
  const double need = std::ceil(target * static_cast<double>(num_points) - 1e-9);
  if (need <= 0.0) return 0;
  return static_cast<std::size_t>(need);
}

GreedyCoverResult greedy_set_cover(const VisibilityMatrix& a, std::size_t max_views,
                                   double coverage_target) {
  GreedyCoverResult result;
  const std::size_t m = a.num_points();
  const std::size_t n = a.num_views();
  const std::size_t required = std::min(required_points(coverage_target, m), m);
  std::vector<std::uint8_t> covered(m, 0);

  // Max-heap on (gain, -column). Stored gains are upper bounds (gains only decrease); an entry
  // is exact when its stamp equals the number of views selected so far.
  struct Entry {
    std::size_t gain;
    std::size_t column;
    std::size_t stamp;
  };
  const auto less = [](const Entry& x, const Entry& y) {
    return x.gain != y.gain ? x.gain < y.gain : x.column > y.column;
  };
  std::vector<Entry> init;
  init.reserve(n);
  for (std::size_t j = 0; j < n; ++j)
    if (!a.column(j).empty()) init.push_back({a.column(j).size(), j, 0});
  std::priority_queue<Entry, std::vector<Entry>, decltype(less)> heap(less, std::move(init));

  while (result.views.size() < max_views && result.covered_points < required && !heap.empty()) {
    Entry top = heap.top();
    heap.pop();
    if (top.stamp != result.views.size()) {
      std::size_t gain = 0;
      for (std::uint32_t r : a.column(top.column)) gain += covered[r] == 0;
      if (gain == 0) continue;  // never useful again
      top.gain = gain;
      top.stamp = result.views.size();
      heap.push(top);
      continue;
    }
    for (std::uint32_t r : a.column(top.column)) covered[r] = 1;
    result.covered_points += top.gain;
    result.views.push_back(top.column);
    result.gains.push_back(top.gain);
    result.curve.push_back(
        m == 0 ? 0.0 : static_cast<double>(result.covered_points) / static_cast<double>(m));
  }
  return result;
}

CoverageEvaluation evaluate_greedy(const VisibilityMatrix& a, int views) {
  if (views < 1) throw Error("evaluate_greedy: views must be >= 1, got " + std::to_string(views));
  const std::size_t k = static_cast<std::size_t>(std::max(views, 6));
  const GreedyCoverResult greedy = greedy_set_cover(a, k);
  std::vector<double> padded = greedy.curve;
  padded.resize(k, padded.empty() ? 0.0 : padded.back());
  CoverageEvaluation e;
  e.c2 = padded[1];
  e.c4 = padded[3];
  e.c6 = padded[5];
  e.curve.assign(padded.begin(), padded.begin() + views);
  double sum = 0.0;
  for (double c : e.curve) sum += c;
  e.auc = sum / static_cast<double>(views);
  return e;
}

}  // namespace sightline
