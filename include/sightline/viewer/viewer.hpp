// The self-contained 3-D viewer: one HTML file (three.js r111 from Debian's libjs-three inlined,
// the part and the plan inlined as base64 typed arrays) that opens from disk without a server.
// Design and the page's status element: docs/viewer.md.
#pragma once

#include <filesystem>
#include <string>

#include "sightline/viewer/plan_file.hpp"

namespace sightline::viewer {

struct ViewerOptions {
  std::filesystem::path data_dir;  ///< holds viewer/viewer.html; "" = data_directory()
  std::filesystem::path three_dir = "/usr/share/javascript/three";  ///< libjs-three
};

/// The page as text. Throws Error naming a missing template or three.js file (with the Debian
/// package that provides it).
[[nodiscard]] std::string viewer_html(const PlanCoverage& coverage,
                                      const ViewerOptions& options = {});

/// Writes viewer_html atomically to `path`.
void write_viewer(const std::filesystem::path& path, const PlanCoverage& coverage,
                  const ViewerOptions& options = {});

}  // namespace sightline::viewer
