// VisibilityMatrix and boolean_product against dense references (brute force) and the paper's
// worked example, eq. (4).
#include "sightline/visibility/visibility_matrix.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <vector>

#include "sightline/core/error.hpp"
#include "sightline/core/random.hpp"

namespace sightline {
namespace {

using Dense = std::vector<std::uint8_t>;  // column-major, m x n

Dense random_dense(Rng& rng, std::size_t m, std::size_t n, double density) {
  Dense d(m * n);
  for (auto& v : d) v = uniform01(rng) < density ? 1 : 0;
  return d;
}

// Column-major dense from a row-major literal (as matrices are printed).
Dense from_rows(std::size_t m, std::size_t n, const std::vector<int>& row_major) {
  Dense d(m * n);
  for (std::size_t i = 0; i < m; ++i)
    for (std::size_t j = 0; j < n; ++j)
      d[j * m + i] = static_cast<std::uint8_t>(row_major[i * n + j]);
  return d;
}

TEST(VisibilityMatrix, DefaultIsEmptyAndValid) {
  VisibilityMatrix m(5);
  EXPECT_EQ(m.num_points(), 5u);
  EXPECT_EQ(m.num_views(), 0u);
  EXPECT_EQ(m.nnz(), 0u);
  EXPECT_EQ(m.validate(), "");
  EXPECT_EQ(m.total_coverage(), 0.0);
  EXPECT_EQ(VisibilityMatrix().coverage({}), 0.0);
}

TEST(VisibilityMatrix, FromCscAcceptsValid) {
  const auto m = VisibilityMatrix::from_csc(4, {0, 2, 2, 3}, {0, 3, 1});
  EXPECT_EQ(m.num_views(), 3u);
  EXPECT_EQ(m.nnz(), 3u);
  ASSERT_EQ(m.column(0).size(), 2u);
  EXPECT_EQ(m.column(0)[1], 3u);
  EXPECT_TRUE(m.column(1).empty());
  EXPECT_EQ(m.column(2)[0], 1u);
}

TEST(VisibilityMatrix, FromCscRejectsEachViolation) {
  // Unsorted rows in a column.
  EXPECT_THROW(VisibilityMatrix::from_csc(4, {0, 2}, {3, 1}), Error);
  // Duplicate row in a column.
  EXPECT_THROW(VisibilityMatrix::from_csc(4, {0, 2}, {1, 1}), Error);
  // Row >= number of points.
  EXPECT_THROW(VisibilityMatrix::from_csc(4, {0, 1}, {4}), Error);
  // Non-monotone col_ptr.
  EXPECT_THROW(VisibilityMatrix::from_csc(4, {0, 2, 1, 3}, {0, 1, 2}), Error);
  // Wrong start.
  EXPECT_THROW(VisibilityMatrix::from_csc(4, {1, 2}, {0, 1}), Error);
  // Wrong end (too short and too long for the row array).
  EXPECT_THROW(VisibilityMatrix::from_csc(4, {0, 1}, {0, 1}), Error);
  EXPECT_THROW(VisibilityMatrix::from_csc(4, {0, 3}, {0, 1}), Error);
  // Empty col_ptr.
  EXPECT_THROW(VisibilityMatrix::from_csc(4, {}, {}), Error);
  // Sorted across columns is not required: each column on its own.
  EXPECT_NO_THROW(VisibilityMatrix::from_csc(4, {0, 1, 2}, {3, 0}));
}

TEST(VisibilityMatrix, ErrorMessagesNameTheProblem) {
  try {
    (void)VisibilityMatrix::from_csc(4, {0, 2}, {1, 1});
    FAIL() << "no throw";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("strictly increasing"), std::string::npos) << e.what();
  }
  try {
    (void)VisibilityMatrix::from_csc(4, {0, 1}, {7});
    FAIL() << "no throw";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("row 7"), std::string::npos) << e.what();
  }
}

TEST(VisibilityMatrix, AppendColumnChecks) {
  VisibilityMatrix m(3);
  m.append_column(std::vector<std::uint32_t>{0, 2});
  m.append_column({});
  EXPECT_THROW(m.append_column(std::vector<std::uint32_t>{2, 1}), Error);
  EXPECT_THROW(m.append_column(std::vector<std::uint32_t>{1, 1}), Error);
  EXPECT_THROW(m.append_column(std::vector<std::uint32_t>{3}), Error);
  EXPECT_EQ(m.num_views(), 2u);  // the failed appends left it unchanged
  EXPECT_EQ(m.validate(), "");
  EXPECT_EQ(m.to_dense(), from_rows(3, 2, {1, 0, 0, 0, 1, 0}));
}

TEST(VisibilityMatrix, FromDenseRoundTripAndSizeCheck) {
  Rng rng(1);
  for (int trial = 0; trial < 50; ++trial) {
    const std::size_t m = uniform_index(rng, 12), n = uniform_index(rng, 12);
    const Dense d = random_dense(rng, m, n, uniform01(rng));
    const auto v = VisibilityMatrix::from_dense(m, n, d);
    EXPECT_EQ(v.validate(), "");
    EXPECT_EQ(v.to_dense(), d);
    EXPECT_EQ(v.nnz(), static_cast<std::size_t>(std::count(d.begin(), d.end(), 1)));
  }
  const Dense d(5, 0);
  EXPECT_THROW(VisibilityMatrix::from_dense(2, 3, d), Error);
}

TEST(VisibilityMatrix, CoverageMatchesBruteForce) {
  Rng rng(2);
  for (int trial = 0; trial < 100; ++trial) {
    const std::size_t m = 1 + uniform_index(rng, 30), n = uniform_index(rng, 10);
    const Dense d = random_dense(rng, m, n, 0.3 * uniform01(rng));
    const auto v = VisibilityMatrix::from_dense(m, n, d);
    std::vector<std::size_t> cols;
    for (std::size_t j = 0; j < n; ++j)
      if (uniform01(rng) < 0.5) cols.push_back(j);
    if (n > 0) cols.push_back(uniform_index(rng, n));  // a repeated column must not count twice
    std::size_t covered = 0, covered_all = 0;
    for (std::size_t i = 0; i < m; ++i) {
      bool any = false, any_all = false;
      for (std::size_t j : cols) any = any || d[j * m + i];
      for (std::size_t j = 0; j < n; ++j) any_all = any_all || d[j * m + i];
      covered += any;
      covered_all += any_all;
    }
    EXPECT_DOUBLE_EQ(v.coverage(cols), static_cast<double>(covered) / m);
    EXPECT_DOUBLE_EQ(v.total_coverage(), static_cast<double>(covered_all) / m);
  }
  const auto v = VisibilityMatrix::from_dense(2, 1, Dense{1, 0});
  const std::vector<std::size_t> bad{1};
  EXPECT_THROW((void)v.coverage(bad), Error);
}

TEST(VisibilityMatrix, TransposeMatchesDenseTranspose) {
  Rng rng(3);
  for (int trial = 0; trial < 100; ++trial) {
    const std::size_t m = uniform_index(rng, 20), n = uniform_index(rng, 20);
    const Dense d = random_dense(rng, m, n, uniform01(rng));
    const auto v = VisibilityMatrix::from_dense(m, n, d);
    const auto t = v.transposed();
    EXPECT_EQ(t.validate(), "");
    ASSERT_EQ(t.num_points(), n);
    ASSERT_EQ(t.num_views(), m);
    Dense dt(n * m);
    for (std::size_t i = 0; i < m; ++i)
      for (std::size_t j = 0; j < n; ++j) dt[i * n + j] = d[j * m + i];
    EXPECT_EQ(t.to_dense(), dt);
    EXPECT_EQ(t.transposed(), v);
  }
}

TEST(VisibilityMatrix, SelectColumnsMatchesDense) {
  Rng rng(4);
  for (int trial = 0; trial < 100; ++trial) {
    const std::size_t m = uniform_index(rng, 15), n = 1 + uniform_index(rng, 15);
    const Dense d = random_dense(rng, m, n, uniform01(rng));
    const auto v = VisibilityMatrix::from_dense(m, n, d);
    std::vector<std::size_t> cols(uniform_index(rng, 2 * n));
    for (auto& c : cols) c = uniform_index(rng, n);  // any order, repeats allowed
    Dense ref;
    for (std::size_t c : cols) ref.insert(ref.end(), d.begin() + c * m, d.begin() + (c + 1) * m);
    const auto s = v.select_columns(cols);
    EXPECT_EQ(s.validate(), "");
    EXPECT_EQ(s.num_points(), m);
    EXPECT_EQ(s.num_views(), cols.size());
    EXPECT_EQ(s.to_dense(), ref);
  }
  const auto v = VisibilityMatrix::from_dense(1, 1, Dense{1});
  const std::vector<std::size_t> bad{1};
  EXPECT_THROW((void)v.select_columns(bad), Error);
}

TEST(VisibilityMatrix, RemapRowsMatchesDense) {
  Rng rng(5);
  for (int trial = 0; trial < 100; ++trial) {
    const std::size_t m = uniform_index(rng, 20), n = uniform_index(rng, 10);
    const Dense d = random_dense(rng, m, n, uniform01(rng));
    const auto v = VisibilityMatrix::from_dense(m, n, d);
    // A random injective partial map (a permutation of the kept rows, possibly non-monotone),
    // and on odd trials a non-injective one (two rows onto one: binary OR).
    const std::size_t new_m = uniform_index(rng, m + 3);
    std::vector<std::int64_t> map(m, -1);
    std::vector<std::int64_t> targets(new_m);
    for (std::size_t r = 0; r < new_m; ++r) targets[r] = static_cast<std::int64_t>(r);
    portable_shuffle(targets.begin(), targets.end(), rng);
    for (std::size_t r = 0; r < m && r < new_m; ++r) {
      if (uniform01(rng) < 0.7) map[r] = targets[r];
    }
    if (trial % 2 == 1 && new_m > 0) {
      for (auto& x : map)
        if (uniform01(rng) < 0.3) x = static_cast<std::int64_t>(uniform_index(rng, new_m));
    }
    Dense ref(new_m * n, 0);
    for (std::size_t j = 0; j < n; ++j)
      for (std::size_t r = 0; r < m; ++r)
        if (d[j * m + r] && map[r] >= 0) ref[j * new_m + static_cast<std::size_t>(map[r])] = 1;
    const auto out = v.remap_rows(map, new_m);
    EXPECT_EQ(out.validate(), "");
    EXPECT_EQ(out.num_points(), new_m);
    EXPECT_EQ(out.num_views(), n);
    EXPECT_EQ(out.to_dense(), ref);
  }
  const auto v = VisibilityMatrix::from_dense(2, 1, Dense{1, 1});
  EXPECT_THROW((void)v.remap_rows(std::vector<std::int64_t>{0}, 2), Error);     // wrong size
  EXPECT_THROW((void)v.remap_rows(std::vector<std::int64_t>{0, 2}, 2), Error);  // out of range
}

TEST(VisibilityMatrix, AppendColumnsMatchesDenseConcatenation) {
  Rng rng(6);
  for (int trial = 0; trial < 50; ++trial) {
    const std::size_t m = uniform_index(rng, 15);
    const std::size_t n1 = uniform_index(rng, 8), n2 = uniform_index(rng, 8);
    const Dense d1 = random_dense(rng, m, n1, uniform01(rng));
    const Dense d2 = random_dense(rng, m, n2, uniform01(rng));
    auto v = VisibilityMatrix::from_dense(m, n1, d1);
    v.append_columns(VisibilityMatrix::from_dense(m, n2, d2));
    Dense ref = d1;
    ref.insert(ref.end(), d2.begin(), d2.end());
    EXPECT_EQ(v.validate(), "");
    EXPECT_EQ(v.num_views(), n1 + n2);
    EXPECT_EQ(v.to_dense(), ref);
  }
  VisibilityMatrix a(3);
  EXPECT_THROW(a.append_columns(VisibilityMatrix(4)), Error);
}

Dense dense_product(const Dense& a, const Dense& b, std::size_t m, std::size_t n, std::size_t k) {
  Dense c(m * k, 0);
  for (std::size_t i = 0; i < m; ++i)
    for (std::size_t j = 0; j < k; ++j)
      for (std::size_t l = 0; l < n; ++l)
        if (a[l * m + i] && b[j * n + l]) {
          c[j * m + i] = 1;
          break;
        }
  return c;
}

TEST(BooleanProduct, MatchesDenseOnRandomInputs) {
  Rng rng(7);
  for (int trial = 0; trial < 200; ++trial) {
    const std::size_t m = uniform_index(rng, 40), n = uniform_index(rng, 12),
                      k = uniform_index(rng, 12);
    // Densities from very sparse to full, so both the sort and the marker-scan paths run.
    const double da = trial % 10 == 0 ? 1.0 : uniform01(rng);
    const double db = trial % 7 == 0 ? 0.0 : uniform01(rng);
    const Dense a = random_dense(rng, m, n, da);
    const Dense b = random_dense(rng, n, k, db);
    const auto c = boolean_product(VisibilityMatrix::from_dense(m, n, a),
                                   VisibilityMatrix::from_dense(n, k, b));
    EXPECT_EQ(c.validate(), "");
    ASSERT_EQ(c.num_points(), m);
    ASSERT_EQ(c.num_views(), k);
    EXPECT_EQ(c.to_dense(), dense_product(a, b, m, n, k)) << "trial " << trial;
  }
}

TEST(BooleanProduct, ManyColumnsInParallelMatchDense) {
  // More output columns than one parallel piece (256), mixed densities per column, so the
  // pieces' join and the per-thread markers are exercised; every thread count gives C exactly.
  Rng rng(11);
  const std::size_t m = 300, n = 60, k = 900;
  const Dense a = random_dense(rng, m, n, 0.1);
  Dense b(n * k, 0);
  for (std::size_t j = 0; j < k; ++j) {
    const double density = j % 3 == 0 ? 0.02 : (j % 3 == 1 ? 0.2 : 0.9);
    for (std::size_t l = 0; l < n; ++l) b[j * n + l] = uniform01(rng) < density ? 1 : 0;
  }
  const auto am = VisibilityMatrix::from_dense(m, n, a);
  const auto bm = VisibilityMatrix::from_dense(n, k, b);
  const Dense expected = dense_product(a, b, m, n, k);
  for (int threads : {1, 2, 4, 0}) {
    const auto c = boolean_product(am, bm, threads);
    EXPECT_EQ(c.validate(), "") << threads << " threads";
    EXPECT_EQ(c.to_dense(), expected) << threads << " threads";
  }
}

TEST(BooleanProduct, RejectsSizeMismatch) {
  const auto a = VisibilityMatrix::from_dense(3, 2, Dense(6, 1));
  const auto b = VisibilityMatrix::from_dense(3, 2, Dense(6, 1));
  EXPECT_THROW((void)boolean_product(a, b), Error);
}

// The paper's eq. (4): the sparse visibility A'_sp (8 points x 4 centroids) times the orientation
// adjacency A_cams (4 x 4) extrapolates the visibility inside one position bin.
TEST(BooleanProduct, PaperExampleEquation4) {
  const Dense a_sp = from_rows(8, 4, {1, 0, 0, 0,  //
                                      1, 0, 0, 0,  //
                                      0, 1, 0, 0,  //
                                      0, 1, 0, 0,  //
                                      0, 1, 0, 0,  //
                                      0, 0, 1, 0,  //
                                      0, 0, 0, 1,  //
                                      0, 0, 0, 1});
  const Dense a_cams = from_rows(4, 4,
                                 {1, 1, 0, 0,  //
                                  1, 1, 1, 0,  //
                                  0, 1, 1, 0,  //
                                  0, 0, 0, 1});
  const Dense expected = from_rows(8, 4, {1, 1, 0, 0,  //
                                          1, 1, 0, 0,  //
                                          1, 1, 1, 0,  //
                                          1, 1, 1, 0,  //
                                          1, 1, 1, 0,  //
                                          0, 1, 1, 0,  //
                                          0, 0, 0, 1,  //
                                          0, 0, 0, 1});
  const auto c = boolean_product(VisibilityMatrix::from_dense(8, 4, a_sp),
                                 VisibilityMatrix::from_dense(4, 4, a_cams));
  EXPECT_EQ(c.to_dense(), expected);
  EXPECT_EQ(c.nnz(), 17u);
}

}  // namespace
}  // namespace sightline
