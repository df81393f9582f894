#include "sightline/visibility/visibility_matrix.hpp"

#include <tbb/enumerable_thread_specific.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "sightline/core/error.hpp"
#include "sightline/core/parallel.hpp"

namespace sightline {

namespace {

[[noreturn]] void fail(const std::string& problem) {
  throw Error("visibility matrix: " + problem);
}

// Empty when `rows` is strictly increasing and every entry < num_points.
std::string check_column(std::span<const std::uint32_t> rows, std::size_t num_points,
                         std::size_t column) {
  for (std::size_t k = 0; k < rows.size(); ++k) {
    if (rows[k] >= num_points) {
      return "column " + std::to_string(column) + " has row " + std::to_string(rows[k]) +
             " but the matrix has " + std::to_string(num_points) + " points";
    }
    if (k > 0 && rows[k] <= rows[k - 1]) {
      return "column " + std::to_string(column) + " has rows not strictly increasing (" +
             std::to_string(rows[k - 1]) + " then " + std::to_string(rows[k]) + ")";
    }
  }
  return {};
}

}  // namespace

VisibilityMatrix VisibilityMatrix::from_csc(std::size_t num_points,
                                            std::vector<std::uint64_t> col_ptr,
                                            std::vector<std::uint32_t> rows) {
  VisibilityMatrix m(num_points);
  m.col_ptr_ = std::move(col_ptr);
  m.rows_ = std::move(rows);
  if (std::string problem = m.validate(); !problem.empty()) fail(problem);
  return m;
}

VisibilityMatrix VisibilityMatrix::from_dense(std::size_t num_points, std::size_t num_views,
                                              std::span<const std::uint8_t> dense) {
  if (num_views != 0 && num_points > std::numeric_limits<std::size_t>::max() / num_views) {
    fail("dense size overflows");
  }
  if (dense.size() != num_points * num_views) {
    fail("dense array has " + std::to_string(dense.size()) + " entries, expected " +
         std::to_string(num_points) + " x " + std::to_string(num_views));
  }
  if (num_points > std::size_t{std::numeric_limits<std::uint32_t>::max()} + 1) {
    fail("too many points for 32-bit row indices");
  }
  VisibilityMatrix m(num_points);
  m.col_ptr_.reserve(num_views + 1);
  for (std::size_t j = 0; j < num_views; ++j) {
    const std::uint8_t* col = dense.data() + j * num_points;
    for (std::size_t i = 0; i < num_points; ++i) {
      if (col[i] != 0) m.rows_.push_back(static_cast<std::uint32_t>(i));
    }
    m.col_ptr_.push_back(m.rows_.size());
  }
  return m;
}

void VisibilityMatrix::append_column(std::span<const std::uint32_t> rows) {
  if (std::string problem = check_column(rows, num_points_, num_views()); !problem.empty()) {
    fail("append_column: " + problem);
  }
  rows_.insert(rows_.end(), rows.begin(), rows.end());
  col_ptr_.push_back(rows_.size());
}

void VisibilityMatrix::append_columns(const VisibilityMatrix& other) {
  if (other.num_points_ != num_points_) {
    fail("append_columns: the other matrix has " + std::to_string(other.num_points_) +
         " points, this one " + std::to_string(num_points_));
  }
  const std::uint64_t base = rows_.size();
  rows_.insert(rows_.end(), other.rows_.begin(), other.rows_.end());
  col_ptr_.reserve(col_ptr_.size() + other.num_views());
  for (std::size_t j = 1; j < other.col_ptr_.size(); ++j) {
    col_ptr_.push_back(base + other.col_ptr_[j]);
  }
}

VisibilityMatrix VisibilityMatrix::select_columns(std::span<const std::size_t> cols) const {
  VisibilityMatrix m(num_points_);
  std::size_t total = 0;
  for (std::size_t c : cols) {
    if (c >= num_views()) {
      fail("select_columns: column " + std::to_string(c) + " but the matrix has " +
           std::to_string(num_views()) + " views");
    }
    total += col_ptr_[c + 1] - col_ptr_[c];
  }
  m.rows_.reserve(total);
  m.col_ptr_.reserve(cols.size() + 1);
  for (std::size_t c : cols) {
    const auto col = column(c);
    m.rows_.insert(m.rows_.end(), col.begin(), col.end());
    m.col_ptr_.push_back(m.rows_.size());
  }
  return m;
}

VisibilityMatrix VisibilityMatrix::remap_rows(std::span<const std::int64_t> row_map,
                                              std::size_t new_num_points) const {
  if (row_map.size() != num_points_) {
    fail("remap_rows: row map has " + std::to_string(row_map.size()) + " entries, the matrix " +
         std::to_string(num_points_) + " points");
  }
  for (std::size_t r = 0; r < row_map.size(); ++r) {
    if (row_map[r] >= 0 && static_cast<std::uint64_t>(row_map[r]) >= new_num_points) {
      fail("remap_rows: row " + std::to_string(r) + " maps to " + std::to_string(row_map[r]) +
           " but the new matrix has " + std::to_string(new_num_points) + " points");
    }
  }
  // A monotone map keeps each column sorted; otherwise sort (and merge rows mapped together).
  bool monotone = true;
  std::int64_t last = -1;
  for (std::int64_t v : row_map) {
    if (v < 0) continue;
    if (v <= last) {
      monotone = false;
      break;
    }
    last = v;
  }
  VisibilityMatrix m(new_num_points);
  m.col_ptr_.reserve(col_ptr_.size());
  m.rows_.reserve(rows_.size());
  for (std::size_t j = 0; j < num_views(); ++j) {
    const std::size_t begin = m.rows_.size();
    for (std::uint32_t r : column(j)) {
      if (row_map[r] >= 0) m.rows_.push_back(static_cast<std::uint32_t>(row_map[r]));
    }
    if (!monotone) {
      const auto first = m.rows_.begin() + static_cast<std::ptrdiff_t>(begin);
      std::sort(first, m.rows_.end());
      m.rows_.erase(std::unique(first, m.rows_.end()), m.rows_.end());
    }
    m.col_ptr_.push_back(m.rows_.size());
  }
  return m;
}

double VisibilityMatrix::coverage(std::span<const std::size_t> cols) const {
  if (num_points_ == 0) return 0.0;
  std::vector<std::uint8_t> seen(num_points_, 0);
  std::size_t count = 0;
  for (std::size_t c : cols) {
    if (c >= num_views()) {
      fail("coverage: column " + std::to_string(c) + " but the matrix has " +
           std::to_string(num_views()) + " views");
    }
    for (std::uint32_t r : column(c)) {
      count += seen[r] == 0;
      seen[r] = 1;
    }
  }
  return static_cast<double>(count) / static_cast<double>(num_points_);
}

double VisibilityMatrix::total_coverage() const {
  if (num_points_ == 0) return 0.0;
  std::vector<std::uint8_t> seen(num_points_, 0);
  std::size_t count = 0;
  for (std::uint32_t r : rows_) {
    count += seen[r] == 0;
    seen[r] = 1;
  }
  return static_cast<double>(count) / static_cast<double>(num_points_);
}

VisibilityMatrix VisibilityMatrix::transposed() const {
  const std::size_t n = num_views();
  if (n > std::size_t{std::numeric_limits<std::uint32_t>::max()} + 1) {
    fail("transposed: too many views for 32-bit row indices");
  }
  // Counting sort by row: visiting columns in order leaves each output column sorted.
  VisibilityMatrix t(n);
  t.col_ptr_.assign(num_points_ + 1, 0);
  for (std::uint32_t r : rows_) ++t.col_ptr_[r + 1];
  for (std::size_t i = 0; i < num_points_; ++i) t.col_ptr_[i + 1] += t.col_ptr_[i];
  t.rows_.resize(rows_.size());
  std::vector<std::uint64_t> next(t.col_ptr_.begin(), t.col_ptr_.end() - 1);
  for (std::size_t j = 0; j < n; ++j) {
    for (std::uint32_t r : column(j)) t.rows_[next[r]++] = static_cast<std::uint32_t>(j);
  }
  return t;
}

std::string VisibilityMatrix::validate() const {
  if (col_ptr_.empty()) return "col_ptr is empty (it needs num_views + 1 entries)";
  if (col_ptr_.front() != 0) {
    return "col_ptr starts at " + std::to_string(col_ptr_.front()) + ", not 0";
  }
  if (col_ptr_.back() != rows_.size()) {
    return "col_ptr ends at " + std::to_string(col_ptr_.back()) + " but there are " +
           std::to_string(rows_.size()) + " row indices";
  }
  for (std::size_t j = 0; j + 1 < col_ptr_.size(); ++j) {
    if (col_ptr_[j + 1] < col_ptr_[j]) {
      return "col_ptr decreases at column " + std::to_string(j) + " (" +
             std::to_string(col_ptr_[j]) + " then " + std::to_string(col_ptr_[j + 1]) + ")";
    }
  }
  for (std::size_t j = 0; j + 1 < col_ptr_.size(); ++j) {
    if (std::string problem = check_column(column(j), num_points_, j); !problem.empty()) {
      return problem;
    }
  }
  return {};
}

std::vector<std::uint8_t> VisibilityMatrix::to_dense() const {
  std::vector<std::uint8_t> dense(num_points_ * num_views(), 0);
  for (std::size_t j = 0; j < num_views(); ++j) {
    for (std::uint32_t r : column(j)) dense[j * num_points_ + r] = 1;
  }
  return dense;
}

VisibilityMatrix boolean_product(const VisibilityMatrix& a, const VisibilityMatrix& b,
                                 int threads) {
  if (b.num_points() != a.num_views()) {
    fail("boolean_product: A is " + std::to_string(a.num_points()) + " x " +
         std::to_string(a.num_views()) + " but B has " + std::to_string(b.num_points()) + " rows");
  }
  const std::size_t m = a.num_points();
  const std::size_t k = b.num_views();
  // Pieces of kPiece output columns, each into its own rows (in parallel), then joined in order.
  // stamp[r] == j + 1 marks row r as already in output column j, so a thread's array is never
  // cleared (column numbers are unique across the pieces).
  constexpr std::size_t kPiece = 256;
  const std::size_t pieces = (k + kPiece - 1) / kPiece;
  std::vector<std::vector<std::uint32_t>> piece_rows(pieces);
  std::vector<std::uint64_t> col_ptr(k + 1, 0);  // column j's size at j + 1, then summed
  tbb::enumerable_thread_specific<std::vector<std::uint64_t>> stamps;
  parallel_for(pieces, threads, [&](std::size_t p0, std::size_t p1) {
    std::vector<std::uint64_t>& stamp = stamps.local();
    if (stamp.size() != m) stamp.assign(m, 0);
    std::vector<std::uint32_t> scratch;
    for (std::size_t piece = p0; piece < p1; ++piece) {
      std::vector<std::uint32_t>& rows = piece_rows[piece];
      for (std::size_t j = piece * kPiece; j < std::min(k, (piece + 1) * kPiece); ++j) {
        const std::size_t before = rows.size();
        const auto sel = b.column(j);
        if (sel.size() == 1) {  // one selected column is already sorted: copy it
          const auto col = a.column(sel[0]);
          rows.insert(rows.end(), col.begin(), col.end());
          col_ptr[j + 1] = rows.size() - before;
          continue;
        }
        scratch.clear();
        const std::uint64_t mark = j + 1;
        for (std::uint32_t l : sel) {
          for (std::uint32_t r : a.column(l)) {
            if (stamp[r] != mark) {
              stamp[r] = mark;
              scratch.push_back(r);
            }
          }
        }
        // Sorting costs c log c; a scan of the markers costs m: take the cheaper.
        const double c = static_cast<double>(scratch.size());
        if (c * std::log2(c + 2.0) < static_cast<double>(m)) {
          std::sort(scratch.begin(), scratch.end());
          rows.insert(rows.end(), scratch.begin(), scratch.end());
        } else {
          for (std::size_t r = 0; r < m; ++r) {
            if (stamp[r] == mark) rows.push_back(static_cast<std::uint32_t>(r));
          }
        }
        col_ptr[j + 1] = rows.size() - before;
      }
    }
  });
  std::partial_sum(col_ptr.begin(), col_ptr.end(), col_ptr.begin());
  std::vector<std::uint32_t> rows(col_ptr.back());
  parallel_for(pieces, threads, [&](std::size_t p0, std::size_t p1) {
    for (std::size_t piece = p0; piece < p1; ++piece) {
      std::copy(piece_rows[piece].begin(), piece_rows[piece].end(),
                rows.begin() + static_cast<std::ptrdiff_t>(col_ptr[piece * kPiece]));
      std::vector<std::uint32_t>().swap(piece_rows[piece]);
    }
  });
  // The result satisfies the invariant by construction; from_csc re-checks it (linear cost).
  return VisibilityMatrix::from_csc(m, std::move(col_ptr), std::move(rows));
}

}  // namespace sightline
