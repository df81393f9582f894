// The only translation unit that sees OMPL (RRT-Connect behind plan_joint_path).
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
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

// OMPL's process-wide state (its seed generator and its console) can only be set once, before the
// first OMPL RNG exists: done here, on the first call, from that call's seed (docs/motion.md).
void init_ompl_once(std::uint64_t seed) {
  static std::once_flag flag;
  std::call_once(flag, [seed] {
    ompl::msg::noOutputHandler();
    ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
    auto s = static_cast<std::uint_fast32_t>(mix64(seed) & 0x7fffffffU);
    ompl::RNG::setSeed(s == 0 ? 1 : s);
  });
}

// A uniform sampler whose stream depends only on the call's seed (not on how many OMPL RNGs the
// process created before), so RRT-Connect's sampling is repeatable per call.
class SeededSampler : public ob::RealVectorStateSampler {
 public:
  SeededSampler(const ob::StateSpace* space, std::uint64_t seed)
      : ob::RealVectorStateSampler(space) {
    auto s = static_cast<std::uint_fast32_t>(seed & 0xffffffffU);
    rng_.setLocalSeed(s == 0 ? 1 : s);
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
  auto fail = [&](std::string why) {
    result.solved = false;
    result.waypoints.clear();
    result.failure = std::move(why);
    result.planning_seconds = seconds_since(t0);
    return result;
  };
  if (!space.contains(start)) return fail("the start is outside the joint limits");
  if (!space.contains(goal)) return fail("the goal is outside the joint limits");
  ++result.states_checked;
  if (!validity(start)) return fail("the start is in collision (invalid)");
  ++result.states_checked;
  if (!validity(goal)) return fail("the goal is in collision (invalid)");

  const std::vector<double> qs(start.begin(), start.end());
  const std::vector<double> qg(goal.begin(), goal.end());
  if (segment_valid(validity, qs, qg, options.resolution, &result.states_checked)) {
    result.waypoints = {qs, qg};
    result.solved = true;
    result.straight_line = true;
    result.planning_seconds = seconds_since(t0);
    return result;
  }

  init_ompl_once(options.seed);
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
    return std::make_shared<SeededSampler>(s, derive_seed(seed, (*counter)++));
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
  setup.setPlanner(std::make_shared<og::RRTConnect>(setup.getSpaceInformation()));

  const ob::PlannerStatus status = setup.solve(options.time_limit);
  if (status != ob::PlannerStatus::EXACT_SOLUTION || !setup.haveExactSolutionPath()) {
    result.states_checked += ompl_checks;
    const bool timeout =
        status == ob::PlannerStatus::TIMEOUT || status == ob::PlannerStatus::APPROXIMATE_SOLUTION;
    return fail(timeout ? "RRT-Connect found no path within the time limit of " +
                              std::to_string(options.time_limit) + " s"
                        : std::string("RRT-Connect failed: ") + status.asString());
  }
  if (options.simplify) {
    const double left = options.time_limit - seconds_since(t0);
    setup.simplifySolution(std::max(left, 0.05 * options.time_limit));
  }
  const og::PathGeometric& path = setup.getSolutionPath();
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
    return fail("RRT-Connect returned a path that does not join the start and the goal");
  }
  waypoints.front() = qs;
  waypoints.back() = qg;
  // Independent re-check at our resolution (OMPL's interpolation samples other points).
  const PathValidation check = validate_path(space, validity, waypoints, options.resolution);
  result.states_checked += check.states_checked;
  if (!check.valid) return fail("the planned path fails the dense re-check: " + check.problem);
  result.waypoints = std::move(waypoints);
  result.solved = true;
  result.planning_seconds = seconds_since(t0);
  return result;
}

}  // namespace sightline::motion
