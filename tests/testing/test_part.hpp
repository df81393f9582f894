// A generated part ready for simulation: its mesh, its surface points at `delta` and an Embree
// caster (shared by the viewpoint, planner and cell tests).
#pragma once

#include <memory>

#include "sightline/mesh/mesh.hpp"
#include "sightline/raycast/ray_caster.hpp"
#include "sightline/sampling/surface_points.hpp"

namespace sightline::test_data {

struct Part {
  TriangleMesh mesh;
  SurfacePoints points;
  std::unique_ptr<RayCaster> caster;
};

inline Part make_part(TriangleMesh mesh, double delta, std::uint64_t seed = 1) {
  Part p;
  p.mesh = std::move(mesh);
  SamplingOptions so;
  so.delta_max = delta;
  so.seed = seed;
  p.points = sample_surface(p.mesh, so).points;
  p.caster = make_embree_caster(p.mesh);
  return p;
}

}  // namespace sightline::test_data
