// Internal: the set cover as bitsets, shared by the branch and bound and the VNS. Coverable
// points are bit positions; columns whose point set is contained in another's are dropped
// (dominated: replacing one by its dominator never loses coverage; of equal columns the lowest
// index stays), so every solution over the reduced columns maps to one of A of the same size and
// coverage.
#pragma once

#include <bit>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "sightline/visibility/visibility_matrix.hpp"

namespace sightline::detail {

/// Number of bits set in `bits` and not in `covered` (the words of two bitsets). The hot loop of
/// the set cover; built for the CPU at run time (vector popcount where the CPU has it).
std::uint32_t count_new(const std::uint64_t* bits, const std::uint64_t* covered, std::size_t words);

/// The reduced problem: coverable points as bit positions, undominated columns as bitsets, in
/// order of decreasing size (ties: lowest column of A).
struct BitProblem {
  std::size_t words = 0;
  std::vector<std::uint64_t> bits;    // reduced column c: bits[c * words, (c + 1) * words)
  std::vector<std::size_t> original;  // reduced column -> column of A
  std::vector<std::uint32_t> size;    // points of the reduced column
  std::size_t required = 0;           // points to cover

  [[nodiscard]] const std::uint64_t* column(std::size_t c) const { return bits.data() + c * words; }
  [[nodiscard]] std::uint32_t gain(std::size_t c, const std::uint64_t* covered) const {
    return count_new(column(c), covered, words);
  }
};

/// Builds the reduced problem; `dominated` receives the number of columns dropped.
BitProblem reduce(const VisibilityMatrix& a, std::size_t required, std::size_t& dominated);

}  // namespace sightline::detail
