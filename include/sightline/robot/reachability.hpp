// Reachable viewpoints (SPEC 11; Algorithm 4, line 7): for each viewpoint T_part_scanner, a
// cluster of valid whole-cell configurations (within limits, collision-free) that put the
// scanner there. The redundancy of the cell (the part arm's flange pose, or the turntable angle)
// is sampled with one seeded stream per viewpoint, derive_seed(seed, index), so the result is
// the same for any thread count. Checked up front, over all candidates, before the set cover.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sightline/core/cancel.hpp"
#include "sightline/core/geometry.hpp"
#include "sightline/robot/cell.hpp"
#include "sightline/robot/collision.hpp"

namespace sightline {

struct ReachabilityOptions {
  int max_configurations = 8;  // configurations kept per viewpoint, >= 1
  int max_samples = 64;        // redundancy samples tried per viewpoint, >= 1 (a cell without
                               // redundancy, the part on a fixed table, uses one)
  int max_per_sample = 2;      // configurations kept from one redundancy sample, >= 1 (keeps
                               // the cluster diverse in the part arm's pose / table angle)
  std::uint64_t seed = 1;      // redundancy sampling
  int threads = 0;             // 0 = all hardware threads
  double fk_tolerance = 1e-6;  // m and rad, IK solutions verified by FK
  const CancelToken* cancel = nullptr;         // polled per viewpoint (throws Cancelled)
  [[nodiscard]] std::string validate() const;  // empty if fine
};

/// Counters for one viewpoint (summed over viewpoints in ReachabilityResult::totals).
struct ReachabilityStats {
  int samples = 0;               // redundancy samples tried
  int part_ik_solutions = 0;     // part-arm IK solutions within limits (0 without a part arm)
  int scanner_ik_solutions = 0;  // scanner-arm IK solutions, FK-verified, before the limits
  int rejected_limits = 0;       // IK solutions (either arm) outside the joint limits
  int rejected_collision = 0;    // configurations (or part-arm poses) rejected by collision
  int configurations = 0;        // configurations kept
};

struct ViewpointReach {
  std::vector<CellConfiguration> configurations;  // up to max_configurations, all valid
  ReachabilityStats stats;
  [[nodiscard]] bool reachable() const { return !configurations.empty(); }
};

struct ReachabilityResult {
  std::vector<ViewpointReach> viewpoints;  // one per input viewpoint, same order
  ReachabilityStats totals;
  int reachable = 0;     // viewpoints with at least one configuration
  double seconds = 0.0;  // wall time
};

/// The configurations for every viewpoint (T_part_scanner in the part frame). Each kept
/// configuration is within the cell's limits, collision-free (world's checker) and its forward
/// kinematics reproduces the viewpoint within fk_tolerance. Turn variants (q +- 2 pi) of a
/// solution are not enumerated separately: the one closest to zero is kept. Throws
/// sightline::Error if the options are invalid.
[[nodiscard]] ReachabilityResult reachable_configurations(const CollisionWorld& world,
                                                          const std::vector<Pose>& part_T_scanner,
                                                          const ReachabilityOptions& options = {});

}  // namespace sightline
