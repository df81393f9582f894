#include "sightline/io/points_ply.hpp"

#include <ostream>

#include "sightline/core/error.hpp"
#include "sightline/io/atomic_file.hpp"

namespace sightline::io {

void write_points_ply(const std::filesystem::path& path, std::span<const Vec3> positions,
                      std::span<const Vec3> normals) {
  if (positions.size() != normals.size())
    throw Error(with_file(path.string(), "point cloud: " + std::to_string(positions.size()) +
                                             " positions but " + std::to_string(normals.size()) +
                                             " normals"));
  write_file_atomically(
      path,
      [&](std::ostream& out) {
        out << "ply\nformat binary_little_endian 1.0\ncomment sightline surface points (m)\n"
            << "element vertex " << positions.size() << "\n"
            << "property float x\nproperty float y\nproperty float z\n"
            << "property float nx\nproperty float ny\nproperty float nz\nend_header\n";
        for (std::size_t i = 0; i < positions.size(); ++i) {
          const float v[6] = {
              static_cast<float>(positions[i].x()), static_cast<float>(positions[i].y()),
              static_cast<float>(positions[i].z()), static_cast<float>(normals[i].x()),
              static_cast<float>(normals[i].y()),   static_cast<float>(normals[i].z())};
          out.write(reinterpret_cast<const char*>(v), sizeof v);  // x86-64: little endian
        }
      },
      true);
}

}  // namespace sightline::io
