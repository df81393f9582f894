#include "bit_problem.hpp"

#include <algorithm>

namespace sightline::detail {

namespace {

std::uint32_t count_new_portable(const std::uint64_t* bits, const std::uint64_t* covered,
                                 std::size_t words) {
  std::uint64_t n = 0;
  for (std::size_t w = 0; w < words; ++w)
    n += static_cast<std::uint64_t>(std::popcount(bits[w] & ~covered[w]));
  return static_cast<std::uint32_t>(n);
}

#if defined(__x86_64__) && defined(__GNUC__)
// The same loop compiled for CPUs with a vector popcount (VPOPCNTQ) or the POPCNT instruction;
// chosen at run time, so the binary stays portable. Every variant computes the same count.
__attribute__((target("avx512f,avx512vpopcntdq"))) std::uint32_t count_new_avx512(
    const std::uint64_t* bits, const std::uint64_t* covered, std::size_t words) {
  std::uint64_t n = 0;
  for (std::size_t w = 0; w < words; ++w)
    n += static_cast<std::uint64_t>(__builtin_popcountll(bits[w] & ~covered[w]));
  return static_cast<std::uint32_t>(n);
}
__attribute__((target("popcnt"))) std::uint32_t count_new_popcnt(const std::uint64_t* bits,
                                                                 const std::uint64_t* covered,
                                                                 std::size_t words) {
  std::uint64_t n = 0;
  for (std::size_t w = 0; w < words; ++w)
    n += static_cast<std::uint64_t>(__builtin_popcountll(bits[w] & ~covered[w]));
  return static_cast<std::uint32_t>(n);
}
#endif

using CountFn = std::uint32_t (*)(const std::uint64_t*, const std::uint64_t*, std::size_t);

CountFn pick_count_new() {
#if defined(__x86_64__) && defined(__GNUC__)
  __builtin_cpu_init();
  if (__builtin_cpu_supports("avx512vpopcntdq")) return count_new_avx512;
  if (__builtin_cpu_supports("popcnt")) return count_new_popcnt;
#endif
  return count_new_portable;
}

}  // namespace

std::uint32_t count_new(const std::uint64_t* bits, const std::uint64_t* covered,
                        std::size_t words) {
  static const CountFn fn = pick_count_new();  // immutable after the first call
  return fn(bits, covered, words);
}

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
