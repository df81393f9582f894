// The exact partial set cover: dispatch, and the integer program solved by CBC (C interface).
// The branch and bound is in branch_bound.cpp. See docs/cover.md.
#include <Cbc_C_Interface.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <mutex>
#include <numeric>

#include "branch_bound.hpp"
#include "point_columns.hpp"
#include "sightline/core/error.hpp"
#include "sightline/cover/set_cover.hpp"

namespace sightline {

const char* to_string(ExactCoverStatus status) {
  switch (status) {
    case ExactCoverStatus::kTooLarge:
      return "too large (not attempted)";
    case ExactCoverStatus::kOptimal:
      return "optimal";
    case ExactCoverStatus::kTimeLimit:
      return "time limit";
    case ExactCoverStatus::kNoSolution:
      return "no solution";
    case ExactCoverStatus::kInfeasible:
      return "infeasible";
  }
  return "?";
}

const char* to_string(ExactCoverMethod method) {
  return method == ExactCoverMethod::kBranchAndBound ? "branch and bound" : "integer program";
}

std::string ExactCoverOptions::validate() const {
  if (!(coverage_target > 0.0 && coverage_target <= 1.0))
    return "coverage_target must be in (0, 1], got " + std::to_string(coverage_target);
  if (!(time_limit >= 0.0)) return "time_limit must be >= 0 s";
  if (threads < 0) return "threads must be >= 0";
  return {};
}

namespace {

// CBC's solver driver (CbcMain1, used by Cbc_solve) keeps global state; serialise its use.
std::mutex& cbc_mutex() {
  static std::mutex m;
  return m;
}

struct ModelDeleter {
  void operator()(Cbc_Model* m) const { Cbc_deleteModel(m); }
};

}  // namespace

ExactCoverResult exact_set_cover(const VisibilityMatrix& a, const ExactCoverOptions& options) {
  if (const std::string problem = options.validate(); !problem.empty())
    throw Error("exact set cover options: " + problem);
  const auto start = std::chrono::steady_clock::now();
  ExactCoverResult result;
  result.method = options.method;
  const std::size_t m = a.num_points();
  const std::size_t required = required_points(options.coverage_target, m);
  std::vector<std::uint8_t> seen_by_some(m, 0);
  for (std::uint32_t r : a.row_indices()) seen_by_some[r] = 1;
  const auto coverable = static_cast<std::size_t>(
      std::count(seen_by_some.begin(), seen_by_some.end(), std::uint8_t{1}));

  const auto finish = [&](std::vector<std::size_t> views) {
    std::sort(views.begin(), views.end());
    result.views = std::move(views);
    std::vector<std::uint8_t> seen(m, 0);
    result.covered_points = 0;
    for (std::size_t j : result.views)
      for (std::uint32_t r : a.column(j)) result.covered_points += seen[r] == 0, seen[r] = 1;
    result.coverage =
        m == 0 ? 0.0 : static_cast<double>(result.covered_points) / static_cast<double>(m);
    result.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return result;
  };

  if (required > coverable) {
    result.status = ExactCoverStatus::kInfeasible;
    return finish({});
  }
  if (required == 0) {
    result.status = ExactCoverStatus::kOptimal;
    return finish({});
  }

  if (options.method == ExactCoverMethod::kBranchAndBound) {
    detail::BranchAndBoundOptions bo;
    bo.time_limit = options.time_limit;
    bo.maximize_coverage = options.maximize_coverage;
    bo.threads = options.threads;
    const detail::BranchAndBoundResult b = detail::branch_and_bound_cover(
        a, required, greedy_set_cover(a, a.num_views(), options.coverage_target).views, bo);
    result.status = b.optimal ? ExactCoverStatus::kOptimal : ExactCoverStatus::kTimeLimit;
    result.lower_bound = b.lower_bound;
    result.dominated_columns = b.dominated_columns;
    result.nodes = b.nodes;
    finish(b.views);
    if (result.covered_points < required)
      throw Error("exact set cover: branch and bound returned a set below the target");
    return result;
  }

  // The integer program. Merge points with identical covering sets: sort coverable points by
  // their column lists.
  const detail::PointColumns pc(a);
  std::vector<std::uint32_t> points;
  for (std::size_t i = 0; i < m; ++i)
    if (!pc.of(i).empty()) points.push_back(static_cast<std::uint32_t>(i));
  const auto lex_less = [&](std::uint32_t x, std::uint32_t y) {
    const auto sx = pc.of(x), sy = pc.of(y);
    return std::lexicographical_compare(sx.begin(), sx.end(), sy.begin(), sy.end());
  };
  std::sort(points.begin(), points.end(), lex_less);
  std::vector<std::uint32_t> rep;  // a representative point per merged row
  std::vector<double> weight;      // multiplicity
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (i > 0 && !lex_less(points[i - 1], points[i])) {
      weight.back() += 1.0;
    } else {
      rep.push_back(points[i]);
      weight.push_back(1.0);
    }
  }
  const std::size_t rows = rep.size();
  result.merged_rows = rows;

  // Views (variables x) = columns covering something; merged rows each column covers.
  std::vector<std::vector<int>> col_rows(a.num_views());
  for (std::size_t r = 0; r < rows; ++r)
    for (std::uint32_t j : pc.of(rep[r])) col_rows[j].push_back(static_cast<int>(r));
  std::vector<std::size_t> var_col;
  for (std::size_t j = 0; j < a.num_views(); ++j)
    if (!col_rows[j].empty()) var_col.push_back(j);
  const std::size_t nx = var_col.size();
  std::size_t entries = 0;
  for (std::size_t j : var_col) entries += col_rows[j].size();
  if (options.max_entries > 0 && entries > options.max_entries) {
    result.status = ExactCoverStatus::kTooLarge;
    result.variables = nx + rows;
    return finish({});
  }
  const std::size_t nvars = nx + rows;
  result.variables = nvars;
  if (nvars > static_cast<std::size_t>(std::numeric_limits<int>::max() / 2))
    throw Error("exact set cover: program too large for CBC");

  // Constraint rows: r < rows: y_r - sum_{j covers r} x_j <= 0; row `rows`: sum w_r y_r >= R.
  std::vector<CoinBigIndex> start_idx{0};
  std::vector<int> index;
  std::vector<double> value;
  for (std::size_t v = 0; v < nx; ++v) {
    for (int r : col_rows[var_col[v]]) {
      index.push_back(r);
      value.push_back(-1.0);
    }
    start_idx.push_back(static_cast<CoinBigIndex>(index.size()));
  }
  for (std::size_t r = 0; r < rows; ++r) {
    index.push_back(static_cast<int>(r));
    value.push_back(1.0);
    index.push_back(static_cast<int>(rows));
    value.push_back(weight[r]);
    start_idx.push_back(static_cast<CoinBigIndex>(index.size()));
  }
  const double inf = std::numeric_limits<double>::max();
  std::vector<double> col_lb(nvars, 0.0), col_ub(nvars, 1.0), obj(nvars, 0.0);
  for (std::size_t v = 0; v < nx; ++v) obj[v] = 1.0;
  if (options.maximize_coverage)
    for (std::size_t r = 0; r < rows; ++r)
      obj[nx + r] = -weight[r] / (static_cast<double>(m) + 1.0);
  std::vector<double> row_lb(rows + 1, -inf), row_ub(rows + 1, 0.0);
  row_lb[rows] = static_cast<double>(required);
  row_ub[rows] = inf;

  std::lock_guard<std::mutex> lock(cbc_mutex());
  std::unique_ptr<Cbc_Model, ModelDeleter> model(Cbc_newModel());
  Cbc_loadProblem(model.get(), static_cast<int>(nvars), static_cast<int>(rows + 1),
                  start_idx.data(), index.data(), value.data(), col_lb.data(), col_ub.data(),
                  obj.data(), row_lb.data(), row_ub.data());
  for (std::size_t v = 0; v < nx; ++v) Cbc_setInteger(model.get(), static_cast<int>(v));
  Cbc_setLogLevel(model.get(), 0);
  Cbc_setParameter(model.get(), "log", "0");
  Cbc_setParameter(model.get(), "slog", "0");
  if (options.time_limit > 0.0) {
    Cbc_setMaximumSeconds(model.get(), options.time_limit);
    Cbc_setParameter(model.get(), "sec", std::to_string(options.time_limit).c_str());
    Cbc_setParameter(model.get(), "timeMode", "elapsed");  // wall clock, not CPU time
  }

  // Start from the plain greedy solution (x of its views, y of the rows they cover).
  {
    const GreedyCoverResult greedy = greedy_set_cover(a, a.num_views(), options.coverage_target);
    if (greedy.covered_points >= required) {
      std::vector<int> idx;
      std::vector<double> val;
      std::vector<std::uint8_t> in(a.num_views(), 0);
      for (std::size_t j : greedy.views) in[j] = 1;
      for (std::size_t v = 0; v < nx; ++v)
        if (in[var_col[v]]) idx.push_back(static_cast<int>(v)), val.push_back(1.0);
      for (std::size_t r = 0; r < rows; ++r) {
        const auto cols = pc.of(rep[r]);
        if (std::any_of(cols.begin(), cols.end(), [&](std::uint32_t j) { return in[j] != 0; }))
          idx.push_back(static_cast<int>(nx + r)), val.push_back(1.0);
      }
      Cbc_setMIPStartI(model.get(), static_cast<int>(idx.size()), idx.data(), val.data());
    }
  }

  Cbc_solve(model.get());

  const double* sol = Cbc_bestSolution(model.get());
  std::vector<std::size_t> views;
  if (sol != nullptr)
    for (std::size_t v = 0; v < nx; ++v)
      if (sol[v] > 0.5) views.push_back(var_col[v]);
  const double bound = Cbc_getBestPossibleObjValue(model.get());
  if (Cbc_isProvenOptimal(model.get()) && sol != nullptr) {
    result.status = ExactCoverStatus::kOptimal;
    result.lower_bound = views.size();
  } else if (Cbc_isProvenInfeasible(model.get()) && sol == nullptr) {
    result.status = ExactCoverStatus::kInfeasible;  // not expected: feasibility checked above
  } else {
    result.status = sol != nullptr ? ExactCoverStatus::kTimeLimit : ExactCoverStatus::kNoSolution;
    // Objective = views - reward with reward in [0, 1): views >= bound.
    result.lower_bound =
        std::isfinite(bound) && bound > 0.0 ? static_cast<std::size_t>(std::ceil(bound - 1e-6)) : 1;
  }
  finish(std::move(views));
  // Defensive: the solution must meet the target (CBC tolerances); otherwise report it.
  if (result.status != ExactCoverStatus::kInfeasible && !result.views.empty() &&
      result.covered_points < required)
    throw Error("exact set cover: CBC returned a solution below the coverage target");
  return result;
}

}  // namespace sightline
