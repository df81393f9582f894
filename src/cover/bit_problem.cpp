#include "bit_problem.hpp"

#include <algorithm>

namespace sightline::detail {

BitProblem reduce(const VisibilityMatrix& a, std::size_t required, std::size_t& dominated) {
  BitProblem p;
  p.required = required;
  std::vector<std::int64_t> bit(a.num_points(), -1);
  for (std::uint32_t r : a.row_indices()) bit[r] = 0;
  std::size_t coverable = 0;
  for (auto& b : bit)
    if (b == 0) b = static_cast<std::int64_t>(coverable++);
  p.words = (coverable + 63) / 64;
  // Candidate columns, largest first (ties: lowest index), so a dominating column is seen first.
  std::vector<std::size_t> order;
  for (std::size_t j = 0; j < a.num_views(); ++j)
    if (!a.column(j).empty()) order.push_back(j);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) {
    return a.column(x).size() > a.column(y).size();
  });
  std::vector<std::uint64_t> scratch(p.words);
  dominated = 0;
  for (std::size_t j : order) {
    std::fill(scratch.begin(), scratch.end(), 0);
    for (std::uint32_t r : a.column(j)) {
      const auto b = static_cast<std::size_t>(bit[r]);
      scratch[b / 64] |= std::uint64_t{1} << (b % 64);
    }
    bool is_dominated = false;
    for (std::size_t k = 0; k < p.original.size() && !is_dominated; ++k) {
      const std::uint64_t* other = p.column(k);
      bool subset = true;
      for (std::size_t w = 0; w < p.words && subset; ++w) subset = (scratch[w] & ~other[w]) == 0;
      is_dominated = subset;
    }
    if (is_dominated) {
      ++dominated;
      continue;
    }
    p.bits.insert(p.bits.end(), scratch.begin(), scratch.end());
    p.original.push_back(j);
    p.size.push_back(static_cast<std::uint32_t>(a.column(j).size()));
  }
  return p;
}


}  // namespace sightline::detail
