// Collision checking of a cell configuration (SPEC 11): FCL broad phase (dynamic AABB tree)
// then narrow phase (OBBRSS BVH meshes), over every robot link's collision meshes, the scanner
// box, the part (on its arm, table or turntable), the turntable disc, obstacles and the floor.
// FCL lives only in src/robot/collision_fcl.cpp. See docs/cell.md for the exemptions.
//
// Threads: a CollisionWorld is immutable after construction and may be shared; each thread uses
// its own CollisionChecker (cheap: it holds poses, the geometry is shared).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "sightline/robot/cell.hpp"

namespace sightline {

/// One rigid body of the collision model.
struct CollisionBody {
  enum class Kind { kLink, kScanner, kPart, kTurntable, kObstacle };
  Kind kind = Kind::kLink;
  std::string name;  // "scanner_arm/link_3", "scanner", "part", "turntable", obstacle name
  int robot = -1;    // kLink: robot index; kScanner/kPart: the robot carrying it (or -1)
  int link = -1;     // kLink: index in the robot's RobotModel::links()
};

/// The pair that collided (body indices into CollisionWorld::bodies(), a < b), for diagnostics.
struct CollisionPair {
  int a = -1;
  int b = -1;
};

struct CollisionWorldOptions {
  int acm_random_configurations = 64;  // random within-limits configurations tested when
                                       // building the allowed-collision matrix (>= 1 to exempt
                                       // a pair as touching over the whole range)
  std::uint64_t seed = 7;              // for those configurations
  [[nodiscard]] std::string validate() const;
};

/// A same-robot link pair exempt from collision checks because it is in contact by construction,
/// with the evidence: contact at the zero pose, and in how many of the sampled within-limits
/// configurations (docs/cell.md, "Exemptions").
struct ContactExemption {
  CollisionPair pair;
  std::string name;           // "robot/link_a / robot/link_b"
  bool at_zero_pose = false;  // in contact at the zero pose
  int sampled_in_contact = 0;
  int sampled = 0;       // configurations sampled over the joint range
  bool linkage = false;  // a mimic link and the link its mimicked joint drives (pinned together)
  std::string reason;    // why it is exempt, in words
};

/// Statistics of the world's construction.
struct CollisionWorldStats {
  int bodies = 0;
  int triangles = 0;
  int allowed_adjacent = 0;  // parent-child link pairs
  int allowed_contact = 0;   // same-robot link pairs in contact at the zero pose and either in
                             // every sampled configuration or a pinned linkage (docs/cell.md)
  int allowed_mounting = 0;  // part-flange, scanner-link_6, base-floor, part-turntable ...
  std::vector<ContactExemption> contact_exemptions;  // the allowed_contact pairs, with evidence
  /// Same-robot pairs in contact at the zero pose that are NOT exempt (neither always in contact
  /// nor a linkage): checked like any pair, so such a robot collides with itself at zero.
  std::vector<ContactExemption> zero_pose_contacts_checked;
};

class CollisionChecker;

class CollisionWorld {
 public:
  /// Builds the geometry of `cell` (its part_mesh included) and the allowed-collision matrix.
  /// Throws sightline::Error if options or the cell are invalid.
  explicit CollisionWorld(const Cell& cell, const CollisionWorldOptions& options = {});
  ~CollisionWorld();
  CollisionWorld(const CollisionWorld&) = delete;
  CollisionWorld& operator=(const CollisionWorld&) = delete;

  [[nodiscard]] const Cell& cell() const { return cell_; }
  [[nodiscard]] const std::vector<CollisionBody>& bodies() const { return bodies_; }
  [[nodiscard]] bool allowed(int a, int b) const;
  [[nodiscard]] const CollisionWorldStats& stats() const { return stats_; }
  [[nodiscard]] std::string pair_name(const CollisionPair& p) const;

  /// A new per-thread checker.
  [[nodiscard]] CollisionChecker checker() const;
  /// Convenience (builds a temporary checker; not for hot loops).
  [[nodiscard]] bool in_collision(const CellConfiguration& q, CollisionPair* hit = nullptr) const;

  struct Impl;  // FCL geometry (private)
  [[nodiscard]] const Impl& impl() const { return *impl_; }

 private:
  std::vector<int> add_bodies();
  void allow_mounting_and_adjacent(const std::vector<int>& floors);
  void allow_contact_pairs(const CollisionWorldOptions& options);
  bool allow(int a, int b);  // exempts the pair; false if already exempt or not a pair

  Cell cell_;
  std::vector<CollisionBody> bodies_;
  std::vector<char> allowed_;  // bodies x bodies
  CollisionWorldStats stats_;
  std::unique_ptr<Impl> impl_;
  friend class CollisionChecker;
};

/// Per-thread collision queries against one CollisionWorld (which must outlive it).
class CollisionChecker {
 public:
  explicit CollisionChecker(const CollisionWorld& world);
  ~CollisionChecker();
  CollisionChecker(CollisionChecker&&) noexcept;
  CollisionChecker& operator=(CollisionChecker&&) noexcept;

  /// Whether any non-exempt pair of bodies intersects at configuration q (all axes). Stops at
  /// the first hit and reports it in `hit`. Boolean query only (no distances).
  [[nodiscard]] bool in_collision(const CellConfiguration& q, CollisionPair* hit = nullptr);

  /// The same answer without the broad phase: every non-exempt pair through the narrow phase
  /// (a slow reference for tests).
  [[nodiscard]] bool in_collision_exhaustive(const CellConfiguration& q,
                                             CollisionPair* hit = nullptr);

  /// Staged check for the reachability search: robot r's bodies (links and what it carries) at
  /// joints q against themselves and the static world (obstacles, floor, fixed part/table), other
  /// robots ignored. A configuration is free iff every robot passes this and robots_free().
  [[nodiscard]] bool robot_in_collision(int robot, const Joints& q, CollisionPair* hit = nullptr);
  /// Only poses robot r's bodies (for robot_vs_others()).
  void set_robot(int robot, const Joints& q);
  /// After set_robot() / robot_in_collision() (or in_collision()) has posed every robot (and
  /// set_turntable), whether the bodies of robot r hit those of any other robot or the turntable's
  /// moving bodies.
  [[nodiscard]] bool robot_vs_others(int robot, CollisionPair* hit = nullptr);
  /// Poses the turntable (and the part on it) at angle a (rad) and checks its moving bodies
  /// against the static world.
  [[nodiscard]] bool turntable_in_collision(double angle, CollisionPair* hit = nullptr);

  struct State;

 private:
  friend class CollisionWorld;
  const CollisionWorld* world_;
  std::unique_ptr<State> state_;
};

}  // namespace sightline
