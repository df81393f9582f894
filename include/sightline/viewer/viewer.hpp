// The self-contained 3-D viewer: one HTML file (three.js r111 from Debian's libjs-three inlined,
// the part and the plan inlined as base64 typed arrays) that opens from disk without a server.
// Design and the page's status element: docs/viewer.md.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "sightline/mesh/mesh.hpp"

#include "sightline/viewer/check_file.hpp"
#include "sightline/viewer/plan_file.hpp"

namespace sightline::viewer {

struct ViewerOptions {
  std::filesystem::path data_dir;  ///< holds viewer/viewer.html; "" = data_directory()
  std::filesystem::path three_dir = "/usr/share/javascript/three";  ///< libjs-three
  /// A scan check of the plan's part to show beside it (read_check for coverage.part): measured
  /// and unmeasured points coloured, the unmeasured regions marked and listed, each view's ICP
  /// correction listed. nullptr = none.
  const CheckFile* check = nullptr;
};

/// A cell plan's robots along its paths, as the page draws them: every robot link's collision
/// shapes (link frame), the obstacles (world, the floor left out), and per frame world_T_link of
/// every link (forward kinematics of the URDF chains) and world_T_part. Frames are the waypoints
/// of every leg, densified to at most 2 deg per axis along the joint-space lines between them; leg
/// k ends at the capture of view k (capture_frame[k]).
struct CellFrames {
  std::string name;
  std::vector<std::string> link_robot, link_name;  ///< per link (all robots, in order)
  std::vector<TriangleMesh> link_meshes;           ///< per link, link frame
  TriangleMesh obstacles;
  std::vector<std::vector<double>> frames;      ///< cell configurations, rad
  std::vector<std::vector<Iso3>> world_T_link;  ///< per frame, per link
  std::vector<Iso3> world_T_part;               ///< per frame
  std::vector<std::size_t> capture_frame;       ///< per selected view
  std::size_t scanner_link = 0;  ///< the link the scanner hangs off (its robot's last link)
  Iso3 scanner_link_T_scanner = Iso3::Identity();
};

/// Loads the plan's cell again (cell.source, else the bundled name) and poses it. Throws Error
/// naming the plan when a waypoint does not fit the cell. Requires !coverage.plan.cell.empty().
[[nodiscard]] CellFrames cell_frames(const PlanCoverage& coverage,
                                     const std::filesystem::path& data_dir = {});

/// The page as text. Throws Error naming a missing template or three.js file (with the Debian
/// package that provides it).
[[nodiscard]] std::string viewer_html(const PlanCoverage& coverage,
                                      const ViewerOptions& options = {});

/// Writes viewer_html atomically to `path`.
void write_viewer(const std::filesystem::path& path, const PlanCoverage& coverage,
                  const ViewerOptions& options = {});

}  // namespace sightline::viewer
