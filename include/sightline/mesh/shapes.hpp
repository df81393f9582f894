// Generated shapes: the project's own example parts and test oracles. All closed and outward
// oriented unless stated; metres.
#pragma once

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

}  // namespace sightline::shapes
