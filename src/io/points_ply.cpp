#include "sightline/io/points_ply.hpp"

#include <ostream>

#include "sightline/io/atomic_file.hpp"

namespace sightline::io {

void write_points_ply(const std::filesystem::path& path, const SurfacePoints& points) {
  write_file_atomically(
      path,
      [&](std::ostream& out) {
        out << "ply\nformat binary_little_endian 1.0\ncomment sightline surface points (m)\n"
            << "element vertex " << points.size() << "\n"
            << "property float x\nproperty float y\nproperty float z\n"
            << "property float nx\nproperty float ny\nproperty float nz\nend_header\n";
        for (std::size_t i = 0; i < points.size(); ++i) {
          const float v[6] = {static_cast<float>(points.positions[i].x()),
                              static_cast<float>(points.positions[i].y()),
                              static_cast<float>(points.positions[i].z()),
                              static_cast<float>(points.normals[i].x()),
                              static_cast<float>(points.normals[i].y()),
                              static_cast<float>(points.normals[i].z())};
          out.write(reinterpret_cast<const char*>(v), sizeof v);  // x86-64: little endian
        }
      },
      true);
}

}  // namespace sightline::io
