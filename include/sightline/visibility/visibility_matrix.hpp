// The binary visibility matrix (SPEC 6): M points x N viewpoints, a_ij = 1 iff point i is visible
// from viewpoint j, stored in compressed sparse columns (CSC). The same type holds the sparse
// matrices of the planner (rows = sampled points, columns = centroids). Design notes:
// docs/visibility-matrix.md.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace sightline {

/// Invariant (validate()): col_ptr has num_views()+1 non-decreasing entries starting at 0 and
/// ending at rows.size(); each column's row indices are strictly increasing and < num_points().
class VisibilityMatrix {
 public:
  explicit VisibilityMatrix(std::size_t num_points = 0) : num_points_(num_points), col_ptr_{0} {}
  /// Takes CSC arrays; throws sightline::Error if they break the invariant.
  static VisibilityMatrix from_csc(std::size_t num_points, std::vector<std::uint64_t> col_ptr,
                                   std::vector<std::uint32_t> rows);
  /// From a dense column-major 0/1 array (num_points x num_views); for tests and small cases.
  static VisibilityMatrix from_dense(std::size_t num_points, std::size_t num_views,
                                     std::span<const std::uint8_t> dense);

  [[nodiscard]] std::size_t num_points() const { return num_points_; }
  [[nodiscard]] std::size_t num_views() const { return col_ptr_.size() - 1; }
  [[nodiscard]] std::size_t nnz() const { return rows_.size(); }
  [[nodiscard]] std::span<const std::uint32_t> column(std::size_t j) const {
    return {rows_.data() + col_ptr_[j], rows_.data() + col_ptr_[j + 1]};
  }
  [[nodiscard]] const std::vector<std::uint64_t>& col_ptr() const { return col_ptr_; }
  [[nodiscard]] const std::vector<std::uint32_t>& row_indices() const { return rows_; }

  /// Appends a column; `rows` must be strictly increasing and < num_points() (checked).
  void append_column(std::span<const std::uint32_t> rows);
  /// Appends all columns of `other` (same num_points, checked).
  void append_columns(const VisibilityMatrix& other);
  /// A matrix of the selected columns, in the given order.
  [[nodiscard]] VisibilityMatrix select_columns(std::span<const std::size_t> cols) const;
  /// The rows restricted to `row_map`: new row r' = row_map[r] when row_map[r] >= 0, dropped
  /// otherwise; new_num_points rows.
  [[nodiscard]] VisibilityMatrix remap_rows(std::span<const std::int64_t> row_map,
                                            std::size_t new_num_points) const;

  /// Fraction of points covered by the union of the given columns (0 when num_points() == 0).
  [[nodiscard]] double coverage(std::span<const std::size_t> cols) const;
  /// Fraction covered by all columns together.
  [[nodiscard]] double total_coverage() const;
  /// The transpose in CSC form (= this matrix in CSR form): columns become points.
  [[nodiscard]] VisibilityMatrix transposed() const;

  /// Empty when the invariant holds, otherwise the first problem in words.
  [[nodiscard]] std::string validate() const;
  /// Dense column-major 0/1 copy (tests).
  [[nodiscard]] std::vector<std::uint8_t> to_dense() const;

  friend bool operator==(const VisibilityMatrix&, const VisibilityMatrix&) = default;

 private:
  std::size_t num_points_;
  std::vector<std::uint64_t> col_ptr_;
  std::vector<std::uint32_t> rows_;
};

/// Boolean product C = A x B with A (m x n) and B (n x k) binary: c_ij = OR_l a_il AND b_lj.
/// B is given in CSC form with num_points() == A.num_views(). Throws on a size mismatch.
/// threads: worker threads for the columns (0 = all); the result does not depend on it.
VisibilityMatrix boolean_product(const VisibilityMatrix& a, const VisibilityMatrix& b,
                                 int threads = 1);

}  // namespace sightline
