// Reading a plan document back (docs/plan-format.md) and recomputing what it measures: the part is
// prepared again from the mesh plan.json names, with the recorded settings, and the selected views
// and every simulated candidate are simulated densely. The viewer (viewer.hpp) and the renderer
// (render.hpp) draw from this. Design: docs/viewer.md.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "sightline/core/geometry.hpp"
#include "sightline/pipeline/part.hpp"

namespace sightline::viewer {

/// What the plan document says about the mesh it was made from (input.mesh_stats), to check that
/// the mesh read again is the same one.
struct ExpectedMesh {
  std::size_t triangles = 0;
  double area = 0;  ///< m^2
  BoundingBox bounds;
};

/// A joint-space path leg of a cell plan (cell.paths.legs): waypoints in rad, cell axis order.
struct CellLegPath {
  std::string from, to;  ///< viewpoint index or "home"
  bool valid = false;
  std::vector<std::vector<double>> waypoints;
};

/// The plan document, as far as the viewer needs it.
struct PlanFile {
  std::filesystem::path path;  ///< the plan.json read
  std::filesystem::path mesh;  ///< the mesh file, resolved (as written, else beside the plan)
  PartSettings settings;       ///< how the part was prepared (input.settings or the fallback)
  ExpectedMesh expected;
  std::size_t points = 0;             ///< input.points: surface points the plan was made on
  std::vector<Pose> candidates;       ///< viewpoints: every simulated viewpoint, by index
  std::vector<std::size_t> selected;  ///< candidate indices of the selected views, tour order
  std::optional<Pose> home;           ///< tour.home (no cell)
  std::string cell;                   ///< cell.name, "" without a cell
  std::string cell_source;            ///< cell.source: the cell YAML ("" in older documents)
  std::vector<std::vector<double>> configurations;  ///< cell: per selected view, rad
  std::vector<CellLegPath> legs;                    ///< cell: the RRT-Connect paths
  std::string figures_json;  ///< compact JSON of the plan's figures (method, parameters,
                             ///< evaluation, selection, tour or cycle time) for the viewer
};

/// Reads and checks plan.json. Throws Error "PLAN: problem" (one line) when the file is missing,
/// is not JSON, is not a sightline plan (format), has no selected views, or names a mesh that
/// does not exist.
[[nodiscard]] PlanFile read_plan(const std::filesystem::path& plan_json);

/// Colour classes of a surface point (the legend of the viewer and the renderer).
enum class PointClass : std::uint8_t {
  kNever = 0,  ///< no simulated candidate measures it: the part's own limit
  kZero,       ///< some candidate measures it, no selected view does
  kOne,
  kTwo,
  kThreePlus,
};
inline constexpr int kPointClasses = 5;
/// RGB of each class, shared by the HTML viewer and the renderer.
[[nodiscard]] std::array<std::uint8_t, 3> class_colour(PointClass c);
[[nodiscard]] const char* to_string(PointClass c);
/// RGB of a surface point under a scan check (viewer and renderer): measured or not.
[[nodiscard]] std::array<std::uint8_t, 3> check_colour(bool measured);

/// The plan's coverage recomputed on the part.
struct PlanCoverage {
  PlanFile plan;
  Part part;
  std::vector<std::uint8_t>
      counts{};  ///< per point: selected views measuring it (saturates at 255)
  std::vector<std::uint8_t> measurable{};  ///< per point: 1 iff some candidate measures it
  std::vector<PointClass> classes{};       ///< per point
  std::vector<std::vector<std::uint32_t>> view_points{};  ///< per selected view (tour order)
  std::vector<std::size_t> view_adds{};     ///< per selected view: points no earlier view measured
  std::vector<std::uint16_t> first_view{};  ///< per point: tour index of the first selected view
                                            ///< measuring it, 0xffff = none
  double coverage = 0;                      ///< fraction of points the selected views measure
  double never_fraction = 0;                ///< fraction of points no candidate measures
  double never_area = 0;  ///< m^2: never_fraction x the mesh area (points are uniform)
  double seconds = 0;     ///< preparing and simulating
};

/// Prepares the part again (Part::load with the plan's settings), checks it is the mesh the plan
/// was made on (triangle count exact; area and bounding box within 1e-6 relative; points count
/// exact), and simulates the selected views and all candidates. Throws Error "MESH: does not match
/// PLAN: ..." on a changed mesh.
[[nodiscard]] PlanCoverage compute_coverage(const PlanFile& plan, const RunControl& control = {});
/// The same with the part already prepared (e.g. by `plan --render`, which just planned it);
/// still checked against the plan.
[[nodiscard]] PlanCoverage compute_coverage(const PlanFile& plan, Part part,
                                            const RunControl& control = {});

}  // namespace sightline::viewer
