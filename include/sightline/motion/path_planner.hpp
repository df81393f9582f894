// Joint-space path planning between two robot configurations (SPEC section 14).
//
// The planner sees the robot only through a seam: a box of joint values (JointSpace) and a
// StateValidity callback (e.g. CollisionWorld: the whole chain at q is collision-free). OMPL
// (RRT-Connect) lives behind this header in one translation unit; no OMPL type appears here.
//
// Resolution: a segment a->b is "valid at resolution r" when every state a + (b - a) i / n,
// i = 0..n, with n = max(1, ceil(max_j |b_j - a_j| / r)), is valid (the longest axis step between
// checked states is at most r). OMPL is configured with the same bound in its own terms (see
// docs/motion.md) and the final path is re-checked with validate_path before it is returned.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "sightline/core/cancel.hpp"
#include "sightline/core/geometry.hpp"

namespace sightline::motion {

/// The box of joint values the planner may use, and each axis' maximum speed.
struct JointSpace {
  std::vector<double> lower;      // rad (or m for a linear axis), one per axis
  std::vector<double> upper;      // same unit, lower[i] <= upper[i]
  std::vector<double> max_speed;  // unit/s, > 0 (used by the timing model, not by the planner)

  [[nodiscard]] std::size_t dimension() const { return lower.size(); }
  /// The problem in words, empty if fine (same sizes, at least one axis, finite, lower <= upper,
  /// speeds > 0).
  [[nodiscard]] std::string validate() const;
  /// lower[i] <= q[i] <= upper[i] for every axis and q has the right size.
  [[nodiscard]] bool contains(std::span<const double> q) const;
};

/// True when the configuration q (size = JointSpace::dimension()) is valid (collision-free). It
/// must be callable concurrently only if the caller plans concurrently.
using StateValidity = std::function<bool(std::span<const double>)>;

struct PathPlannerOptions {
  double resolution = 0.01;  // rad: longest axis step between checked states along a segment, > 0
  // RRT-Connect iterations (tree extensions of both trees), > 0: the deterministic stop rule
  std::size_t max_iterations = 20000;
  // s: wall-clock safety cap of the whole call (search and simplification), > 0; hitting it
  // makes the result machine-dependent (JointPath::time_capped)
  double time_limit = 5.0;
  bool simplify = true;  // shortcut the RRT-Connect path (OMPL's PathSimplifier, seeded per call)
  std::size_t simplify_rounds = 5;  // rounds of vertex reduction, collapse and shortcuts, >= 1
  std::uint64_t seed = 1;  // seeds the sampler, RRT-Connect and the simplifier of this call only
  const CancelToken* cancel = nullptr;  // polled every iteration (throws Cancelled)

  /// The problem in words, empty if fine.
  [[nodiscard]] std::string validate() const;
};

/// How a path query ended.
enum class PathStatus {
  kSolved,            ///< a valid path (straight segment or RRT-Connect)
  kStartOutOfLimits,  ///< the start is outside the joint limits
  kGoalOutOfLimits,   ///< the goal is outside the joint limits
  kStartInvalid,      ///< the start is in collision
  kGoalInvalid,       ///< the goal is in collision
  kNoPath,            ///< RRT-Connect found no path within max_iterations (deterministic)
  kTimeCapped,        ///< RRT-Connect found no path within the wall-clock safety cap
  kPlannerFailed,     ///< OMPL reported another failure, or the path failed the re-check
};
[[nodiscard]] const char* to_string(PathStatus status);

struct JointPath {
  std::vector<JointVector> waypoints;  // start, ..., goal when solved; empty otherwise
  PathStatus status = PathStatus::kPlannerFailed;
  std::string failure;             // why not solved, in words (empty when solved)
  bool straight_line = false;      // solved by the straight segment start->goal, without OMPL
  bool time_capped = false;        // the wall-clock cap stopped the search or the simplification
  std::size_t iterations = 0;      // RRT-Connect iterations used (0 for a straight line)
  double planning_seconds = 0.0;   // wall clock of the whole call
  std::size_t states_checked = 0;  // calls of the validity callback made by this call

  [[nodiscard]] bool solved() const { return status == PathStatus::kSolved; }
};

/// A valid path from start to goal: the straight segment if it is valid at options.resolution,
/// else RRT-Connect (OMPL) within options.max_iterations, then simplified by a fixed number of
/// rounds; the same query and seed give the same path in any process, call order or load unless
/// time_capped. Never hangs: an impossible
/// query (start or goal invalid or out of bounds, goal unreachable) returns a status other than
/// kSolved with a reason. Throws sightline::Error on malformed input (invalid space or options,
/// wrong sizes).
[[nodiscard]] JointPath plan_joint_path(const JointSpace& space, const StateValidity& validity,
                                        std::span<const double> start, std::span<const double> goal,
                                        const PathPlannerOptions& options = {});

/// Result of the independent re-check of a path.
struct PathValidation {
  bool valid = false;
  std::size_t first_invalid_segment = 0;  // index i of the failing segment waypoints[i]->[i+1]
  std::string problem;                    // in words, empty when valid
  std::size_t states_checked = 0;
};

/// Re-checks every waypoint (size, bounds, validity) and every segment by dense interpolation at
/// `resolution` (definition at the top of this header). Independent of OMPL: the tests' oracle.
/// A path of one waypoint is valid if that state is; an empty path is not valid.
[[nodiscard]] PathValidation validate_path(const JointSpace& space, const StateValidity& validity,
                                           const std::vector<std::vector<double>>& waypoints,
                                           double resolution);

/// Checks the segment a->b at `resolution` (endpoints included); adds the number of callback
/// calls to *states_checked when given. Stops at the first invalid state.
[[nodiscard]] bool segment_valid(const StateValidity& validity, std::span<const double> a,
                                 std::span<const double> b, double resolution,
                                 std::size_t* states_checked = nullptr);

}  // namespace sightline::motion
