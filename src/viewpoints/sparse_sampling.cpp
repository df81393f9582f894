#include "sightline/viewpoints/sparse_sampling.hpp"
#include "sightline/core/timer.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "sightline/core/error.hpp"
#include "sightline/core/parallel.hpp"
#include "sightline/core/random.hpp"
#include "sightline/core/units.hpp"

namespace sightline {

std::string SparseSamplingOptions::validate() const {
  if (auto why = sparse.validate(); !why.empty()) return why;
  if (!(min_cov >= 1.0) || !std::isfinite(min_cov)) return "min_cov must be >= 1";
  if (max_iterations < 1) return "max_iterations must be >= 1";
  return {};
}

SparseSamplingResult sparse_iterative_sampling(const SimulationScene& scene,
                                               const ScannerModel& scanner,
                                               const MeasurementSpec& spec,
                                               const SparseSamplingOptions& options) {
  if (auto why = options.validate(); !why.empty()) throw Error("sparse sampling: " + why);
  const SurfacePoints& points = scene.points();
  SparseSamplingResult result;
  SparseSamplingStats& st = result.stats;

  auto t0 = std::chrono::steady_clock::now();
  SparseVisibilityOptions sparse_options = options.sparse;
  sparse_options.threads = options.threads;
  const SparseVisibility sparse =
      build_sparse_visibility(points, scene.caster(), scanner, spec, sparse_options);
  result.sparse = sparse.stats;
  st.sparse_seconds = seconds_since(t0);
  st.rays_cast += sparse.stats.axes_sampled;

  const std::size_t m_sp = sparse.sparse_points.size();
  std::vector<std::int64_t> to_sparse(points.size(), -1);
  for (std::size_t i = 0; i < m_sp; ++i) to_sparse[sparse.sparse_points[i]] = std::int64_t(i);

  std::vector<double> cov(m_sp, 0.0), uncov(m_sp, 0.0);
  std::vector<std::uint8_t> taken(sparse.viewpoints.size(), 0);
  const std::size_t blocks = sparse.block_ptr.empty() ? 0 : sparse.block_ptr.size() - 1;
  std::vector<std::int64_t> pick(blocks, -1);
  result.candidates.visibility = VisibilityMatrix(points.size());
  SimulationOptions sim_options;
  sim_options.spec = spec;
  sim_options.threads = options.threads;

  st.stop = SamplingStopReason::kIterationLimit;
  for (int iter = 0; iter < options.max_iterations; ++iter) {
    auto ts = std::chrono::steady_clock::now();
    for (std::size_t i = 0; i < m_sp; ++i) uncov[i] = std::max(0.0, 1.0 - cov[i] / options.min_cov);
    // Greedy parallel selection: the best remaining column of each position block.
    parallel_for(blocks, options.threads, [&](std::size_t b, std::size_t e) {
      for (std::size_t blk = b; blk < e; ++blk) {
        double best = -1.0;
        std::int64_t best_j = -1;
        for (std::size_t j = sparse.block_ptr[blk]; j < sparse.block_ptr[blk + 1]; ++j) {
          if (taken[j]) continue;
          double s = 0.0;
          for (std::uint32_t r : sparse.extrapolated.column(j)) s += uncov[r];
          if (s > best) best = s, best_j = std::int64_t(j);
        }
        pick[blk] = best >= 1.0 ? best_j : -1;
      }
    });
    std::vector<std::size_t> picked;
    for (std::size_t blk = 0; blk < blocks; ++blk) {
      if (pick[blk] >= 0) picked.push_back(std::size_t(pick[blk]));
    }
    st.selection_seconds += seconds_since(ts);
    if (picked.empty()) {
      st.stop = SamplingStopReason::kNothingPicked;
      break;
    }
    ++st.iterations;
    std::vector<Pose> views;
    for (std::size_t j : picked) {
      taken[j] = 1;
      views.push_back(sparse.viewpoints[j]);
    }
    ts = std::chrono::steady_clock::now();
    SimulationResult sim = simulate_views(scene, scanner, views, sim_options);
    st.simulation_seconds += seconds_since(ts);
    st.rays_cast += sim.rays_cast;
    st.views_simulated += views.size();
    // Dense covers restricted to P_sp, plus the sparse covers of the picks.
    for (std::size_t v = 0; v < views.size(); ++v) {
      for (std::uint32_t r : sim.visibility.column(v)) {
        if (to_sparse[r] >= 0) cov[std::size_t(to_sparse[r])] += 1.0;
      }
      for (std::uint32_t r : sparse.extrapolated.column(picked[v])) cov[r] += 1.0;
    }
    result.candidates.views.insert(result.candidates.views.end(), views.begin(), views.end());
    result.candidates.visibility.append_columns(sim.visibility);
  }
  return result;
}

std::string RefinementOptions::validate() const {
  if (steps < 0) return "refinement steps must be >= 0";
  if (!(shift >= 0) || !std::isfinite(shift)) return "refinement shift must be >= 0";
  if (!(depth_shift >= 0) || !std::isfinite(depth_shift))
    return "refinement depth shift must be >= 0";
  if (climb_rounds < 0) return "climb rounds must be >= 0";
  if (starts < 1) return "refinement starts must be >= 1";
  if (!(sample_fraction > 0 && sample_fraction <= 1)) return "sample fraction must be in (0, 1]";
  if (!(climb_scale > 0 && climb_scale <= 1)) return "climb scale must be in (0, 1]";
  if (!(tilt_deg >= 0) || !std::isfinite(tilt_deg)) return "refinement tilt must be >= 0";
  return {};
}

std::vector<Pose> refinement_perturbations(const Pose& view, const ScannerModel& scanner,
                                           const RefinementOptions& options) {
  std::vector<Pose> out;
  const Frustum& f = scanner.reference_frustum();
  const double r_mid = 0.5 * (f.z_near + f.z_far);
  if (options.shift > 0) {
    for (const Vec3& d : {Vec3(1, 0, 0), Vec3(-1, 0, 0), Vec3(0, 1, 0), Vec3(0, -1, 0)}) {
      out.push_back(view * Pose(options.shift * d, Quat::Identity()));
    }
  }
  if (options.depth_shift > 0) {
    for (double s : {options.depth_shift, -options.depth_shift}) {
      out.push_back(view * Pose(Vec3(0, 0, s), Quat::Identity()));
    }
  }
  for (double roll : options.rolls_deg) {
    out.push_back(view * Pose(Vec3::Zero(), Quat(Eigen::AngleAxisd(deg2rad(roll), Vec3::UnitZ()))));
  }
  if (options.tilt_deg > 0) {
    // Rotate about an image axis through the DOF middle (0, 0, r_mid) of the scanner frame.
    for (const Vec3& axis : {Vec3(1, 0, 0), Vec3(-1, 0, 0), Vec3(0, 1, 0), Vec3(0, -1, 0)}) {
      const Quat q(Eigen::AngleAxisd(deg2rad(options.tilt_deg), axis));
      const Vec3 pivot(0, 0, r_mid);
      out.push_back(view * Pose(pivot - q * pivot, q));
    }
  }
  return out;
}

RefinementStats refine_greedy(const SimulationScene& scene, const ScannerModel& scanner,
                              const MeasurementSpec& spec, ViewCandidates& candidates,
                              const RefinementOptions& options) {
  if (auto why = options.validate(); !why.empty()) throw Error("refinement: " + why);
  const auto t0 = std::chrono::steady_clock::now();
  RefinementStats st;
  const std::size_t m = candidates.visibility.num_points();
  std::vector<std::uint8_t> covered(m, 0), uncovered(m, 1), scored(m, 1);
  if (options.sample_fraction < 1) {
    const auto threshold =
        static_cast<std::uint64_t>(options.sample_fraction * 18446744073709551615.0);
    for (std::size_t i = 0; i < m; ++i) scored[i] = derive_seed(options.seed, i) <= threshold;
  }
  SimulationOptions sim_options;
  sim_options.spec = spec;
  sim_options.threads = options.threads;
  auto gain_of = [&](std::span<const std::uint32_t> col) {
    std::size_t g = 0;
    for (std::uint32_t r : col) g += covered[r] ? 0 : 1;
    return g;
  };
  for (int step = 0; step < options.steps; ++step) {
    const VisibilityMatrix& a = candidates.visibility;
    // The `starts` best columns by new coverage (ties: lowest index) seed the hill climbs.
    std::vector<std::pair<std::size_t, std::size_t>> ranked;  // (gain, column)
    for (std::size_t j = 0; j < a.num_views(); ++j) {
      const std::size_t g = gain_of(a.column(j));
      if (g > 0) ranked.emplace_back(g, j);
    }
    if (ranked.empty()) break;  // nothing adds coverage
    const std::size_t starts = std::min<std::size_t>(ranked.size(), std::size_t(options.starts));
    std::partial_sort(ranked.begin(), ranked.begin() + std::ptrdiff_t(starts), ranked.end(),
                      [](const auto& x, const auto& y) {
                        return x.first != y.first ? x.first > y.first : x.second < y.second;
                      });
    const std::size_t best_j = ranked[0].second;
    ++st.steps;
    // Perturbations are simulated against the still-uncovered points only (their gain is all the
    // step needs); the winner of a round is then simulated fully and becomes a candidate.
    for (std::size_t i = 0; i < m; ++i) uncovered[i] = (!covered[i] && scored[i]) ? 1 : 0;
    SimulationOptions masked = sim_options;
    masked.point_mask = uncovered;
    std::size_t chosen = best_j;
    std::size_t chosen_gain = 0;  // gain on the scored points, comparable with the perturbations'
    for (std::size_t s = 0; s < starts; ++s) {
      std::size_t climb = ranked[s].second;
      std::size_t climb_gain = 0;
      for (std::uint32_t r : a.column(climb)) climb_gain += uncovered[r];
      Pose pose = candidates.views[climb];
      RefinementOptions round = options;
      for (int r = 0; r <= options.climb_rounds; ++r) {
        const auto perturbed = refinement_perturbations(pose, scanner, round);
        SimulationResult sim = simulate_views(scene, scanner, perturbed, masked);
        st.views_simulated += perturbed.size();
        st.rays_cast += sim.rays_cast;
        std::size_t winner = perturbed.size();
        for (std::size_t v = 0; v < perturbed.size(); ++v) {
          const std::size_t g = sim.visibility.column(v).size();
          if (g > climb_gain) climb_gain = g, winner = v;
        }
        if (winner == perturbed.size()) {  // a local optimum at this scale: look closer
          round.shift *= options.climb_scale;
          round.depth_shift *= options.climb_scale;
          round.tilt_deg *= options.climb_scale;
          for (double& roll : round.rolls_deg) roll *= options.climb_scale;
          continue;
        }
        pose = perturbed[winner];  // moved: try the same scale again from here
        SimulationResult full =
            simulate_views(scene, scanner, std::vector<Pose>{pose}, sim_options);
        st.rays_cast += full.rays_cast;
        ++st.views_simulated;
        climb = candidates.views.size();
        candidates.views.push_back(pose);
        candidates.visibility.append_columns(full.visibility);
      }
      if (s == 0 || climb_gain > chosen_gain) chosen = climb, chosen_gain = climb_gain;
    }
    if (chosen != best_j) ++st.improved;
    for (std::uint32_t r : candidates.visibility.column(chosen)) covered[r] = 1;
  }
  st.seconds = seconds_since(t0);
  return st;
}

}  // namespace sightline
