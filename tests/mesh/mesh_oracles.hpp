// Independent oracles for mesh tests: edge-map closedness and the divergence-theorem volume.
#pragma once

#include <cstdint>
#include <map>
#include <utility>

#include "sightline/mesh/mesh.hpp"

namespace sightline::testing {

struct EdgeReport {
  std::size_t boundary_edges = 0;    ///< directed edges whose reverse is absent
  std::size_t duplicated_edges = 0;  ///< directed edges used by more than one triangle
};

/// A closed, consistently wound surface has every directed edge exactly once and its reverse
/// exactly once.
inline EdgeReport edge_report(const TriangleMesh& m) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> count;
  for (const auto& t : m.triangles) {
    for (int k = 0; k < 3; ++k) ++count[{t[k], t[(k + 1) % 3]}];
  }
  EdgeReport r;
  for (const auto& [e, c] : count) {
    if (c > 1) ++r.duplicated_edges;
    if (!count.contains({e.second, e.first})) ++r.boundary_edges;
  }
  return r;
}

/// Signed volume sum a . (b x c) / 6: positive for a closed outward-oriented surface.
inline double signed_volume(const TriangleMesh& m) {
  double v = 0.0;
  for (std::size_t t = 0; t < m.num_triangles(); ++t) {
    v += m.corner(t, 0).dot(m.corner(t, 1).cross(m.corner(t, 2)));
  }
  return v / 6.0;
}

}  // namespace sightline::testing
