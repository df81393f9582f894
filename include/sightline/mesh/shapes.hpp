// Generated shapes: the project's own example parts and test oracles. All closed and outward
// oriented unless stated; metres.
#pragma once

#include <optional>
#include <string_view>

#include "sightline/mesh/mesh.hpp"

namespace sightline::shapes {

/// Icosphere of `radius` centred at `center`, `subdivisions` times refined (20 * 4^s triangles).
TriangleMesh sphere(double radius, int subdivisions = 4, const Vec3& center = Vec3::Zero());
/// Axis-aligned box with the given full side lengths, centred at `center`; each face split into
/// n x n quads (2 triangles each).
TriangleMesh box(const Vec3& size, int n = 1, const Vec3& center = Vec3::Zero());
/// A square plate in the z = `z` plane, side `side`, normal +z (one-sided, open), n x n quads.
TriangleMesh plane(double side, int n = 1, double z = 0.0);
/// A closed thin-walled open-top cylinder cup: outer radius, height, wall thickness, bottom at
/// z = 0, opening at z = height. Watertight (inner and outer walls joined at the rim).
TriangleMesh cup(double outer_radius, double height, double wall, int segments = 48);
/// A box with a deep rectangular cavity open at +z: outer size, cavity side and depth.
TriangleMesh box_with_cavity(const Vec3& size, double cavity_side, double cavity_depth);

/// The named example parts of `sightline example` and Python's `example_mesh`, in metres:
/// "cup", "sphere", "cavity-box", "deep-hole" (a 20 mm hole 90 mm deep whose floor no pose
/// measures); nullopt for any other name. kExampleNames lists them for messages and help.
std::optional<TriangleMesh> example(std::string_view name);
inline constexpr std::string_view kExampleNames = "cup, sphere, cavity-box, deep-hole";

}  // namespace sightline::shapes
