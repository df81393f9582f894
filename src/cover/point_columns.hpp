// Internal: the point -> covering columns adjacency (CSR of A_vis), built once per solve.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "sightline/visibility/visibility_matrix.hpp"

namespace sightline::detail {

struct PointColumns {
  std::vector<std::uint64_t> ptr;   // num_points + 1
  std::vector<std::uint32_t> cols;  // ascending per point

  explicit PointColumns(const VisibilityMatrix& a) : ptr(a.num_points() + 1, 0), cols(a.nnz()) {
    for (std::uint32_t r : a.row_indices()) ++ptr[r + 1];
    for (std::size_t i = 0; i < a.num_points(); ++i) ptr[i + 1] += ptr[i];
    std::vector<std::uint64_t> next(ptr.begin(), ptr.end() - 1);
    for (std::size_t j = 0; j < a.num_views(); ++j)
      for (std::uint32_t r : a.column(j)) cols[next[r]++] = static_cast<std::uint32_t>(j);
  }
  [[nodiscard]] std::span<const std::uint32_t> of(std::size_t point) const {
    return {cols.data() + ptr[point], cols.data() + ptr[point + 1]};
  }
  /// Points covered by at least one column.
  [[nodiscard]] std::size_t coverable() const {
    std::size_t n = 0;
    for (std::size_t i = 0; i + 1 < ptr.size(); ++i) n += ptr[i + 1] > ptr[i];
    return n;
  }
};

}  // namespace sightline::detail
