// The only translation unit that sees OMPL (RRT-Connect behind plan_joint_path).
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <mutex>

#include "motion/segment.hpp"
#include "sightline/core/error.hpp"
#include "sightline/core/random.hpp"
#include "sightline/core/timer.hpp"
#include "sightline/motion/path_planner.hpp"

namespace sightline::motion {
namespace {

namespace ob = ompl::base;
namespace og = ompl::geometric;

// OMPL's console is process-wide: silenced once (no seed is set process-wide; every RNG that
// shapes a path is seeded from the call's seed below, docs/motion.md).
void silence_ompl_once() {
  static std::once_flag flag;
  std::call_once(flag, [] {
    ompl::msg::noOutputHandler();
    ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  });
}

std::uint_fast32_t local_seed(std::uint64_t seed) {
  const auto s = static_cast<std::uint_fast32_t>(mix64(seed) & 0xffffffffU);
  return s == 0 ? 1 : s;
}

// The RNGs that shape a path (the sampler's, RRT-Connect's and the simplifier's) are OMPL
// classes' protected members; these subclasses seed them from the call's seed, so a path depends
// only on the query and the seed, not on how many OMPL RNGs the process created before.
class SeededSampler : public ob::RealVectorStateSampler {
 public:
  SeededSampler(const ob::StateSpace* space, std::uint64_t seed)
      : ob::RealVectorStateSampler(space) {
    rng_.setLocalSeed(local_seed(seed));
  }
};

class SeededRRTConnect : public og::RRTConnect {
 public:
  SeededRRTConnect(const ob::SpaceInformationPtr& si, std::uint64_t seed) : og::RRTConnect(si) {
    rng_.setLocalSeed(local_seed(seed));
  }
};

class SeededSimplifier : public og::PathSimplifier {
 public:
  SeededSimplifier(const ob::SpaceInformationPtr& si, std::uint64_t seed) : og::PathSimplifier(si) {
    rng_.setLocalSeed(local_seed(seed));
  }
};

// OMPL's motion checks go through the same interpolation rule as segment_valid, so a motion OMPL
// accepts passes validate_path at the same resolution (no corner clipped between other samples).
class SeamMotionValidator : public ob::MotionValidator {
 public:
  SeamMotionValidator(ob::SpaceInformation* si, StateValidity valid, double resolution,
                      std::size_t dimension, std::size_t* counter)
      : ob::MotionValidator(si),
        valid_state_(std::move(valid)),
        resolution_(resolution),
        n_(dimension),
        counter_(counter) {}

  bool checkMotion(const ob::State* s1, const ob::State* s2) const override {
    std::pair<ob::State*, double> unused{nullptr, 0.0};
    return checkMotion(s1, s2, unused);
  }

  bool checkMotion(const ob::State* s1, const ob::State* s2,
                   std::pair<ob::State*, double>& last_valid) const override {
    const std::span<const double> a(values(s1), n_), b(values(s2), n_);
    const std::size_t steps = detail::segment_steps(a, b, resolution_);
    // s1 is valid by OMPL's contract: start at state 1.
    const std::size_t bad = detail::first_invalid_state(valid_state_, a, b, steps, 1, counter_);
    if (bad == steps + 1) {
      ++valid_;
      return true;
    }
    const std::size_t last = bad - 1;
    last_valid.second = static_cast<double>(last) / static_cast<double>(steps);
    if (last_valid.first != nullptr) {
      std::vector<double> q;
      detail::segment_state(a, b, last, steps, q);
      std::copy(q.begin(), q.end(),
                last_valid.first->as<ob::RealVectorStateSpace::StateType>()->values);
    }
    ++invalid_;
    return false;
  }

 private:
  static const double* values(const ob::State* s) {
    return s->as<ob::RealVectorStateSpace::StateType>()->values;
  }
  StateValidity valid_state_;
  double resolution_;
  std::size_t n_;
  std::size_t* counter_;
};

}  // namespace

const char* to_string(PathStatus status) {
  switch (status) {
    case PathStatus::kSolved:
      return "solved";
    case PathStatus::kStartOutOfLimits:
      return "start out of limits";
    case PathStatus::kGoalOutOfLimits:
      return "goal out of limits";
    case PathStatus::kStartInvalid:
      return "start in collision";
    case PathStatus::kGoalInvalid:
      return "goal in collision";
    case PathStatus::kNoPath:
      return "no path within the iteration budget";
    case PathStatus::kTimeCapped:
      return "no path within the safety cap";
    case PathStatus::kPlannerFailed:
      return "planner failed";
  }
  return "?";
}

JointPath plan_joint_path(const JointSpace& space, const StateValidity& validity,
                          std::span<const double> start, std::span<const double> goal,
                          const PathPlannerOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  if (auto p = space.validate(); !p.empty()) throw Error("path planner: " + p);
  if (auto p = options.validate(); !p.empty()) throw Error("path planner: " + p);
  if (!validity) throw Error("path planner: no state validity function");
  const std::size_t n = space.dimension();
  if (start.size() != n || goal.size() != n) {
    throw Error("path planner: start and goal need " + std::to_string(n) + " values, got " +
                std::to_string(start.size()) + " and " + std::to_string(goal.size()));
  }

  JointPath result;
  auto fail = [&](PathStatus status, std::string why) {
    result.status = status;
    result.waypoints.clear();
    result.failure = std::move(why);
    result.planning_seconds = seconds_since(t0);
    return result;
  };
  if (!space.contains(start))
    return fail(PathStatus::kStartOutOfLimits, "the start is outside the joint limits");
  if (!space.contains(goal))
    return fail(PathStatus::kGoalOutOfLimits, "the goal is outside the joint limits");
  ++result.states_checked;
  if (!validity(start))
    return fail(PathStatus::kStartInvalid, "the start is in collision (invalid)");
  ++result.states_checked;
  if (!validity(goal)) return fail(PathStatus::kGoalInvalid, "the goal is in collision (invalid)");

  const std::vector<double> qs(start.begin(), start.end());
  const std::vector<double> qg(goal.begin(), goal.end());
  if (segment_valid(validity, qs, qg, options.resolution, &result.states_checked)) {
    result.waypoints = {qs, qg};
    result.status = PathStatus::kSolved;
    result.straight_line = true;
    result.planning_seconds = seconds_since(t0);
    return result;
  }

  silence_ompl_once();
  auto rv = std::make_shared<ob::RealVectorStateSpace>(static_cast<unsigned int>(n));
  ob::RealVectorBounds bounds(static_cast<unsigned int>(n));
  for (std::size_t j = 0; j < n; ++j) {
    bounds.setLow(static_cast<unsigned int>(j), space.lower[j]);
    // OMPL rejects a zero-width axis; a fixed axis keeps a tiny interval (the value never moves).
    bounds.setHigh(static_cast<unsigned int>(j), std::max(space.upper[j], space.lower[j] + 1e-12));
  }
  rv->setBounds(bounds);
  auto counter = std::make_shared<std::uint64_t>(0);
  const std::uint64_t seed = options.seed;
  rv->setStateSamplerAllocator([seed, counter](const ob::StateSpace* s) -> ob::StateSamplerPtr {
    return std::make_shared<SeededSampler>(s, derive_seed(seed, 16 + (*counter)++));
  });

  og::SimpleSetup setup(rv);
  std::size_t ompl_checks = 0;
  const StateValidity in_space = [&space, &validity](std::span<const double> q) {
    return space.contains(q) && validity(q);
  };
  std::vector<double> q(n);
  setup.setStateValidityChecker([&](const ob::State* state) {
    const auto* values = state->as<ob::RealVectorStateSpace::StateType>()->values;
    std::copy(values, values + n, q.begin());
    ++ompl_checks;
    return in_space(q);
  });
  // Our resolution bounds the longest axis step; OMPL's is a fraction of the space's maximum
  // extent (the L2 diagonal of the box) bounding the L2 step, which is >= the longest axis step.
  // It still drives OMPL's own segment counting (interpolation); motion checks use the seam.
  const double extent = rv->getMaximumExtent();
  const ob::SpaceInformationPtr& si = setup.getSpaceInformation();
  si->setStateValidityCheckingResolution(std::clamp(options.resolution / extent, 1e-9, 1.0));
  si->setMotionValidator(std::make_shared<SeamMotionValidator>(
      si.get(), in_space, options.resolution, n, &ompl_checks));

  ob::ScopedState<> s(rv), g(rv);
  for (std::size_t j = 0; j < n; ++j) {
    s[static_cast<unsigned int>(j)] = qs[j];
    g[static_cast<unsigned int>(j)] = qg[j];
  }
  setup.setStartAndGoalStates(s, g);
  setup.setPlanner(
      std::make_shared<SeededRRTConnect>(setup.getSpaceInformation(), derive_seed(seed, 1)));

  // Stop rule: RRT-Connect evaluates the condition once per iteration, so counting evaluations is
  // a deterministic iteration budget; the wall clock is only the safety cap.
  const auto deadline = t0 + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                 std::chrono::duration<double>(options.time_limit));
  std::size_t evaluations = 0;
  bool capped = false;
  const ob::PlannerTerminationCondition ptc([&] {
    if (++evaluations > options.max_iterations) return true;
    if (is_cancelled(options.cancel)) return true;
    if (std::chrono::steady_clock::now() >= deadline) capped = true;
    return capped;
  });
  const ob::PlannerStatus status = setup.solve(ptc);
  throw_if_cancelled(options.cancel);
  result.iterations = std::min(evaluations, options.max_iterations);
  result.time_capped = capped;
  if (status != ob::PlannerStatus::EXACT_SOLUTION || !setup.haveExactSolutionPath()) {
    result.states_checked += ompl_checks;
    const bool stopped =
        status == ob::PlannerStatus::TIMEOUT || status == ob::PlannerStatus::APPROXIMATE_SOLUTION;
    return fail(!stopped ? PathStatus::kPlannerFailed
                : capped ? PathStatus::kTimeCapped
                         : PathStatus::kNoPath,
                !stopped ? std::string("RRT-Connect failed: ") + status.asString()
                : capped ? "RRT-Connect found no path within the safety cap of " +
                               std::to_string(options.time_limit) + " s"
                         : "RRT-Connect found no path in " +
                               std::to_string(options.max_iterations) + " iterations");
  }
  og::PathGeometric& path = setup.getSolutionPath();
  if (options.simplify) {
    // A fixed number of rounds of OMPL's simplifications with their default step counts (which
    // depend only on the path), seeded per call: deterministic, unlike simplifySolution(time).
    SeededSimplifier simplifier(setup.getSpaceInformation(), derive_seed(seed, 2));
    for (std::size_t round = 0; round < options.simplify_rounds; ++round) {
      if (std::chrono::steady_clock::now() >= deadline) {
        result.time_capped = true;
        break;
      }
      bool changed = simplifier.reduceVertices(path);
      changed = simplifier.collapseCloseVertices(path) || changed;
      changed = simplifier.shortcutPath(path) || changed;
      if (!changed) break;
    }
  }
  std::vector<std::vector<double>> waypoints;
  waypoints.reserve(path.getStateCount());
  for (std::size_t i = 0; i < path.getStateCount(); ++i) {
    const auto* values = path.getState(i)->as<ob::RealVectorStateSpace::StateType>()->values;
    waypoints.emplace_back(values, values + n);
  }
  result.states_checked += ompl_checks;
  auto close = [](const std::vector<double>& a, const std::vector<double>& b) {
    for (std::size_t j = 0; j < a.size(); ++j) {
      if (std::abs(a[j] - b[j]) > 1e-9) return false;
    }
    return true;
  };
  if (waypoints.size() < 2 || !close(waypoints.front(), qs) || !close(waypoints.back(), qg)) {
    return fail(PathStatus::kPlannerFailed,
                "RRT-Connect returned a path that does not join the start and the goal");
  }
  waypoints.front() = qs;
  waypoints.back() = qg;
  // Independent re-check at our resolution (OMPL's interpolation samples other points).
  const PathValidation check = validate_path(space, validity, waypoints, options.resolution);
  result.states_checked += check.states_checked;
  if (!check.valid)
    return fail(PathStatus::kPlannerFailed,
                "the planned path fails the dense re-check: " + check.problem);
  result.waypoints = std::move(waypoints);
  result.status = PathStatus::kSolved;
  result.planning_seconds = seconds_since(t0);
  return result;
}

}  // namespace sightline::motion
