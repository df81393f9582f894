#include "sightline/viewpoints/sparse_sampling.hpp"
#include "sightline/core/timer.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <deque>
#include <limits>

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
  sparse_options.cancel = options.cancel;
  const SparseVisibility sparse =
      build_sparse_visibility(points, scene.caster(), scanner, spec, sparse_options);
  result.sparse = sparse.stats;
  st.sparse_seconds = seconds_since(t0);
  st.rays_cast += sparse.stats.axes_sampled;

  const std::size_t m_sp = sparse.sparse_points.size();
  constexpr std::uint32_t kNotSparse = std::numeric_limits<std::uint32_t>::max();
  std::vector<std::uint32_t> to_sparse(points.size(), kNotSparse);
  for (std::size_t i = 0; i < m_sp; ++i) to_sparse[sparse.sparse_points[i]] = std::uint32_t(i);

  // cov: how many picked views cover each sparse point (whole numbers, so the parallel updates
  // below give the same counts in any order).
  std::vector<std::uint32_t> cov(m_sp, 0);
  std::vector<double> uncov(m_sp, 0.0);
  std::vector<std::uint8_t> taken(sparse.viewpoints.size(), 0);
  const std::size_t blocks = sparse.block_ptr.empty() ? 0 : sparse.block_ptr.size() - 1;
  std::vector<std::int64_t> pick(blocks, -1);
  result.candidates.visibility = VisibilityMatrix(points.size());
  SimulationOptions sim_options;
  sim_options.spec = spec;
  sim_options.threads = options.threads;
  sim_options.cancel = options.cancel;

  st.stop = SamplingStopReason::kIterationLimit;
  for (int iter = 0; iter < options.max_iterations; ++iter) {
    throw_if_cancelled(options.cancel);
    auto ts = std::chrono::steady_clock::now();
    parallel_for(
        m_sp, options.threads,
        [&](std::size_t b, std::size_t e) {
          for (std::size_t i = b; i < e; ++i)
            uncov[i] = std::max(0.0, 1.0 - double(cov[i]) / options.min_cov);
        },
        16384);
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
    parallel_for(views.size(), options.threads, [&](std::size_t b, std::size_t e) {
      const auto count = [&](std::uint32_t i) {
        std::atomic_ref<std::uint32_t>(cov[i]).fetch_add(1, std::memory_order_relaxed);
      };
      for (std::size_t v = b; v < e; ++v) {
        for (std::uint32_t r : sim.visibility.column(v)) {
          if (to_sparse[r] != kNotSparse) count(to_sparse[r]);
        }
        for (std::uint32_t r : sparse.extrapolated.column(picked[v])) count(r);
      }
    });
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
  if (climb_shrinks < 0) return "climb shrinks must be >= 0";
  if (race_rounds < 0) return "race rounds must be >= 0";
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
  double fraction = options.sample_fraction;
  if (options.max_scored > 0 && double(m) * fraction > double(options.max_scored))
    fraction = double(options.max_scored) / double(m);
  if (fraction < 1) {
    const auto threshold = static_cast<std::uint64_t>(fraction * 18446744073709551615.0);
    for (std::size_t i = 0; i < m; ++i) scored[i] = derive_seed(options.seed, i) <= threshold;
  }
  for (std::size_t i = 0; i < m; ++i) st.scored += scored[i];
  SimulationOptions sim_options;
  sim_options.spec = spec;
  sim_options.threads = options.threads;
  sim_options.cancel = options.cancel;
  // Perturbations are scored against the still-uncovered scored points only (their gain is all a
  // step needs); the poses a climb moves to are then simulated fully and become candidates.
  // A race's climbs share the threads: each of them simulates on its share.
  SimulationOptions race_options = sim_options;  // on the step's scored uncovered points
  race_options.threads =
      std::max(1, resolve_threads(options.threads) / std::max(1, options.starts));
  SimulationOptions lead_options = sim_options;  // on the step's scored uncovered points
  std::vector<std::uint8_t> unmasked(m, 0);      // the complement of `uncovered`
  SimulationOptions rest_options = sim_options;  // on the other points
  std::vector<std::uint32_t> merged;
  std::vector<std::size_t> gain_bound;           // per column: at least its new coverage
  auto new_coverage = [&](std::size_t column) {  // true gain: points of the column not covered
    std::size_t g = 0;
    for (std::uint32_t r : candidates.visibility.column(column)) g += covered[r] ? 0 : 1;
    return g;
  };

  // One compass-search climb: where it is, its gain on the masked points, its perturbation scale.
  struct Climb {
    std::size_t column = 0;  // the candidate column it started from
    Pose pose;
    std::size_t gain = 0;
    std::vector<std::uint32_t> measured;  // the pose's measured points among the masked ones
    SightCache projector;                 // its projector's rays (kept while the origin stays)
    RefinementOptions scale;
    std::vector<Pose> moves;
    std::vector<std::vector<std::uint32_t>> move_measured;  // each move's `measured`
    int rounds = 0, shrinks = 0;
    std::size_t views_cast = 0, views_bounded = 0, rays_cast = 0;  // its best_view statistics
    [[nodiscard]] bool done(const RefinementOptions& o) const {
      return rounds > o.climb_rounds || shrinks > o.climb_shrinks;
    }
  };
  auto start_at = [&](std::size_t column) {
    Climb c;
    c.column = column;
    c.pose = candidates.views[column];
    for (std::uint32_t r : candidates.visibility.column(column)) {
      if (uncovered[r]) c.measured.push_back(r);
    }
    c.gain = c.measured.size();
    c.scale = options;
    return c;
  };
  // One round of climb c, simulating with `on`. A perturbation must measure more than
  // `must_exceed` (at least the climb's gain) to count: a race start's last round asks for more
  // than the better ranked starts' gains. A round reads the step's state and writes only its own
  // climb, so the climbs of a race run side by side.
  auto climb_round = [&](Climb& c, std::size_t must_exceed, const SimulationOptions& on) {
    ++c.rounds;
    const auto perturbed = refinement_perturbations(c.pose, scanner, c.scale);
    // The points hidden from the current pose are cast first by the perturbations that may lose.
    // Rolls keep the projector's origin: their projector rays are read from the climb's cache.
    const BestViewHint hint{c.pose, c.measured, &c.projector};
    BestView best = best_view(scene, scanner, perturbed, on, std::max(c.gain, must_exceed), &hint);
    c.views_cast += best.views_cast;
    c.views_bounded += perturbed.size() - best.views_cast;
    c.rays_cast += best.rays_cast;
    if (!best.index) {  // a local optimum at this scale: look closer
      ++c.shrinks;
      c.scale.shift *= options.climb_scale;
      c.scale.depth_shift *= options.climb_scale;
      c.scale.tilt_deg *= options.climb_scale;
      for (double& roll : c.scale.rolls_deg) roll *= options.climb_scale;
      return;
    }
    c.gain = best.visible;  // moved: try the same scale again from here
    c.pose = perturbed[*best.index];
    c.measured = std::move(best.column);
    c.moves.push_back(c.pose);
    c.move_measured.push_back(c.measured);
  };

  for (int step = 0; step < options.steps; ++step) {
    throw_if_cancelled(options.cancel);
    const VisibilityMatrix& a = candidates.visibility;
    // The `starts` best columns by new coverage (ties: lowest index) start the climbs. Lazily:
    // a column's new coverage only shrinks as points get covered, so the last value computed is
    // an upper bound; a max-heap of bounds (ties: lowest index) recomputes its top until the top
    // is exact, which then ranks next (the same ranking as computing every column).
    for (std::size_t j = gain_bound.size(); j < a.num_views(); ++j) {
      gain_bound.push_back(a.column(j).size());
    }
    using Entry = std::pair<std::size_t, std::size_t>;  // (gain or its bound, column)
    const auto ranks_below = [](const Entry& x, const Entry& y) {
      return x.first != y.first ? x.first < y.first : x.second > y.second;
    };
    std::vector<Entry> heap;
    for (std::size_t j = 0; j < a.num_views(); ++j) {
      if (gain_bound[j] > 0) heap.emplace_back(gain_bound[j], j);
    }
    std::make_heap(heap.begin(), heap.end(), ranks_below);
    std::vector<std::uint8_t> exact(a.num_views(), 0);
    std::vector<Entry> ranked;  // (gain, column), best first
    while (!heap.empty() && ranked.size() < std::size_t(options.starts)) {
      std::pop_heap(heap.begin(), heap.end(), ranks_below);
      const Entry top = heap.back();
      heap.pop_back();
      if (exact[top.second]) {
        ranked.push_back(top);
        continue;
      }
      const std::size_t g = new_coverage(top.second);
      gain_bound[top.second] = g;
      exact[top.second] = 1;
      if (g > 0) {
        heap.emplace_back(g, top.second);
        std::push_heap(heap.begin(), heap.end(), ranks_below);
      }
    }
    if (ranked.empty()) break;  // nothing adds coverage
    const std::size_t starts = ranked.size();
    ++st.steps;
    for (std::size_t i = 0; i < m; ++i) uncovered[i] = (!covered[i] && scored[i]) ? 1 : 0;
    const PointSubset step_points(scene, uncovered, options.threads);  // scored by every round
    race_options.subset = &step_points;
    lead_options.subset = &step_points;
    for (std::size_t i = 0; i < m; ++i) unmasked[i] = uncovered[i] ? 0 : 1;
    const PointSubset rest_points(scene, unmasked, options.threads);  // the moves' other points
    rest_options.subset = &rest_points;

    // A race: each start climbs race_rounds rounds; the leader (largest gain, ties: the better
    // ranked start) climbs on to the end. One start: a single climb. The starts climb side by
    // side, round by round. In the last round a start must beat the gains the better ranked
    // starts had after the round before: they end at or above those, so a start that does not
    // beat them is dropped whatever it did (the same leader as racing one start after another).
    std::vector<Climb> race;
    for (std::size_t s = 0; s < starts; ++s) race.push_back(start_at(ranked[s].second));
    std::vector<std::size_t> to_beat(starts, 0);
    for (int r = 0; r < options.race_rounds && starts > 1; ++r) {
      const bool last = r + 1 == options.race_rounds;
      for (std::size_t s = 1; s < starts; ++s) {
        to_beat[s] = last ? std::max(to_beat[s - 1], race[s - 1].gain) : 0;
      }
      parallel_for(starts, options.threads, [&](std::size_t b, std::size_t e) {
        for (std::size_t s = b; s < e; ++s) {
          if (!race[s].done(options)) climb_round(race[s], to_beat[s], race_options);
        }
      });
    }
    std::size_t leader = 0;
    for (std::size_t s = 1; s < starts; ++s) {
      if (race[s].gain > race[leader].gain) leader = s;
    }
    const auto count_rounds = [&](const Climb& c) {
      st.views_simulated += c.views_cast;
      st.views_bounded += c.views_bounded;
      st.rays_cast += c.rays_cast;
    };
    for (std::size_t s = 0; s < starts; ++s) {
      if (s != leader) count_rounds(race[s]);  // the leader's rounds count when it is done
    }
    Climb lead = std::move(race[leader]);
    // Every pose the leader moves to becomes a candidate, simulated on all points: its measured
    // masked points are known from the climb, so only the other points are simulated, each pose
    // as a task handed to the helper threads as soon as the leader is there, while the leader
    // climbs on (a thread the leader's short rounds leave idle takes them up).
    struct Rest {
      std::vector<std::uint32_t> others;
      std::size_t rays = 0;
    };
    std::deque<Rest> rest;  // per move (stable while the moves' simulations write to it)
    run_with_helpers(options.threads, [&](const Spawn& spawn) {
      const auto simulate_moves = [&] {
        while (rest.size() < lead.moves.size()) {
          Rest* out = &rest.emplace_back();
          const Pose pose = lead.moves[rest.size() - 1];
          spawn([&, out, pose] {
            const SimulationResult sim = simulate_views(scene, scanner, {&pose, 1}, rest_options);
            const auto column = sim.visibility.column(0);
            out->others.assign(column.begin(), column.end());
            out->rays = sim.rays_cast;
          });
        }
      };
      simulate_moves();
      while (!lead.done(options)) {
        climb_round(lead, 0, lead_options);
        simulate_moves();
      }
    });
    count_rounds(lead);
    candidates.views.insert(candidates.views.end(), lead.moves.begin(), lead.moves.end());
    for (std::size_t v = 0; v < lead.moves.size(); ++v) {
      const auto& others = rest[v].others;
      const auto& known = lead.move_measured[v];
      merged.resize(others.size() + known.size());
      std::merge(others.begin(), others.end(), known.begin(), known.end(), merged.begin());
      candidates.visibility.append_column(merged);
      st.rays_cast += rest[v].rays;
      ++st.views_simulated;
    }
    // The step's view is the column of largest true new coverage (ties: lowest index), as the
    // greedy evaluation will pick it: the climbs compared sampled gains, which can disagree.
    std::size_t chosen = ranked[0].second, chosen_gain = ranked[0].first;
    for (std::size_t j = a.num_views() - lead.moves.size(); j < a.num_views(); ++j) {
      if (const std::size_t g = new_coverage(j); g > chosen_gain) chosen = j, chosen_gain = g;
    }
    if (chosen != ranked[0].second) ++st.improved;
    for (std::uint32_t r : candidates.visibility.column(chosen)) covered[r] = 1;
  }
  st.seconds = seconds_since(t0);
  return st;
}

}  // namespace sightline
